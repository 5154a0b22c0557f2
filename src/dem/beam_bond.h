#pragma once
// Cohesive beam bonds (André, Iordanoff, Charles & Néauport 2012): every bond
// is an Euler-Bernoulli beam between the two centres, of circular section
// r_mu = radius_ratio * (r_i + r_j) / 2, micro Young's modulus E_mu and micro
// Poisson ratio nu_mu (shear modulus G_mu = E_mu / (2 (1 + nu_mu))). At fixed
// radius_ratio the macro E follows E_mu linearly; the macro nu is set mainly
// by radius_ratio.
//
// The beam is co-rotational: its deformation is measured against the chord
// e = (x_j - x_i) / L, so a rigid motion of the pair stores nothing. Each end
// carries the bond's rest direction e0 and a perpendicular twist marker t0
// rotated with its element (a_i = R_i e0, b_i = R_i t0). With
//   phi_i = e x a_i           (rotation from the chord to end i's tangent),
//   psi   = angle from b_i to b_j about e, both projected normal to e,
// the strain energy is that of a linear beam element (clamped ends):
//   U = 1/2 k_a (L - L0)^2 + 2 k_b (phi_i^2 + phi_i . phi_j + phi_j^2) + 1/2 k_t psi^2,
//   k_a = E A / L0,  k_b = E I / L0,  k_t = G J / L0,
//   A = pi r_mu^2,  I = pi r_mu^4 / 4,  J = 2 I.
// Its loads (moments M = -dU/dtheta, forces from the balance of moments, so
// that linear and angular momentum are conserved exactly):
//   M_i = -2 k_b (2 phi_i + phi_j) + k_t psi e,   M_j = -2 k_b (phi_i + 2 phi_j) - k_t psi e,
//   F_j = -k_a (L - L0) e + e x (M_i^bend + M_j^bend) / L,   F_i = -F_j.
// For small deformations these are the stiffness matrix of the beam element:
// a lateral offset d gives 12 E I d / L^3 and moments 6 E I d / L^2; an end
// rotation theta gives 4 E I theta / L there and 2 E I theta / L at the other end.
#include <Eigen/Core>
#include <cmath>
#include <Eigen/Geometry>  // cross products

#include "core/vec3.h"

namespace ohm {

struct BeamModel {
  double young = 0.0;         // E_mu, Pa
  double radius_ratio = 0.0;  // r_mu / mean radius of the pair
  double poisson = 0.3;       // nu_mu (André et al. keep it at 0.3)
  // sigma_f, Pa: a beam breaks when its largest normal stress
  // (beam_stress) exceeds it. Infinite by default: bonds never break.
  double strength = HUGE_VAL;

  // Throws InputError naming the value if one is out of range.
  void validate() const;
};

// The four numbers one bond needs.
struct BeamStiffness {
  double rest_length = 0.0;  // L0, m
  double axial = 0.0;        // k_a = E A / L0, N/m
  double bending = 0.0;      // k_b = E I / L0, N m
  double torsion = 0.0;      // k_t = G J / L0, N m
  double section_radius = 0.0;  // r_mu, m (for the stress)
};
BeamStiffness beam_stiffness(const BeamModel& model, double r_i, double r_j, double rest_length);

// The state of one beam: the chord and the rotated end markers.
struct BeamEnds {
  Vec3 chord;                      // x_j - x_i
  Vec3 tangent_first, tangent_second;  // a_i = R_i e0, a_j = R_j e0
  Vec3 twist_first, twist_second;      // b_i = R_i t0, b_j = R_j t0
};

// Loads the beam exerts on its two elements (the force on the first element
// is -force_on_second).
struct BeamLoad {
  Vec3 force_on_second;
  Vec3 moment_on_first, moment_on_second;
};

BeamLoad beam_load(const BeamStiffness& k, const BeamEnds& ends);
double beam_energy(const BeamStiffness& k, const BeamEnds& ends);

// The beam's largest normal stress (Pa), the fracture criterion of André et
// al.: sigma = N / A + r_mu |M| / I, N the axial tension (compression
// counts as 0: it does not open a crack) and |M| the larger bending moment
// of the two ends (the moments normal to the chord).
double beam_stress(const BeamStiffness& k, const BeamEnds& ends, const BeamLoad& load);

// The beam's linear stiffness about its rest state, 12 x 12 in world axes:
// dofs (u_i, theta_i, u_j, theta_j), displacements and rotation vectors; the
// loads of beam_load are -K times these for small motions. In the bond's
// axes (e0, t0, e0 x t0) it is the textbook two-node Euler-Bernoulli element
// (Przemieniecki 1968): axial k_a, torsion k_t, and in each bending plane
// (E I / L^3) [12, 6L, -12, 6L; 6L, 4L^2, -6L, 2L^2; ...].
using BeamMatrix = Eigen::Matrix<double, 12, 12>;
BeamMatrix beam_element_matrix(const BeamStiffness& k, const Vec3& rest_direction);

// A unit vector normal to e0, the same every time for the same e0 (the twist
// marker t0 of a bond).
Vec3 twist_marker(const Vec3& rest_direction);

// An upper bound on the largest eigenvalue (omega^2, 1/s^2) of the bond's
// 12 x 12 stiffness matrix scaled by the masses m and rotational inertias J
// of its ends: the largest Gershgorin row sum of that matrix in the bond's
// own frame (masses and inertias of spheres are isotropic, so the frame does
// not change the eigenvalues).
double beam_frequency_bound(const BeamStiffness& k, double mass_first, double inertia_first,
                            double mass_second, double inertia_second);

}  // namespace ohm

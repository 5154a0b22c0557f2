#pragma once
// The bonded DEM loop: elements are rigid spheres (translation and
// rotation) joined by the cohesive beams of their bonds (dem/beam_bond.h),
// integrated with velocity Verlet, rotations included:
//
//   step(dt):  half_kick -> drift -> compute_forces -> half_kick
//
// Spheres have isotropic inertia J = 2/5 m r^2, so Euler's equations reduce
// to dw/dt = M / J and the orientation (a unit quaternion) is turned by
// exp(w dt / 2) each drift. Beam loads are computed per bond, then summed per
// element along the bond adjacency (fixed order, no atomics): a run is the
// same bit for bit for any number of OpenMP threads. Bonds break by the
// stress criterion of beam_bond.h when the model has a strength.
#include <Eigen/Core>
#include <array>
#include <utility>
#include <cstdint>
#include <vector>

#include "core/block_sums.h"
#include "core/domain.h"
#include "core/element_set.h"
#include "dem/beam_bond.h"
#include "dem/neighbor_list.h"

namespace ohm {

struct MechanicalEnergy {
  double translation = 0.0;  // 1/2 sum m v^2, J
  double rotation = 0.0;     // 1/2 sum J w^2, J
  double strain = 0.0;       // sum of beam energies, J
  double total() const { return translation + rotation + strain; }
};

class BondedMechanics {
 public:
  // The domain's positions are the rest state: every bond's beam is
  // unstrained there. Masses come from the materials' density.
  BondedMechanics(const Domain& d, const BeamModel& beams);

  // State, structure of arrays: positions (m), velocities (m/s),
  // orientations (unit quaternions, identity at rest), angular velocities
  // (rad/s, world frame), applied forces (N) and the loads of the last
  // compute_forces() (N, N m).
  std::vector<double> x, y, z, vx, vy, vz;
  std::vector<double> qw, qx, qy, qz, wx, wy, wz;
  std::vector<double> applied_fx, applied_fy, applied_fz;
  std::vector<double> fx, fy, fz, mx, my, mz;
  std::vector<double> mass, inertia;

  std::size_t count() const { return x.size(); }
  const BondGraph& bonds() const { return bonds_; }
  // Fracture: a bond whose beam_stress exceeds the strength breaks for good
  // in the compute_forces() that finds it, and carries nothing from then on.
  bool intact(std::size_t bond) const { return intact_[bond] != 0; }
  std::size_t broken_count() const { return broken_; }
  const BeamStiffness& stiffness(std::size_t bond) const { return stiffness_[bond]; }
  // |x_j - x_i| of the bond now, m.
  double bond_length(std::size_t bond) const {
    return (position(bonds_.second[bond]) - position(bonds_.first[bond])).norm();
  }

  // Thermal expansion: bond b's beam is unstrained at the rest length
  // L0 (1 + strain[b]) (its stiffnesses keep L0: alpha dtheta is small).
  // A uniform strain on a free body scales it without stress; held ends
  // bear N = -E_mu A strain per bond. Takes effect at the next
  // compute_forces(). Throws InputError if the size is not the bond count
  // or a strain is not finite or not above -1.
  void set_thermal_strain(const std::vector<double>& strain);

  // Driven elements move at the velocity and angular velocity they hold;
  // forces do not change them (fix() is drive() at rest).
  void drive(const ElementSet& set, const Vec3& velocity, const Vec3& angular_velocity = Vec3::Zero());
  void fix(const ElementSet& set) { drive(set, Vec3::Zero()); }
  // The set's elements move under their loads again, from the velocity they have.
  void release(const ElementSet& set);
  bool driven(std::size_t i) const { return driven_[i] != 0; }

  // Viscous drag on velocities and angular velocities (F = -gamma m v,
  // M = -gamma J w) of the elements that are not driven, 1/s: for
  // quasi-static loading. 0 by default.
  // Throws InputError if gamma is negative or not finite.
  void set_damping(double gamma);

  // The largest step velocity Verlet is stable at for the beam network,
  // 2 / omega_max undamped, from a bound that holds for any packing:
  // omega_max^2 <= max_i sum over i's bonds of beam_frequency_bound (the
  // Rayleigh quotient of a sum of per-bond matrices is at most the largest
  // per-element sum of their largest eigenvalues). With drag gamma (mass-
  // proportional, so every mode is damped alike) the scheme, whose drag
  // uses the half-step velocity, is stable up to
  //   dt = 2 / (sqrt(omega_max^2 + gamma^2 / 4) + gamma / 2)
  // (the central-difference limit (2 / omega)(sqrt(1 + zeta^2) - zeta),
  // zeta = gamma / (2 omega); it decreases with omega, so omega_max rules).
  // It is a lower bound of the true limit; a step above it is refused by
  // step() unless forced.
  double stable_time_step() const { return stable_step_; }

  // One velocity Verlet step of dt seconds. Throws InputError if dt is not
  // positive or exceeds stable_time_step() and `force` is false.
  void step(double dt, bool force = false);
  // Loads of the present state (after positions or orientations are set
  // from outside step()).
  void compute_forces();

  MechanicalEnergy energy();
  double time() const { return time_; }

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 displacement(std::size_t i) const { return position(i) - Vec3(x0_[i], y0_[i], z0_[i]); }
  Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
  Vec3 force(std::size_t i) const { return {fx[i], fy[i], fz[i]}; }
  Vec3 moment(std::size_t i) const { return {mx[i], my[i], mz[i]}; }
  // Contacts between fragments (frictionless, normal only, repulsive):
  // elements that no intact bond joins push each other apart once closer
  // than d0 with F = k_c (d0 - |x_j - x_i|), where
  //   a pair never bonded:       d0 = r_i + r_j,          k_c = E_mu pi r_mu^2 / d0;
  //   a pair whose bond broke:   d0 = min(r_i + r_j, L0), k_c = k_a of that beam
  // (the pair rested at L0, so the packing's own overlap pushes nothing;
  // a closed crack bears compression as the bond did). Candidates come
  // from a Verlet neighbour list (cell list, O(N), rebuilt when an element
  // has moved half its skin). Each contact adds k_c (1/m_i + 1/sqrt(m_i
  // m_j)) to the stable-step bound of its element (every pair within the
  // list's reach counts, touching or not); a broken bond's contact is
  // already covered by its beam's bound. Off by default.
  void enable_contacts();
  bool contacts() const { return contacts_; }
  struct Contact {
    index_t first, second;
    double overlap;  // d0 - |x_j - x_i| > 0, m
  };
  // The pairs in contact now (first < second), in a fixed order, and their number.
  std::vector<Contact> touching() const;
  std::size_t touching_count() const;

  // Everything the loop's future depends on beyond the domain and beams the
  // constructor takes (checkpoints, io/checkpoint.h): restore() of a
  // snapshot continues with the same bits as the loop it was taken from.
  struct Snapshot {
    std::vector<double> x, y, z, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz;
    std::vector<double> applied_fx, applied_fy, applied_fz, fx, fy, fz, mx, my, mz;
    std::vector<double> rest_length;  // per bond, with its thermal strain
    std::vector<std::uint8_t> driven, intact;
    std::vector<double> list_x, list_y, list_z;  // where the contact list was built (contacts on)
    double time = 0.0;
    bool contacts = false;
    // The 22 per-element arrays by name (x ... mz): sizes checked, files named.
    std::array<std::pair<const char*, std::vector<double>*>, 22> element_arrays();
  };
  Snapshot snapshot() const;
  // Throws InputError if the sizes are not this loop's.
  void restore(Snapshot s);

  // The sum of the loads element i's bonds and contacts put on it in the
  // last compute_forces() (no applied force, no drag), N.
  Vec3 internal_force_on(std::size_t i) const;
  // Rotates element i by the rotation vector theta (rad) from where it is.
  void rotate(std::size_t i, const Vec3& theta);

 private:
  BeamEnds ends_of(std::size_t bond) const;  // from rotation_
  Vec3 contact_force_on(std::size_t i) const;
  // f(k, j, x_j - x_i, |x_j - x_i|, overlap) for each list entry k of
  // element i whose pair touches (no intact bond, overlap > 0), in list order.
  template <class F>
  void for_each_contact(std::size_t i, F&& f) const {
    if (!contacts_) return;
    for (auto k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const index_t j = list_.neighbor[k], b = pair_bond_[k];
      if (b >= 0 && intact_[b]) continue;
      const Vec3 d = position(j) - position(i);
      const double distance = d.norm(), overlap = contact_d0_[k] - distance;
      if (overlap > 0.0) f(k, j, d, distance, overlap);
    }
  }
  void update_stable_step();
  void compute_loads(bool fracture);  // compute_forces(), fracture tested or not
  void build_contacts();  // the neighbour list, then index_contacts()
  void index_contacts();  // per list entry its bond and law, and the stable-step bound
  double contact_skin() const;
  void refresh_rotations();
  void half_kick(double half_dt);
  void drift(double dt);

  BondGraph bonds_;
  std::vector<BeamStiffness> stiffness_;
  std::vector<double> rest_length_;  // L0 per bond, before thermal strain
  std::vector<double> x0_, y0_, z0_;  // rest positions
  // Per bond: the rest direction e0 and twist marker t0 (body axes of both
  // ends, since orientations start at the identity).
  std::vector<Vec3> rest_direction_, twist_marker_;
  // Per element: its rotation matrix, refreshed once per compute_forces().
  std::vector<Eigen::Matrix3d> rotation_;
  std::vector<std::uint8_t> driven_;
  std::vector<std::uint8_t> intact_;  // per bond
  double strength_ = HUGE_VAL;
  std::size_t broken_ = 0;
  // Loads of each bond (force on its second element, moments on both ends).
  std::vector<double> bond_f_[3], bond_m_first_[3], bond_m_second_[3];
  double damping_ = 0.0;
  std::vector<double> radius_;
  BeamModel model_;
  std::vector<double> bond_bound_;  // beam_frequency_bound per bond
  double omega2_ = 0.0;  // the bound on omega_max^2, 1/s^2
  // Contacts: the list, and per list entry the bond joining the pair (-1
  // if none), d0 and k_c.
  bool contacts_ = false;
  NeighborList list_;
  std::vector<index_t> pair_bond_;
  std::vector<double> contact_d0_, contact_k_;
  double stable_step_ = 0.0;
  double time_ = 0.0;
  BlockSums sums_;
};

// The domain `m` was built from, without the bonds `m` has broken: what the
// electrical and thermal networks conduct through after fracture (a bar
// broken through becomes an open circuit, reported by the electric solve).
// Throws InputError if `d` is not the domain of `m` (bond count differs).
Domain without_broken_bonds(const Domain& d, const BondedMechanics& m);

}  // namespace ohm

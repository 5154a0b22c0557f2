#include "dem/beam_bond.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "core/error.h"

namespace ohm {

void BeamModel::validate() const {
  if (!std::isfinite(young) || young <= 0.0)
    throw InputError("beam bonds: young (E_mu) must be positive and finite, got " + std::to_string(young));
  if (!std::isfinite(radius_ratio) || radius_ratio <= 0.0)
    throw InputError("beam bonds: radius_ratio (r_mu / mean radius) must be positive and finite, got " +
                     std::to_string(radius_ratio));
  if (!(poisson > -1.0 && poisson < 0.5))
    throw InputError("beam bonds: poisson (nu_mu) must lie in (-1, 0.5), got " + std::to_string(poisson));
  if (!(strength > 0.0))
    throw InputError("beam bonds: strength (sigma_f) must be positive, got " + std::to_string(strength));
}

BeamStiffness beam_stiffness(const BeamModel& model, double r_i, double r_j, double rest_length) {
  const double r = model.radius_ratio * 0.5 * (r_i + r_j);
  const double area = M_PI * r * r;
  const double inertia = 0.25 * M_PI * r * r * r * r;
  const double shear_modulus = model.young / (2.0 * (1.0 + model.poisson));
  BeamStiffness k;
  k.rest_length = rest_length;
  k.section_radius = r;
  k.axial = model.young * area / rest_length;
  k.bending = model.young * inertia / rest_length;
  k.torsion = shear_modulus * 2.0 * inertia / rest_length;
  return k;
}

namespace {

struct BeamStrain {
  Vec3 e;               // chord direction
  double length;        // L
  Vec3 phi_first, phi_second;  // end rotations against the chord
  double twist;         // psi
};

BeamStrain strain_of(const BeamEnds& ends) {
  BeamStrain s;
  s.length = ends.chord.norm();
  s.e = ends.chord / s.length;
  s.phi_first = s.e.cross(ends.tangent_first);
  s.phi_second = s.e.cross(ends.tangent_second);
  const Vec3 p = ends.twist_first - ends.twist_first.dot(s.e) * s.e;
  const Vec3 q = ends.twist_second - ends.twist_second.dot(s.e) * s.e;
  s.twist = std::atan2(s.e.dot(p.cross(q)), p.dot(q));
  return s;
}

}  // namespace

BeamLoad beam_load(const BeamStiffness& k, const BeamEnds& ends) {
  const BeamStrain s = strain_of(ends);
  const Vec3 bend_first = -2.0 * k.bending * (2.0 * s.phi_first + s.phi_second);
  const Vec3 bend_second = -2.0 * k.bending * (s.phi_first + 2.0 * s.phi_second);
  const Vec3 twist = k.torsion * s.twist * s.e;
  BeamLoad load;
  load.moment_on_first = bend_first + twist;
  load.moment_on_second = bend_second - twist;
  load.force_on_second = -k.axial * (s.length - k.rest_length) * s.e +
                         s.e.cross(bend_first + bend_second) / s.length;
  return load;
}

double beam_energy(const BeamStiffness& k, const BeamEnds& ends) {
  const BeamStrain s = strain_of(ends);
  const double stretch = s.length - k.rest_length;
  return 0.5 * k.axial * stretch * stretch +
         2.0 * k.bending *
             (s.phi_first.squaredNorm() + s.phi_first.dot(s.phi_second) + s.phi_second.squaredNorm()) +
         0.5 * k.torsion * s.twist * s.twist;
}

BeamMatrix beam_element_matrix(const BeamStiffness& k, const Vec3& e0) {
  const double L = k.rest_length, b = k.bending;
  // Local dofs per end: u1 (axial), u2, u3, theta1 (twist), theta2, theta3.
  BeamMatrix local = BeamMatrix::Zero();
  auto pair = [&](int a, int c, double value) {  // value at (a, c) and (c, a)
    local(a, c) += value;
    if (a != c) local(c, a) += value;
  };
  auto spring = [&](int dof, double stiffness) {  // the same dof at both ends
    pair(dof, dof, stiffness), pair(dof + 6, dof + 6, stiffness), pair(dof, dof + 6, -stiffness);
  };
  spring(0, k.axial);
  spring(3, k.torsion);
  // Bending: deflection u2 with slope theta3 (+theta3 turns axis 1 toward 2),
  // deflection u3 with slope -theta2 (+theta2 turns axis 1 toward -3).
  for (const auto& [v, theta, sign] : {std::tuple{1, 5, 1.0}, std::tuple{2, 4, -1.0}}) {
    const int vi = v, ti = theta, vj = v + 6, tj = theta + 6;
    spring(v, 12 * b / (L * L));
    pair(vi, ti, sign * 6 * b / L), pair(vi, tj, sign * 6 * b / L);
    pair(vj, ti, -sign * 6 * b / L), pair(vj, tj, -sign * 6 * b / L);
    pair(ti, ti, 4 * b), pair(tj, tj, 4 * b), pair(ti, tj, 2 * b);
  }
  Eigen::Matrix3d axes;  // rows: the bond's axes in world coordinates
  const Vec3 t0 = twist_marker(e0);
  axes.row(0) = e0.transpose(), axes.row(1) = t0.transpose(), axes.row(2) = e0.cross(t0).transpose();
  BeamMatrix rotation = BeamMatrix::Zero();
  for (int block = 0; block < 4; ++block) rotation.block<3, 3>(3 * block, 3 * block) = axes;
  return rotation.transpose() * local * rotation;
}

double beam_stress(const BeamStiffness& k, const BeamEnds& ends, const BeamLoad& load) {
  const Vec3 e = ends.chord.normalized();
  const double r = k.section_radius;
  const double area = M_PI * r * r, inertia = 0.25 * M_PI * r * r * r * r;
  const double tension = std::max(0.0, -load.force_on_second.dot(e));
  auto bending = [&](const Vec3& m) { return (m - m.dot(e) * e).norm(); };
  return tension / area + r * std::max(bending(load.moment_on_first), bending(load.moment_on_second)) / inertia;
}

Vec3 twist_marker(const Vec3& e0) {
  // Cross with the axis e0 leans on least: never nearly parallel.
  const Vec3 a = e0.cwiseAbs();
  const Vec3 axis = (a.x() <= a.y() && a.x() <= a.z()) ? Vec3::UnitX()
                    : (a.y() <= a.z())                  ? Vec3::UnitY()
                                                        : Vec3::UnitZ();
  return e0.cross(axis).normalized();
}

double beam_frequency_bound(const BeamStiffness& k, double m_i, double j_i, double m_j, double j_j) {
  const double L = k.rest_length;
  const double ka = k.axial, kt = k.torsion, kb = k.bending;
  const double shear = 12.0 * kb / (L * L), coupling = 6.0 * kb / L;
  // Row sums |K_rc| / sqrt(m_r m_c) of the four blocks of the beam element
  // (axial, torsion, and the two identical bending planes), for each end.
  auto rows = [&](double m, double j, double m_o, double j_o) {
    const double axial = ka / m + ka / std::sqrt(m * m_o);
    const double torsion = kt / j + kt / std::sqrt(j * j_o);
    const double lateral = shear / m + coupling / std::sqrt(m * j) + shear / std::sqrt(m * m_o) +
                           coupling / std::sqrt(m * j_o);
    const double rotation = coupling / std::sqrt(j * m) + 4.0 * kb / j + coupling / std::sqrt(j * m_o) +
                            2.0 * kb / std::sqrt(j * j_o);
    return std::max({axial, torsion, lateral, rotation});
  };
  return std::max(rows(m_i, j_i, m_j, j_j), rows(m_j, j_j, m_i, j_i));
}

}  // namespace ohm

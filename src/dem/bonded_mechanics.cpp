#include "dem/bonded_mechanics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/parallel_for.h"

namespace ohm {

namespace {
Eigen::Quaterniond orientation(const BondedMechanics& m, std::size_t i) {
  return Eigen::Quaterniond(m.qw[i], m.qx[i], m.qy[i], m.qz[i]);
}
}  // namespace

BondedMechanics::BondedMechanics(const Domain& d, const BeamModel& beams)
    : x(d.x), y(d.y), z(d.z), bonds_(d.bonds), x0_(d.x), y0_(d.y), z0_(d.z), radius_(d.radius), model_(beams) {
  beams.validate();
  require_bond_lengths(d, "beam bonds");
  const std::size_t n = d.count(), m = d.bond_count();
  for (auto* v : {&vx, &vy, &vz, &qx, &qy, &qz, &wx, &wy, &wz, &applied_fx, &applied_fy, &applied_fz, &fx,
                  &fy, &fz, &mx, &my, &mz})
    v->assign(n, 0.0);
  qw.assign(n, 1.0);
  driven_.assign(n, 0);
  intact_.assign(m, 1);
  strength_ = beams.strength;
  mass.resize(n);
  inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double density = d.materials[d.material[i]].require(&Material::density, "density", "mechanics");
    mass[i] = density * d.element_volume(i);
    inertia[i] = 0.4 * mass[i] * d.radius[i] * d.radius[i];
  }
  stiffness_.resize(m);
  rest_length_ = bonds_.length;
  rest_direction_.resize(m);
  twist_marker_.resize(m);
  for (std::size_t b = 0; b < m; ++b) {
    const index_t i = bonds_.first[b], j = bonds_.second[b];
    stiffness_[b] = beam_stiffness(beams, d.radius[i], d.radius[j], bonds_.length[b]);
    rest_direction_[b] = (d.position(j) - d.position(i)) / bonds_.length[b];
    twist_marker_[b] = twist_marker(rest_direction_[b]);
  }
  rotation_.assign(n, Eigen::Matrix3d::Identity());
  for (int c = 0; c < 3; ++c) {
    bond_f_[c].assign(m, 0.0);
    bond_m_first_[c].assign(m, 0.0);
    bond_m_second_[c].assign(m, 0.0);
  }
  sums_.resize(n);

  // Stable step: omega_max^2 <= max over elements of the sum of their bonds' bounds.
  bond_bound_.resize(m);
  parallel_for(m, [&](std::size_t b) {
    const index_t i = bonds_.first[b], j = bonds_.second[b];
    bond_bound_[b] = beam_frequency_bound(stiffness_[b], mass[i], inertia[i], mass[j], inertia[j]);
  });
  update_stable_step();
  compute_forces();
}

void BondedMechanics::drive(const ElementSet& set, const Vec3& v, const Vec3& w) {
  for (index_t i : set.elements) {
    if (i < 0 || static_cast<std::size_t>(i) >= count())
      throw InputError("mechanics: element " + std::to_string(i) + " of " + set.origin +
                       " is not in the domain");
    driven_[i] = 1;
    vx[i] = v.x(), vy[i] = v.y(), vz[i] = v.z();
    wx[i] = w.x(), wy[i] = w.y(), wz[i] = w.z();
  }
}

void BondedMechanics::release(const ElementSet& set) {
  for (index_t i : set.elements)
    if (i >= 0 && static_cast<std::size_t>(i) < count()) driven_[i] = 0;
}

void BondedMechanics::set_thermal_strain(const std::vector<double>& strain) {
  if (strain.size() != stiffness_.size())
    throw InputError("mechanics: " + std::to_string(strain.size()) + " thermal strains for " +
                     std::to_string(stiffness_.size()) + " bonds");
  for (std::size_t b = 0; b < strain.size(); ++b) {
    if (!(strain[b] > -1.0) || !std::isfinite(strain[b]))
      throw InputError("mechanics: thermal strain " + std::to_string(strain[b]) + " of bond " + std::to_string(b) +
                       " is not finite and above -1");
    stiffness_[b].rest_length = rest_length_[b] * (1.0 + strain[b]);
  }
}

void BondedMechanics::set_damping(double gamma) {
  if (!(gamma >= 0.0) || !std::isfinite(gamma))
    throw InputError("mechanics: damping must be zero or positive and finite, got " + std::to_string(gamma));
  damping_ = gamma;
  update_stable_step();
}

void BondedMechanics::update_stable_step() {
  const std::size_t n = count();
  double omega2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : omega2)
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (auto k = bonds_.offset[i]; k < bonds_.offset[i + 1]; ++k) s += bond_bound_[bonds_.bond[k]];
    if (contacts_)
      for (auto k = list_.offset[i]; k < list_.offset[i + 1]; ++k)
        if (pair_bond_[k] < 0) {
          const index_t j = list_.neighbor[k];
          s += contact_k_[k] * (1.0 / mass[i] + 1.0 / std::sqrt(mass[i] * mass[j]));
        }
    omega2 = std::max(omega2, s);
  }
  omega2_ = omega2;
  const double gamma = damping_;
  stable_step_ = omega2_ > 0.0 || gamma > 0.0 ? 2.0 / (std::sqrt(omega2_ + 0.25 * gamma * gamma) + 0.5 * gamma) : HUGE_VAL;
}

void BondedMechanics::enable_contacts() {
  contacts_ = true;
  build_contacts();
  compute_forces();
}

double BondedMechanics::contact_skin() const {
  double mean_radius = 0.0;
  for (double r : radius_) mean_radius += r / static_cast<double>(radius_.size());
  return 0.3 * mean_radius;
}

void BondedMechanics::build_contacts() {
  list_.build(x, y, z, radius_, contact_skin());
  index_contacts();
}

void BondedMechanics::index_contacts() {
  const std::size_t n = count();
  const std::size_t entries = list_.neighbor.size();
  pair_bond_.assign(entries, -1);
  contact_d0_.resize(entries);
  contact_k_.resize(entries);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    for (auto k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const index_t j = list_.neighbor[k];
      for (auto a = bonds_.offset[i]; a < bonds_.offset[i + 1]; ++a) {
        const index_t b = bonds_.bond[a];
        if (bonds_.first[b] == j || bonds_.second[b] == j) pair_bond_[k] = b;
      }
      const double touch = radius_[i] + radius_[j];
      if (pair_bond_[k] >= 0) {
        contact_d0_[k] = std::min(touch, rest_length_[pair_bond_[k]]);
        contact_k_[k] = stiffness_[pair_bond_[k]].axial;
      } else {
        const double r_mu = model_.radius_ratio * 0.5 * touch;
        contact_d0_[k] = touch;
        contact_k_[k] = model_.young * M_PI * r_mu * r_mu / touch;
      }
    }
  update_stable_step();
}

std::vector<BondedMechanics::Contact> BondedMechanics::touching() const {
  std::vector<Contact> out;
  for (std::size_t i = 0; i < count(); ++i)
    for_each_contact(i, [&](std::int64_t, index_t j, const Vec3&, double, double overlap) {
      if (j > static_cast<index_t>(i)) out.push_back({static_cast<index_t>(i), j, overlap});
    });
  return out;
}

std::size_t BondedMechanics::touching_count() const {
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < count(); ++i)
    for_each_contact(i, [&](std::int64_t, index_t j, const Vec3&, double, double) {
      pairs += j > static_cast<index_t>(i);
    });
  return pairs;
}

void BondedMechanics::rotate(std::size_t i, const Vec3& theta) {
  const double angle = theta.norm();
  if (angle == 0.0) return;
  Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle)) * orientation(*this, i);
  q.normalize();
  qw[i] = q.w(), qx[i] = q.x(), qy[i] = q.y(), qz[i] = q.z();
}

BeamEnds BondedMechanics::ends_of(std::size_t b) const {
  const index_t i = bonds_.first[b], j = bonds_.second[b];
  const Vec3 &e0 = rest_direction_[b], &t0 = twist_marker_[b];
  const Eigen::Matrix3d &ri = rotation_[i], &rj = rotation_[j];
  return {position(j) - position(i), ri * e0, rj * e0, ri * t0, rj * t0};
}

void BondedMechanics::refresh_rotations() {
  const std::size_t n = count();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) rotation_[i] = orientation(*this, i).toRotationMatrix();
}

void BondedMechanics::compute_forces() { compute_loads(true); }

void BondedMechanics::compute_loads(bool fracture) {
  const std::size_t n = count(), m = bonds_.bond_count();
  refresh_rotations();
  if (contacts_ && list_.stale(x, y, z, radius_)) build_contacts();
  const bool breakable = fracture && std::isfinite(strength_);
  std::size_t newly_broken = 0;  // an integer sum: the same for any thread count
#pragma omp parallel for schedule(static) reduction(+ : newly_broken)
  for (std::size_t b = 0; b < m; ++b) {
    BeamLoad load{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    if (intact_[b]) {
      const BeamEnds ends = ends_of(b);
      load = beam_load(stiffness_[b], ends);
      if (breakable && beam_stress(stiffness_[b], ends, load) > strength_) {
        intact_[b] = 0;
        ++newly_broken;
        load = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
      }
    }
    for (int c = 0; c < 3; ++c) {
      bond_f_[c][b] = load.force_on_second[c];
      bond_m_first_[c][b] = load.moment_on_first[c];
      bond_m_second_[c][b] = load.moment_on_second[c];
    }
  }
  broken_ += newly_broken;
  // Per element, along its bonds in adjacency order.
  parallel_for(n, [&](std::size_t i) {
    Vec3 f(applied_fx[i], applied_fy[i], applied_fz[i]);
    Vec3 moment = Vec3::Zero();
    for (auto k = bonds_.offset[i]; k < bonds_.offset[i + 1]; ++k) {
      const index_t b = bonds_.bond[k];
      const Vec3 fb(bond_f_[0][b], bond_f_[1][b], bond_f_[2][b]);
      if (bonds_.first[b] == static_cast<index_t>(i)) {
        f -= fb;
        moment += Vec3(bond_m_first_[0][b], bond_m_first_[1][b], bond_m_first_[2][b]);
      } else {
        f += fb;
        moment += Vec3(bond_m_second_[0][b], bond_m_second_[1][b], bond_m_second_[2][b]);
      }
    }
    f += contact_force_on(i);
    if (damping_ > 0.0 && !driven_[i]) {  // a driven element's load is what its bonds put on it
      f -= damping_ * mass[i] * velocity(i);
      moment -= damping_ * inertia[i] * angular_velocity(i);
    }
    fx[i] = f.x(), fy[i] = f.y(), fz[i] = f.z();
    mx[i] = moment.x(), my[i] = moment.y(), mz[i] = moment.z();
  });
}

BondedMechanics::Snapshot BondedMechanics::snapshot() const {
  Snapshot s{x, y, z, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, applied_fx, applied_fy, applied_fz, fx, fy, fz, mx, my, mz,
             {}, driven_, intact_, {}, {}, {}, time_, contacts_};
  s.rest_length.resize(stiffness_.size());
  for (std::size_t b = 0; b < stiffness_.size(); ++b) s.rest_length[b] = stiffness_[b].rest_length;
  if (contacts_) list_.build_positions(s.list_x, s.list_y, s.list_z);
  return s;
}

std::array<std::pair<const char*, std::vector<double>*>, 22> BondedMechanics::Snapshot::element_arrays() {
  return {{{"x", &x}, {"y", &y}, {"z", &z}, {"vx", &vx}, {"vy", &vy}, {"vz", &vz}, {"qw", &qw}, {"qx", &qx},
           {"qy", &qy}, {"qz", &qz}, {"wx", &wx}, {"wy", &wy}, {"wz", &wz}, {"applied_fx", &applied_fx},
           {"applied_fy", &applied_fy}, {"applied_fz", &applied_fz}, {"fx", &fx}, {"fy", &fy}, {"fz", &fz},
           {"mx", &mx}, {"my", &my}, {"mz", &mz}}};
}

void BondedMechanics::restore(Snapshot s) {
  const std::size_t n = count(), m = stiffness_.size();
  bool sizes = s.driven.size() == n && s.intact.size() == m && s.rest_length.size() == m;
  for (const auto& [name, v] : s.element_arrays()) sizes = sizes && v->size() == n;
  if (s.contacts) sizes = sizes && s.list_x.size() == n && s.list_y.size() == n && s.list_z.size() == n;
  if (!sizes)
    throw InputError("mechanics: a saved state of " + std::to_string(s.driven.size()) + " elements and " +
                     std::to_string(s.intact.size()) + " bonds does not fit this loop (" + std::to_string(n) + ", " +
                     std::to_string(m) + ")");
  x = std::move(s.x), y = std::move(s.y), z = std::move(s.z), vx = std::move(s.vx), vy = std::move(s.vy),
  vz = std::move(s.vz);
  qw = std::move(s.qw), qx = std::move(s.qx), qy = std::move(s.qy), qz = std::move(s.qz), wx = std::move(s.wx),
  wy = std::move(s.wy), wz = std::move(s.wz);
  applied_fx = std::move(s.applied_fx), applied_fy = std::move(s.applied_fy), applied_fz = std::move(s.applied_fz);
  driven_ = std::move(s.driven);
  intact_ = std::move(s.intact);
  broken_ = static_cast<std::size_t>(std::count(intact_.begin(), intact_.end(), std::uint8_t{0}));
  for (std::size_t b = 0; b < m; ++b) stiffness_[b].rest_length = s.rest_length[b];
  time_ = s.time;
  contacts_ = s.contacts;
  if (contacts_) {  // the same list, so the same stable-step bound and the same sums
    list_.build(s.list_x, s.list_y, s.list_z, radius_, contact_skin());
    index_contacts();
  }
  // The bond loads of this state (they do not depend on velocities; none
  // breaks here: the saved run tests them when it moves next), then the
  // element loads as saved (their drag used the half-step velocities).
  compute_loads(false);
  fx = std::move(s.fx), fy = std::move(s.fy), fz = std::move(s.fz), mx = std::move(s.mx), my = std::move(s.my),
  mz = std::move(s.mz);
}

Vec3 BondedMechanics::contact_force_on(std::size_t i) const {
  Vec3 f = Vec3::Zero();
  for_each_contact(i, [&](std::int64_t k, index_t, const Vec3& d, double distance, double overlap) {
    f -= contact_k_[k] * overlap / distance * d;
  });
  return f;
}

Vec3 BondedMechanics::internal_force_on(std::size_t i) const {
  Vec3 f = contact_force_on(i);
  for (auto k = bonds_.offset[i]; k < bonds_.offset[i + 1]; ++k) {
    const index_t b = bonds_.bond[k];
    const Vec3 fb(bond_f_[0][b], bond_f_[1][b], bond_f_[2][b]);
    f += bonds_.first[b] == static_cast<index_t>(i) ? Vec3(-fb) : fb;
  }
  return f;
}

void BondedMechanics::half_kick(double h) {
  const std::size_t n = count();
  parallel_for(n, [&](std::size_t i) {
    if (driven_[i]) return;
    const double a = h / mass[i], alpha = h / inertia[i];
    vx[i] += a * fx[i], vy[i] += a * fy[i], vz[i] += a * fz[i];
    wx[i] += alpha * mx[i], wy[i] += alpha * my[i], wz[i] += alpha * mz[i];
  });
}

void BondedMechanics::drift(double dt) {
  const std::size_t n = count();
  parallel_for(n, [&](std::size_t i) {
    x[i] += dt * vx[i], y[i] += dt * vy[i], z[i] += dt * vz[i];
    rotate(i, dt * angular_velocity(i));
  });
}

void BondedMechanics::step(double dt, bool force) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("mechanics: the time step must be positive and finite, got " + std::to_string(dt));
  if (dt > stable_step_ && !force)
    throw InputError("mechanics: time step " + std::to_string(dt) + " s exceeds the stable limit " +
                     std::to_string(stable_step_) + " s of the beam network (2 / omega_max)");
  half_kick(0.5 * dt);
  drift(dt);
  compute_forces();
  half_kick(0.5 * dt);
  time_ += dt;
}

MechanicalEnergy BondedMechanics::energy() {
  refresh_rotations();
  MechanicalEnergy e;
  e.translation = 0.5 * sums_.sum([&](std::size_t i) { return mass[i] * velocity(i).squaredNorm(); });
  e.rotation = 0.5 * sums_.sum([&](std::size_t i) { return inertia[i] * angular_velocity(i).squaredNorm(); });
  // Each bond's energy counted once, at its first element (fixed order).
  e.strain = sums_.sum([&](std::size_t i) {
    double s = 0.0;
    for (auto k = bonds_.offset[i]; k < bonds_.offset[i + 1]; ++k) {
      const index_t b = bonds_.bond[k];
      if (bonds_.first[b] == static_cast<index_t>(i) && intact_[b]) s += beam_energy(stiffness_[b], ends_of(b));
    }
    for_each_contact(i, [&](std::int64_t k, index_t j, const Vec3&, double, double overlap) {
      if (j > static_cast<index_t>(i)) s += 0.5 * contact_k_[k] * overlap * overlap;  // once per pair
    });
    return s;
  });
  return e;
}

Domain without_broken_bonds(const Domain& d, const BondedMechanics& m) {
  if (d.bond_count() != m.bonds().bond_count() || d.count() != m.count())
    throw InputError("without_broken_bonds: the domain is not the one the mechanics was built from (" +
                     std::to_string(d.bond_count()) + " bonds against " + std::to_string(m.bonds().bond_count()) + ")");
  Domain out = d;
  BondGraph& g = out.bonds;
  g.first.clear(), g.second.clear(), g.length.clear();
  for (std::size_t b = 0; b < d.bond_count(); ++b) {
    if (!m.intact(b)) continue;
    g.first.push_back(d.bonds.first[b]);
    g.second.push_back(d.bonds.second[b]);
    g.length.push_back(d.bonds.length[b]);
  }
  g.build_adjacency(d.count());
  return out;
}

}  // namespace ohm

#include "dem/dem_system.h"

#include <algorithm>
#include <cmath>

#include "core/parallel_for.h"

namespace ohm {

DemSystem::DemSystem(const Shape* container, double length_unit)
    : container_(container), length_unit_(length_unit) {}

double DemSystem::wall_distance(const Vec3& p) const {
  return container_->distance(p * length_unit_) / length_unit_;
}

Vec3 DemSystem::wall_normal(const Vec3& p) const {
  // h small against an element, large against round-off.
  const Vec3 g = unit_gradient([this](const Vec3& q) { return wall_distance(q); }, p, 1e-4);
  return g.isZero(0.0) ? Vec3(0, 0, 1) : g;
}

double DemSystem::stable_time_step(double safety) const {
  const double m_min = *std::min_element(mass.begin(), mass.end());
  const double k = std::max(parameters_.contact.stiffness, parameters_.wall.stiffness);
  return safety * 2.0 * std::sqrt(m_min / k);
}

void DemSystem::step() {
  half_kick();
  drift();
  refresh_neighbors();
  compute_forces();
  half_kick();
}

void DemSystem::half_kick() {
  const double h = 0.5 * parameters_.time_step;
  parallel_for(count(), [&](std::size_t i) {
    const double a = h / mass[i];
    vx[i] += a * fx[i];
    vy[i] += a * fy[i];
    vz[i] += a * fz[i];
  });
}

void DemSystem::drift() {
  const double dt = parameters_.time_step;
  parallel_for(count(), [&](std::size_t i) {
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
  });
}

void DemSystem::refresh_neighbors() {
  if (neighbors_.stale(x, y, z, radius)) neighbors_.build(x, y, z, radius, parameters_.skin);
}

void DemSystem::compute_forces() {
  refresh_neighbors();
  const std::size_t n = count();
  overlap_sum_.assign(n, 0.0);
  contact_count_.assign(n, 0);
  // Blocks of 4096, as when the packings in benchmarks/results were made
  // (the compaction's growth rate reads these sums, so the block fixes the
  // packing bit for bit).
  if (sums_.size() != n) sums_.resize(n, 4096);
  const LinearContact& contact = parameters_.contact;
  const LinearContact& wall = parameters_.wall;
  const double gamma = parameters_.global_damping;
#pragma omp parallel for schedule(dynamic, 512)
  for (std::size_t i = 0; i < n; ++i) {
    double f[3] = {0, 0, 0};
    for (std::int64_t k = neighbors_.offset[i]; k < neighbors_.offset[i + 1]; ++k) {
      const index_t j = neighbors_.neighbor[k];
      const double d[3] = {x[i] - x[j], y[i] - y[j], z[i] - z[j]};  // from j to i
      const double distance = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double overlap = radius[i] + radius[j] - distance;
      if (overlap <= 0.0 || distance == 0.0) continue;
      const double nrm[3] = {d[0] / distance, d[1] / distance, d[2] / distance};
      const double approach = -((vx[i] - vx[j]) * nrm[0] + (vy[i] - vy[j]) * nrm[1] + (vz[i] - vz[j]) * nrm[2]);
      const double magnitude = contact.normal_force(overlap, approach);
      for (int a = 0; a < 3; ++a) f[a] += magnitude * nrm[a];
      if (static_cast<std::size_t>(j) > i) {  // count each contact once
        const double relative = overlap / (0.5 * (radius[i] + radius[j]));
        overlap_sum_[i] += relative;
        ++contact_count_[i];
      }
    }
    // The container wall: contact with the nearest surface point.
    const Vec3 p(x[i], y[i], z[i]);
    const double dw = wall_distance(p);
    if (dw > -radius[i]) {
      const double overlap = radius[i] + dw;
      const Vec3 outward = wall_normal(p);
      const double approach = vx[i] * outward.x() + vy[i] * outward.y() + vz[i] * outward.z();
      const double magnitude = wall.normal_force(overlap, approach);
      for (int a = 0; a < 3; ++a) f[a] -= magnitude * outward[a];
    }
    fx[i] = f[0] - gamma * mass[i] * vx[i];
    fy[i] = f[1] - gamma * mass[i] * vy[i];
    fz[i] = f[2] - gamma * mass[i] * vz[i];
  }
  stats_.contacts = static_cast<std::size_t>(sums_.sum([&](std::size_t i) { return contact_count_[i]; }));
  const double overlap_total = sums_.sum([&](std::size_t i) { return overlap_sum_[i]; });
  stats_.mean_overlap = stats_.contacts ? overlap_total / static_cast<double>(stats_.contacts) : 0.0;
  stats_.kinetic_energy =
      sums_.sum([&](std::size_t i) { return 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]); });
}

}  // namespace ohm

#include "dem/dem_system.h"

#include <algorithm>
#include <cmath>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "core/parallel_for.h"
#include "core/wide_lanes.h"

namespace ohm {

namespace {
// What the contact sums read of the elements.
struct ElementArrays {
  const double *x, *y, *z, *vx, *vy, *vz, *radius;
};
// Element i's sums over its listed pairs.
struct ContactSums {
  double force[3] = {0, 0, 0};
  double overlap = 0.0;  // of overlap / mean radius, over its pairs with j > i
  index_t contacts = 0;  // its touching pairs with j > i (each contact once)
};

// Pair (i, j) added to i's sums: the linear law along the line of centres.
[[gnu::always_inline]] inline void add_contact(const ElementArrays& e, const LinearContact& law, std::size_t i,
                                               index_t j, ContactSums& s) {
  const double d[3] = {e.x[i] - e.x[j], e.y[i] - e.y[j], e.z[i] - e.z[j]};  // from j to i
  const double reach = e.radius[i] + e.radius[j], square = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  // Most listed pairs are apart (within the skin, not touching): known
  // without the square root where |d|^2 exceeds reach^2 by more than its
  // round-off, so that the pairs kept are those the test below keeps.
  if (square >= reach * reach * (1.0 + 1e-12)) return;
  const double distance = std::sqrt(square);
  const double overlap = reach - distance;
  if (overlap <= 0.0 || distance == 0.0) return;
  const double nrm[3] = {d[0] / distance, d[1] / distance, d[2] / distance};
  const double approach =
      -((e.vx[i] - e.vx[j]) * nrm[0] + (e.vy[i] - e.vy[j]) * nrm[1] + (e.vz[i] - e.vz[j]) * nrm[2]);
  const double magnitude = law.normal_force(overlap, approach);
  for (int a = 0; a < 3; ++a) s.force[a] += magnitude * nrm[a];
  if (static_cast<std::size_t>(j) > i) {
    s.overlap += overlap / (0.5 * reach);
    ++s.contacts;
  }
}

void sum_contacts_plain(const ElementArrays& e, const LinearContact& law, std::size_t i, const index_t* first,
                        const index_t* last, ContactSums& s) {
  for (const index_t* k = first; k < last; ++k) add_contact(e, law, i, *k, s);
}

#if defined(__x86_64__) || defined(__i386__)
// Four pairs at a time in 256-bit vectors: each lane makes the plain
// path's operations in its order (no fused multiply-adds), a pair that
// does not touch gives +0, which leaves a sum's bits as they were (a sum
// that starts at +0 never holds -0), and the lanes are added to the sums
// one after the other in the list's order: the same bits as
// sum_contacts_plain, the many pairs apart costing no mispredicted branch.
[[gnu::target("avx2")]] void sum_contacts_wide(const ElementArrays& e, const LinearContact& law, std::size_t i,
                                               const index_t* first, const index_t* last, ContactSums& s) {
  using P = WideLanes;
  const P x = splat<P>(e.x[i]), y = splat<P>(e.y[i]), z = splat<P>(e.z[i]);
  const P vx = splat<P>(e.vx[i]), vy = splat<P>(e.vy[i]), vz = splat<P>(e.vz[i]);
  const P r = splat<P>(e.radius[i]), zero = splat<P>(0.0);
  const auto me = static_cast<std::int64_t>(i);
  const index_t* k = first;
  for (; last - k >= 4; k += 4) {
    const P d0 = x - gather<P>(e.x, k), d1 = y - gather<P>(e.y, k), d2 = z - gather<P>(e.z, k);
    const P reach = r + gather<P>(e.radius, k);
    const P distance = _mm256_sqrt_pd(d0 * d0 + d1 * d1 + d2 * d2);
    const P overlap = reach - distance;
    const WideMask touching = (overlap > zero) & (distance != zero);
    const P n0 = d0 / distance, n1 = d1 / distance, n2 = d2 / distance;
    const P approach = -((vx - gather<P>(e.vx, k)) * n0 + (vy - gather<P>(e.vy, k)) * n1 + (vz - gather<P>(e.vz, k)) * n2);
    // LinearContact::normal_force, lane by lane
    const P push = splat<P>(law.stiffness) * overlap + splat<P>(law.damping) * approach;
    const P magnitude = push > zero ? push : zero;  // std::max(0.0, push)
    const P f0 = touching ? magnitude * n0 : zero, f1 = touching ? magnitude * n1 : zero,
            f2 = touching ? magnitude * n2 : zero;
    const WideMask counted = touching & (WideMask{k[0], k[1], k[2], k[3]} > WideMask{me, me, me, me});
    const P relative = counted ? overlap / (splat<P>(0.5) * reach) : zero;
    for (int l = 0; l < 4; ++l) {
      s.force[0] += f0[l];
      s.force[1] += f1[l];
      s.force[2] += f2[l];
      s.overlap += relative[l];
    }
    s.contacts -= static_cast<index_t>(counted[0] + counted[1] + counted[2] + counted[3]);  // (true is -1)
  }
  for (; k < last; ++k) add_contact(e, law, i, *k, s);
}
#else
constexpr auto sum_contacts_wide = sum_contacts_plain;
#endif
}  // namespace

DemSystem::DemSystem(const Shape* container, double length_unit)
    : container_(container), length_unit_(length_unit), wide_lanes_(cpu_has_wide_lanes()) {}

void DemSystem::use_wide_lanes(bool wide) { wide_lanes_ = wide && cpu_has_wide_lanes(); }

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
  sum_forces();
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
  if (!neighbors_.stale(x, y, z, radius)) return;
  neighbors_.build(x, y, z, radius, parameters_.skin);
  // Until the next build an element moves and grows by less than half the
  // skin (NeighborList::stale), and the wall's distance, exact or a min / max
  // of exact ones (geometry/shape.h), changes no faster than the element
  // moves: one that can touch the wall before then lies within r + skin of
  // it now. Only those look for the wall.
  const double skin = parameters_.skin;
  near_wall_.resize(count());
  parallel_for(count(), [&](std::size_t i) {
    near_wall_[i] = wall_distance(Vec3(x[i], y[i], z[i])) > -radius[i] - skin;
  });
}

void DemSystem::compute_forces() {
  refresh_neighbors();
  sum_forces();
}

void DemSystem::sum_forces() {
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
  const ElementArrays elements{x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data(), radius.data()};
#pragma omp parallel for schedule(dynamic, 512)
  for (std::size_t i = 0; i < n; ++i) {
    ContactSums sums;
    const index_t* first = neighbors_.neighbor.data() + neighbors_.offset[i];
    const index_t* last = neighbors_.neighbor.data() + neighbors_.offset[i + 1];
    (wide_lanes_ ? sum_contacts_wide : sum_contacts_plain)(elements, contact, i, first, last, sums);
    double(&f)[3] = sums.force;
    overlap_sum_[i] = sums.overlap;
    contact_count_[i] = sums.contacts;
    // The container wall: contact with the nearest surface point.
    const Vec3 p(x[i], y[i], z[i]);
    const double dw = near_wall_[i] ? wall_distance(p) : -radius[i];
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

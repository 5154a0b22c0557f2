#include "packing/compaction.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/space_filling_curve.h"
#include "dem/bond_detection.h"
#include "dem/dem_system.h"
#include "packing/packing_quality.h"

namespace ohm {

namespace {
constexpr double initial_fraction = 0.25;
constexpr double expected_fraction = 0.62;  // to size elements from a count, and back
constexpr double max_growth = 2e-4;         // per step, relative
constexpr std::size_t check_every = 200;

// E[rho^3] for rho uniform in [1 - s, 1 + s].
double mean_cube(double s) {
  if (s == 0.0) return 1.0;
  return (std::pow(1 + s, 4) - std::pow(1 - s, 4)) / (8 * s);
}

void check_parameters(const PackParameters& p) {
  if (!p.shape) throw InputError("ohm.pack: no shape");
  if (!(p.radius_spread >= 0.0 && p.radius_spread < 1.0))
    throw InputError("ohm.pack: radius_spread must lie in [0, 1), got " + std::to_string(p.radius_spread));
  if (!(p.bond_tolerance >= 0.0 && p.bond_tolerance < 0.5))
    throw InputError("ohm.pack: bond_tolerance must lie in [0, 0.5), got " + std::to_string(p.bond_tolerance));
  if (!(p.target_overlap > 0.0 && p.target_overlap < 0.05))
    throw InputError("ohm.pack: target_overlap must lie in (0, 0.05)");
  p.material.validate();
}

std::size_t memory_limit_elements() {
  // About 400 bytes per element during compaction (state, lists, cells);
  // refuse what would need more than half of this machine's memory.
  const double bytes = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  return static_cast<std::size_t>(std::min(0.5 * bytes / 400.0, 2.0e9));
}

// Depth of the deepest point found on a grid: the largest sphere that fits.
double deepest_point(const Shape& s) {
  const Aabb b = s.bounds();
  double deepest = 0.0;
  const int g = 48;
  for (int k = 0; k < g; ++k)
    for (int j = 0; j < g; ++j)
      for (int i = 0; i < g; ++i) {
        const Vec3 p = b.min + b.extent().cwiseProduct(Vec3((i + 0.5) / g, (j + 0.5) / g, (k + 0.5) / g));
        deepest = std::max(deepest, -s.distance(p));
      }
  return deepest;
}
}  // namespace

PackResult pack(const PackParameters& p) {
  const auto start = std::chrono::steady_clock::now();
  check_parameters(p);
  const Shape& shape = *p.shape;
  const Aabb box = shape.bounds();
  const double volume = box.empty() ? 0.0 : shape.volume();
  if (!(volume > 0.0)) throw InputError("ohm.pack: the shape has no volume (" + shape.describe() + ")");

  // Size the elements: N and the mean radius are tied by the packing fraction.
  const double s = p.radius_spread;
  const double unit_sphere = 4.0 / 3.0 * std::numbers::pi * mean_cube(s);
  std::size_t n = p.count;
  double mean_radius = p.mean_radius;
  if (n == 0) {
    if (!(mean_radius > 0.0) || !std::isfinite(mean_radius))
      throw InputError("ohm.pack: give count or a positive mean_radius");
    const double estimate = expected_fraction * volume / (unit_sphere * std::pow(mean_radius, 3));
    if (estimate > static_cast<double>(memory_limit_elements()))
      throw InputError("ohm.pack: mean_radius " + std::to_string(mean_radius) + " m would need about " +
                       std::to_string(static_cast<long long>(estimate)) + " elements, more than this machine can hold (" +
                       std::to_string(memory_limit_elements()) + ")");
    n = static_cast<std::size_t>(std::llround(estimate));
  } else {
    mean_radius = std::cbrt(expected_fraction * volume / (unit_sphere * static_cast<double>(n)));
  }
  if (n > memory_limit_elements())
    throw InputError("ohm.pack: count " + std::to_string(n) + " is more than this machine can hold (" +
                     std::to_string(memory_limit_elements()) + " elements)");
  if (n < 2) throw InputError("ohm.pack: a packing needs at least 2 elements, got " + std::to_string(n));
  const double deepest = deepest_point(shape);
  if (mean_radius * (1 + s) > deepest)
    throw InputError("ohm.pack: " + std::to_string(n) + " elements are too few to fill " + shape.describe() +
                     ": their radius (about " + std::to_string(mean_radius) +
                     " m) exceeds the thickest part of the shape (" + std::to_string(deepest) + " m)");

  // Reduced units: length = mean radius, masses = rho^3, stiffness = 1.
  const double unit = mean_radius;
  DemSystem dem(&shape, unit);
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> base(n);
  for (double& r : base) r = 1.0 - s + 2.0 * s * uniform(rng);
  double solid = 0.0;
  for (double r : base) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  double scale = std::cbrt(initial_fraction * volume / std::pow(unit, 3) / solid);

  dem.x.resize(n);
  dem.y.resize(n);
  dem.z.resize(n);
  const Vec3 lo = box.min / unit, extent = box.extent() / unit;
  const std::size_t max_attempts = 1000 * n + 100000;
  std::size_t attempts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (;;) {
      if (++attempts > max_attempts)
        throw InputError("ohm.pack: could not place the elements inside " + shape.describe() +
                         " (the shape is too thin for elements of this size)");
      const Vec3 q = lo + extent.cwiseProduct(Vec3(uniform(rng), uniform(rng), uniform(rng)));
      if (shape.distance(q * unit) / unit <= -scale * base[i]) {
        dem.x[i] = q.x();
        dem.y[i] = q.y();
        dem.z[i] = q.z();
        break;
      }
    }
  }
  // Curve order from the start, so the DEM loop touches close memory.
  const auto order = morton_order(dem.x, dem.y, dem.z);
  auto reorder = [&](std::vector<double>& v) {
    std::vector<double> out(n);
    for (std::size_t k = 0; k < n; ++k) out[k] = v[order[k]];
    v.swap(out);
  };
  reorder(dem.x);
  reorder(dem.y);
  reorder(dem.z);
  reorder(base);
  dem.vx.assign(n, 0.0);
  dem.vy.assign(n, 0.0);
  dem.vz.assign(n, 0.0);
  dem.fx.assign(n, 0.0);
  dem.fy.assign(n, 0.0);
  dem.fz.assign(n, 0.0);
  dem.mass.resize(n);
  dem.radius.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    dem.mass[i] = base[i] * base[i] * base[i];
    dem.radius[i] = scale * base[i];
  }

  DemParameters params;
  params.contact.stiffness = 1.0;
  params.wall.stiffness = 5.0;  // stiffer walls: elements stay inside to a fraction of a percent
  const double m_mean = 1.0;
  params.contact.damping = LinearContact::damping_for_restitution(0.3, 1.0, 0.5 * m_mean);
  params.wall.damping = LinearContact::damping_for_restitution(0.3, params.wall.stiffness, m_mean);
  params.global_damping = 0.1;
  params.skin = 0.4;
  dem.set_parameters(params);
  params.time_step = dem.stable_time_step(0.1);
  dem.set_parameters(params);
  dem.compute_forces();

  // Grow, throttled by the overlap, until jammed and at rest: overlap on
  // target, the packing fraction creeping by less than 0.1 % over the last
  // 5000 steps, and the kinetic energy small against one contact's energy.
  std::size_t step = 0;
  std::vector<double> scale_history;  // scale at each check
  auto last_print = start;
  const double target = p.target_overlap;
  const double contact_energy = 0.5 * target * target;  // elastic energy of one contact, reduced
  constexpr std::size_t window = 5000 / check_every;
  bool converged = false;
  for (; step < p.max_steps; ++step) {
    const double g = max_growth * std::clamp(1.0 - dem.statistics().mean_overlap / target, -1.0, 1.0);
    scale *= 1.0 + g;
    for (std::size_t i = 0; i < n; ++i) dem.radius[i] = scale * base[i];
    dem.step();
    if ((step + 1) % check_every != 0) continue;
    const ContactStatistics& st = dem.statistics();
    scale_history.push_back(scale);
    const bool on_target = std::abs(st.mean_overlap / target - 1.0) < 0.05;
    const bool settled = scale_history.size() > window &&
                         std::pow(scale / scale_history[scale_history.size() - 1 - window], 3) - 1.0 < 1e-3;
    const double kinetic = st.kinetic_energy / static_cast<double>(n) / contact_energy;
    if (on_target && settled && kinetic < 1e-2) {
      converged = true;
      ++step;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (p.progress && std::chrono::duration<double>(now - start).count() > 2.0 &&
        std::chrono::duration<double>(now - last_print).count() > 2.0) {
      last_print = now;
      std::fprintf(stderr, "ohm.pack: %zu elements, step %zu, %s, packing fraction %.4f, mean overlap %.3f %%\n", n,
                   step + 1, on_target ? "jammed" : "growing",
                   solid * std::pow(scale, 3) / (volume / std::pow(unit, 3)), 100 * st.mean_overlap);
    }
  }
  const double reached = solid * std::pow(scale, 3) / (volume / std::pow(unit, 3));
  if (!converged)
    throw InputError("ohm.pack: compaction did not converge within " + std::to_string(p.max_steps) +
                     " steps (packing fraction " + std::to_string(reached) + ", mean overlap " +
                     std::to_string(100 * dem.statistics().mean_overlap) + " % of a radius, target " +
                     std::to_string(100 * target) + " %); raise max_steps or check the shape");

  PackResult result;
  Domain& d = result.domain;
  d.materials = {p.material};
  d.bond_tolerance = p.bond_tolerance;
  d.container_bounds = box;
  d.container_volume = volume;
  d.container = p.shape;
  for (std::size_t i = 0; i < n; ++i) d.add_element(Vec3(dem.x[i], dem.y[i], dem.z[i]) * unit, dem.radius[i] * unit, 0);
  detect_bonds(d);
  renumber_along_curve(d);
  measure_packing_quality(d, shape);
  result.steps = step;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  d.figures.emplace_back("compaction_steps", static_cast<double>(step));
  d.figures.emplace_back("seed", static_cast<double>(p.seed));
  d.figures.emplace_back("radius_spread", s);
  return result;
}

}  // namespace ohm

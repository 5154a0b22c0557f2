// Speed of the bonded DEM loop (issue 9, point 7): element-steps per second
// of velocity Verlet with beam bonds, on FCC lattices of the paper's cylinder
// (r = 1 mm, l = 5 mm: 12 bonds per interior element, twice a packing's 6.2,
// so a packing of the same count runs about twice as fast), 1 and 2 threads
// in the same run, and whether the two runs agree bit for bit.
//
// Run:    ./build/benchmarks/bench_mechanics [max_elements=1.1e6]
// Prints and writes benchmarks/results/mechanics.csv.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "dem/bonded_mechanics.h"
#include "geometry/cylinder.h"
#include "packing/lattice.h"

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double radius = 1e-3, length = 5e-3;

ohm::Domain cylinder_lattice(double count) {
  // FCC fills pi / (3 sqrt 2) of space: the spacing that gives ~count spheres.
  const double volume = std::numbers::pi * radius * radius * length;
  const double fraction = std::numbers::pi / (3 * std::sqrt(2.0));
  ohm::LatticeParameters p;
  p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, radius, length);
  p.spacing = 2 * std::cbrt(fraction * volume / (count * 4.0 / 3.0 * std::numbers::pi));
  p.arrangement = ohm::Arrangement::fcc;
  p.material.density = 7900;
  return ohm::make_lattice(p);
}

struct Timing {
  double seconds = 0;
  std::vector<double> state;
};

Timing run(const ohm::Domain& d, int threads, int steps) {
  omp_set_num_threads(threads);
  ohm::BeamModel beams;
  beams.young = 200e9;
  beams.radius_ratio = 0.6;
  ohm::BondedMechanics m(d, beams);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (std::size_t i = 0; i < m.count(); ++i) m.vx[i] = u(rng), m.vy[i] = u(rng), m.vz[i] = u(rng);
  const double dt = 0.8 * m.stable_time_step();
  m.step(dt);  // first touch
  const auto t0 = Clock::now();
  for (int s = 0; s < steps; ++s) m.step(dt);
  Timing t;
  t.seconds = since(t0);
  t.state = m.x;
  t.state.insert(t.state.end(), m.qx.begin(), m.qx.end());
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 1.1e6;
  std::filesystem::create_directories("benchmarks/results");
  std::ofstream csv("benchmarks/results/mechanics.csv");
  csv << "elements,bonds,threads,steps,seconds,element_steps_per_second,ratio_to_1_thread,identical\n";
  std::printf("%9s %9s %7s %6s %9s %14s %7s %s\n", "elements", "bonds", "threads", "steps", "seconds",
              "elem-steps/s", "ratio", "same bits");
  for (double target : {1e4, 1e5, 1e6}) {
    if (target > max_elements) break;
    const ohm::Domain d = cylinder_lattice(target);
    // About 2e8 bond loads per run: ~2 s on one thread.
    const int steps = std::max(20, static_cast<int>(2e7 / static_cast<double>(d.bond_count())));
    const Timing one = run(d, 1, steps), two = run(d, 2, steps);
    for (const auto& [threads, t] : {std::pair{1, &one}, std::pair{2, &two}}) {
      const double rate = static_cast<double>(d.count()) * steps / t->seconds;
      const bool same = one.state == two.state;
      std::printf("%9zu %9zu %7d %6d %9.3f %14.4g %7.2f %s\n", d.count(), d.bond_count(), threads, steps,
                  t->seconds, rate, one.seconds / t->seconds, same ? "yes" : "NO");
      csv << d.count() << ',' << d.bond_count() << ',' << threads << ',' << steps << ',' << t->seconds << ','
          << rate << ',' << one.seconds / t->seconds << ',' << (same ? 1 : 0) << '\n';
    }
  }
}

// Speed of the bonded DEM loop (issue 9, point 7): element-steps per second
// of velocity Verlet with beam bonds, on FCC lattices of the paper's cylinder
// (r = 1 mm, l = 5 mm: 12 bonds per interior element, twice a packing's 6.2,
// so a packing of the same count runs about twice as fast), 1 and 2 threads
// in the same run, and whether the two runs agree bit for bit; then the
// same with contacts between fragments on (none touch in an intact body:
// the price of their neighbour list and checks).
//
// Run:    ./build/benchmarks/bench_mechanics [max_elements=1.1e6]
// Prints and writes benchmarks/results/mechanics.csv.
//
// And the coupled loop's costs (issue 9, point 7): the same cylinders held
// at zmin, pulled at zmax until they break (beams fail at 2e-3 of strain),
// 1 V between the end faces, the electrical network re-solved (warm-started
// CG) whenever bonds break or a length moves by 1e-3; time in mechanics and
// in the electrical re-solves, 2 threads.
// Run:    ./build/benchmarks/bench_mechanics coupled [max_elements=1.1e5]
// Prints and writes benchmarks/results/mechanics_coupled.csv.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "dem/bonded_mechanics.h"
#include "scene/time_loop.h"
#include "geometry/cylinder.h"
#include "packing/lattice.h"
#include "results_csv.h"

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

Timing run(const ohm::Domain& d, int threads, int steps, bool contacts = false) {
  omp_set_num_threads(threads);
  ohm::BeamModel beams;
  beams.young = 200e9;
  beams.radius_ratio = 0.6;
  ohm::BondedMechanics m(d, beams);
  if (contacts) m.enable_contacts();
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
// The coupled pull of a cylinder of `d`, `steps` mechanical steps.
void coupled_row(ohm::Domain d, int steps, std::ofstream& csv) {
  d.materials[0].resistivity = 0.73e-6;
  ohm::Scene s;
  s.domain = std::make_shared<ohm::Domain>(std::move(d));
  ohm::MechanicsSettings m;
  m.beams.young = 2.3e13;  // as calibrated on a packing (lua/cases/notched_tension.lua)
  m.beams.radius_ratio = 0.24;
  m.beams.strength = 2e-3 * m.beams.young;
  m.damping = 2e6;
  m.contacts = true;
  s.mechanics.emplace(*s.domain, m);
  s.electric.emplace();
  // cg: the solver of the figures in benchmarks/README.md (measured before ssor-cg became the default)
  s.electric->settings.solver.name = "cg";
  s.electric->surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
  // The end layers of the lattice (its last layer need not touch the box's face).
  const auto [lo, hi] = std::minmax_element(s.domain->z.begin(), s.domain->z.end());
  std::vector<ohm::index_t> bottom, top;
  for (std::size_t i = 0; i < s.domain->count(); ++i) {
    if (s.domain->z[i] < *lo + 0.5 * s.domain->radius[i]) bottom.push_back(static_cast<ohm::index_t>(i));
    if (s.domain->z[i] > *hi - 0.5 * s.domain->radius[i]) top.push_back(static_cast<ohm::index_t>(i));
  }
  s.electric->conditions.potentials.push_back({"bottom", bottom, 1.0});
  s.electric->conditions.potentials.push_back({"top", top, 0.0});
  s.solve_electric();
  // Fast enough that the breaking strain (2e-3 of the length) comes at 60 % of the run.
  const double dt = s.mechanics->loop->stable_time_step();
  const double speed = 2e-3 * length / (0.6 * steps * dt);
  s.mechanics->add({"base", bottom, ohm::MechanicalLoad::Kind::fixed, ohm::Vec3::Zero()});
  s.mechanics->add({"grip", top, ohm::MechanicalLoad::Kind::velocity, ohm::Vec3(0, 0, speed)});
  ohm::RunSettings r;
  r.duration = steps * dt;
  r.progress = false;
  const ohm::RunReport report = ohm::run(s, r);
  const double share = report.electric_seconds / report.seconds;
  std::printf("%9zu %9zu %6zu %7.3f %9zu %9d %10.3f %10.3f %10.3f %7.1f %%\n", s.domain->count(),
              s.domain->bond_count(), report.mechanical_steps, speed, report.electric_solves,
              static_cast<int>(s.mechanics->loop->broken_count()), report.mechanical_seconds, report.electric_seconds,
              report.seconds, 100 * share);
  csv << s.domain->count() << ',' << s.domain->bond_count() << ',' << report.mechanical_steps << ',' << speed << ','
      << report.electric_solves << ',' << s.mechanics->loop->broken_count() << ',' << report.mechanical_seconds << ','
      << report.electric_seconds << ',' << report.seconds << ',' << share << '\n';
}

int coupled(double max_elements) {
  omp_set_num_threads(2);
  std::ofstream csv = results_csv("mechanics_coupled.csv",
                                  "elements,bonds,steps,speed,electric_solves,broken_bonds,mechanics_seconds,"
                                  "electric_seconds,run_seconds,electric_share");
  std::printf("%9s %9s %6s %7s %9s %9s %10s %10s %10s %8s\n", "elements", "bonds", "steps", "m/s", "solves",
              "broken", "mech s", "electric s", "run s", "electric");
  for (const auto& [target, steps] : {std::pair{1e4, 2000}, std::pair{1e5, 800}, std::pair{1e6, 300}}) {
    if (target > max_elements) break;
    coupled_row(cylinder_lattice(target), steps, csv);
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  std::filesystem::create_directories("benchmarks/results");
  if (argc > 1 && std::string(argv[1]) == "coupled") return coupled(argc > 2 ? std::atof(argv[2]) : 1.1e5);
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 1.1e6;
  std::ofstream csv = results_csv("mechanics.csv",
                                  "elements,bonds,threads,contacts,steps,seconds,element_steps_per_second,"
                                  "ratio_to_1_thread_no_contacts,identical");
  std::printf("%9s %9s %7s %6s %9s %14s %7s %s\n", "elements", "bonds", "threads", "steps", "seconds",
              "elem-steps/s", "ratio", "same bits");
  for (double target : {1e4, 1e5, 1e6}) {
    if (target > max_elements) break;
    const ohm::Domain d = cylinder_lattice(target);
    // About 2e8 bond loads per run: ~2 s on one thread.
    const int steps = std::max(20, static_cast<int>(2e7 / static_cast<double>(d.bond_count())));
    const Timing one = run(d, 1, steps), two = run(d, 2, steps);
    // With contacts between fragments on (none touch: what their search and check cost).
    const Timing one_c = run(d, 1, steps, true), two_c = run(d, 2, steps, true);
    for (const auto& [threads, t, contacts] : {std::tuple{1, &one, false}, std::tuple{2, &two, false},
                                               std::tuple{1, &one_c, true}, std::tuple{2, &two_c, true}}) {
      const double rate = static_cast<double>(d.count()) * steps / t->seconds;
      const bool same = contacts ? one_c.state == two_c.state && one_c.state == one.state : one.state == two.state;
      std::printf("%9zu %9zu %7d %6d %9.3f %14.4g %7.2f %s%s\n", d.count(), d.bond_count(), threads, steps,
                  t->seconds, rate, one.seconds / t->seconds, same ? "yes" : "NO", contacts ? " (contacts on)" : "");
      csv << d.count() << ',' << d.bond_count() << ',' << threads << ',' << (contacts ? 1 : 0) << ',' << steps << ','
          << t->seconds << ',' << rate << ',' << one.seconds / t->seconds << ',' << (same ? 1 : 0) << '\n';
    }
  }
}

// Joule heating validations a and b of issue 6 against element count.
// Usage:  ./build/benchmarks/bench_thermal [max_elements=10000]
// Prints: for packed cylinders (r = 1 mm, l = 5 mm, AISI 304L, seed 1) of
//         1000, 2000, 5000, 10000, ... elements:
//         a. adiabatic, 1 V, 1 ms: the capacity-weighted mean temperature
//            rise against (V/l)^2 / (rho_e rho_c c) t, the heat put in
//            against V^2 / R_th t, and the sum of capacities against rho_c V;
//         b. both end faces held at 293.15 K, 0.05 V: the peak temperature
//            rise against (V/l)^2 l^2 / (8 rho_e lambda);
//         with the wall time of the run and of the steady solve.
//         CSV: benchmarks/results/thermal.csv.
//         ./build/benchmarks/bench_thermal implicit (1 thread): 20 implicit
//         steps at 50 times the explicit limit on a 20 000-element lattice
//         cylinder, for cg, ssor-cg and amg-cg, with the step's operator and
//         solver set-up kept (as a run does) against both made afresh at
//         every step (a new HeatConduction each step), interleaved, best of 3.
//         ./build/benchmarks/bench_thermal sweeps [packing.h5] (1 thread):
//         ssor-cg's sweeps in slabs between the held faces against the
//         Morton curve, steady state and implicit steps, iterations and
//         times in turns (packs 5000 elements unless given).
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "electric/transmission_surface.h"
#include "geometry/cylinder.h"
#include "io/state_file.h"
#include "packing/compaction.h"
#include "packing/lattice.h"
#include "scene/time_loop.h"
#include "results_csv.h"

namespace {
constexpr double radius = 1e-3, length = 5e-3, rho_e = 0.73e-6, density = 7900, heat = 500, lambda = 15;

ohm::Scene scene(std::shared_ptr<ohm::Domain> d, double volts) {
  ohm::Scene s;
  s.domain = std::move(d);
  s.electric.emplace();
  // cg: the solver of the figures in benchmarks/README.md (measured before ssor-cg became the default)
  s.electric->settings.solver.name = "cg";
  s.electric->settings.solver.tolerance = 1e-12;
  s.electric->surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
  s.electric->conditions.potentials.push_back({"top", ohm::face_elements(*s.domain, ohm::Face::zmin).elements, volts});
  s.electric->conditions.potentials.push_back({"bottom", ohm::face_elements(*s.domain, ohm::Face::zmax).elements, 0.0});
  s.thermal.emplace();
  s.thermal->settings.solver.name = "cg";
  s.thermal->surfaces = s.electric->surfaces;
  return s;
}
// What keeping the implicit step's set-up between steps saves.
void implicit_set_up() {
  using Clock = std::chrono::steady_clock;
  omp_set_num_threads(1);
  ohm::LatticeParameters p;
  p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, radius, length);
  p.spacing = length / 50;
  p.material.resistivity = rho_e;
  p.material.density = density;
  p.material.specific_heat = heat;
  p.material.conductivity = lambda;
  ohm::Scene s = scene(std::make_shared<ohm::Domain>(ohm::make_lattice(p)), 1.0);
  s.solve_electric();
  std::printf("%zu elements, 20 implicit steps at 50 x the explicit limit, tolerance 1e-10, 1 thread\n",
              s.domain->count());
  for (const char* solver : {"cg", "ssor-cg", "amg-cg"}) {
    ohm::SolverSettings settings;
    settings.name = solver;
    settings.tolerance = 1e-10;
    double best[2] = {1e300, 1e300};  // [0] kept, [1] afresh at every step
    for (int round = 0; round < 3; ++round)
      for (int k = 0; k < 2; ++k) {
        const ohm::HeatConduction kept = s.heat_conduction();
        const std::vector<double> Q = kept.sources(s.joule_power());
        const double dt = 50 * kept.explicit_step_limit();
        std::vector<double> T = s.temperature();
        const auto t0 = Clock::now();
        for (int step = 0; step < 20; ++step) {
          if (k == 0) kept.step_implicit(T, Q, dt, settings);
          else s.heat_conduction().step_implicit(T, Q, dt, settings);
        }
        best[k] = std::min(best[k], std::chrono::duration<double>(Clock::now() - t0).count());
      }
    std::printf("%8s: kept %.1f ms, afresh at every step %.1f ms, ratio %.2f\n", solver, 1e3 * best[0], 1e3 * best[1],
                best[0] / best[1]);
  }
}

// ssor-cg's sweeps in heat conduction: in slabs from the hottest held face
// to the coldest (what a run does) against the element order (the Morton
// curve, forced by one level for every element), on a packed cylinder
// (`packing`, or 5000 elements packed afresh) with its end faces held at
// 400 and 300 K: the steady state, and five implicit steps of 1e-4, 1e-2
// and 1 s from 300 K. The two take turns, best of 5; 1 thread, tolerance
// 1e-10. CSV: benchmarks/results/thermal_sweeps.csv.
void sweeps(const std::string& packing) {
  using Clock = std::chrono::steady_clock;
  omp_set_num_threads(1);
  ohm::Domain d;
  if (!packing.empty()) {
    d = ohm::load_domain(packing);
  } else {
    ohm::PackParameters p;
    p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, radius, length);
    p.count = 5000;
    p.seed = 1;
    p.progress = false;
    d = ohm::pack(p).domain;
  }
  for (ohm::Material& m : d.materials)
    m.density = density, m.specific_heat = heat, m.conductivity = lambda;
  ohm::ThermalConditions bc;
  bc.fixed.push_back({"hot", ohm::face_elements(d, ohm::Face::zmin).elements, 400.0});
  bc.fixed.push_back({"cold", ohm::face_elements(d, ohm::Face::zmax).elements, 300.0});
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  const std::vector<std::int32_t> one_level(d.count(), 0);
  const std::vector<double> Q(d.count(), 0.0);
  std::ofstream csv = results_csv("thermal_sweeps.csv", "elements,solve,dt,order,iterations,seconds");
  std::printf("ssor-cg in heat conduction, %zu packed elements, ends at 400 and 300 K, tolerance 1e-10, 1 thread\n",
              d.count());
  std::printf("%22s %10s %10s %10s %10s %8s\n", "solve", "slabs it", "curve it", "slabs ms", "curve ms", "ratio");
  for (const double dt : {0.0, 1e-4, 1e-2, 1.0}) {  // 0: the steady state
    int iterations[2] = {};
    double best[2] = {1e300, 1e300};  // [0] slabs, [1] curve
    for (int round = 0; round < 5; ++round)
      for (int k = 0; k < 2; ++k) {
        ohm::SolverSettings settings;
        settings.name = "ssor-cg";
        settings.tolerance = 1e-10;
        if (k == 1) settings.sweep_levels = &one_level;
        const ohm::HeatConduction h(d, ohm::build_thermal_network(d, surfaces), bc);
        std::vector<double> T(d.count(), 300.0);
        h.impose(T);
        const auto t0 = Clock::now();
        int total = 0;
        if (dt == 0.0)
          total = h.steady(T, Q, settings).iterations;
        else
          for (int step = 0; step < 5; ++step) total += h.step_implicit(T, Q, dt, settings).iterations;
        best[k] = std::min(best[k], std::chrono::duration<double>(Clock::now() - t0).count());
        iterations[k] = total;
      }
    const std::string solve = dt == 0.0 ? "steady state" : "5 steps of " + std::to_string(dt).substr(0, 6) + " s";
    std::printf("%22s %10d %10d %10.3f %10.3f %8.2f\n", solve.c_str(), iterations[0], iterations[1], 1e3 * best[0],
                1e3 * best[1], best[0] / best[1]);
    for (int k = 0; k < 2; ++k)
      csv << d.count() << "," << (dt == 0.0 ? "steady" : "implicit") << "," << dt << "," << (k ? "curve" : "slabs")
          << "," << iterations[k] << "," << best[k] << "\n";
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "implicit") {
    implicit_set_up();
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "sweeps") {
    sweeps(argc > 2 ? argv[2] : "");
    return 0;
  }
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 10000;
  std::ofstream csv = results_csv("thermal.csv",
                                  "elements,mean_radius_um,rise_error_percent,heat_error_percent,"
                                  "capacity_error_percent,peak_error_percent,run_seconds,steady_seconds");
  const double area = std::numbers::pi * radius * radius;
  const double rate = (1.0 / length) * (1.0 / length) / (rho_e * density * heat);  // K/s at 1 V
  const double peak = 0.05 * 0.05 / (8 * rho_e * lambda);                          // K at 0.05 V
  std::printf("Joule heating validations, OMP_NUM_THREADS=%d: a. adiabatic 1 V, 1 ms (continuum %.3f K/ms); "
              "b. steady, ends at 293.15 K, 0.05 V (continuum peak %.4f K)\n",
              omp_get_max_threads(), 1e-3 * rate, peak);
  std::printf("%8s %7s | %10s %10s %10s %8s | %10s %8s\n", "elements", "r um", "a. rise %", "heat %", "C %", "run s",
              "b. peak %", "solve s");
  for (double count : {1000.0, 2000.0, 5000.0, 10000.0, 20000.0, 40000.0}) {
    if (count > max_elements) break;
    ohm::PackParameters p;
    p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, radius, length);
    p.count = static_cast<std::size_t>(count);
    p.material = {"AISI 304L", density, 210e9, 0.3, rho_e, heat, lambda};
    p.progress = false;
    const auto d = std::make_shared<ohm::Domain>(ohm::pack(p).domain);
    double mean_radius = 0;
    for (double r : d->radius) mean_radius += r / static_cast<double>(d->count());

    ohm::Scene a = scene(d, 1.0);
    const ohm::HeatConduction h = a.heat_conduction();
    const double before = h.stored_heat(a.temperature());
    ohm::RunSettings rs;
    rs.duration = 1e-3;
    rs.progress = false;
    const ohm::RunReport run = ohm::run(a, rs);
    const double stored = h.stored_heat(a.temperature()) - before;
    double capacity = 0;
    for (double c : h.network().capacity) capacity += c;
    const double rise_error = 100 * (stored / capacity / (rate * 1e-3) - 1);
    const double heat_error = 100 * (stored / (1.0 / (rho_e * length / area) * 1e-3) - 1);
    const double capacity_error = 100 * (capacity / (density * heat * area * length) - 1);

    ohm::Scene b = scene(d, 0.05);
    b.thermal->conditions.fixed.push_back({"top", b.electric->conditions.potentials[0].elements, 293.15});
    b.thermal->conditions.fixed.push_back({"bottom", b.electric->conditions.potentials[1].elements, 293.15});
    const ohm::HeatConduction hb = b.heat_conduction();
    std::vector<double>& T = b.temperature();
    const ohm::SolveReport steady = hb.steady(T, hb.sources(b.joule_power()), b.thermal->settings.solver);
    double top = 0;
    for (double t : T) top = std::max(top, t - 293.15);
    const double peak_error = 100 * (top / peak - 1);

    std::printf("%8zu %7.1f | %+10.2f %+10.2f %+10.2f %8.3f | %+10.2f %8.3f\n", d->count(), 1e6 * mean_radius,
                rise_error, heat_error, capacity_error, run.seconds, peak_error, steady.seconds);
    std::fflush(stdout);
    csv << d->count() << "," << 1e6 * mean_radius << "," << rise_error << "," << heat_error << "," << capacity_error
        << "," << peak_error << "," << run.seconds << "," << steady.seconds << "\n";
  }
}

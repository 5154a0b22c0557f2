// The paper's electrical tables, reproduced.
//
// Run:    OMP_NUM_THREADS=2 ./build/benchmarks/bench_electric [max_count] [seeds] [csv_prefix]
//         (defaults 20000, 3, benchmarks/results/electric)
// Prints: Table 3: for the cylinder r = 1 mm, l = 5 mm at 1000 .. max_count
//         elements and each seed, R from the matrix-free CG against
//         rho_e l / A, with the element count and the solve time.
//         Table 1: on the 5000-element cylinder, the time of each solver
//         (best of 5) with 1 thread, and the matrix-free CG with 2 threads,
//         as ratios to the matrix-free CG on 1 thread, all in this run.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>

#include "electric/electric_solve.h"
#include "geometry/cylinder.h"
#include "packing/compaction.h"

namespace {
ohm::Domain cylinder(std::size_t count, std::uint64_t seed) {
  ohm::PackParameters p;
  p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, 1e-3, 5e-3);
  p.count = count;
  p.seed = seed;
  p.material.resistivity = 0.73e-6;
  p.progress = false;
  return ohm::pack(p).domain;
}

ohm::ElectricalConditions faces(const ohm::Domain& d) {
  ohm::ElectricalConditions bc;
  bc.potentials.push_back({"top", ohm::face_elements(d, ohm::Face::zmin).elements, 1.0});
  bc.potentials.push_back({"bottom", ohm::face_elements(d, ohm::Face::zmax).elements, 0.0});
  return bc;
}
}  // namespace

int main(int argc, char** argv) {
  const double max_count = argc > 1 ? std::atof(argv[1]) : 20000;
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 3;
  const std::string prefix = argc > 3 ? argv[3] : "benchmarks/results/electric";
  std::filesystem::create_directories(std::filesystem::path(prefix).parent_path());
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  const double r_th = 0.73e-6 * 5e-3 / (std::numbers::pi * 1e-6);
  ohm::ElectricSettings cg;
  cg.solver.tolerance = 1e-10;

  std::ofstream t3(prefix + "_uniform_cylinder.csv");
  t3 << "elements,seed,mean_radius_um,bonds,resistance,analytic,error_percent,iterations,solve_seconds\n";
  std::printf("Table 3: uniform cylinder, R against rho_e l / A = %.6e ohm (OMP_NUM_THREADS=%d)\n", r_th,
              omp_get_max_threads());
  std::printf("%8s %5s %8s %8s %14s %9s %6s %9s\n", "elements", "seed", "r_mean", "bonds", "R ohm", "error %",
              "iter", "solve s");
  for (std::size_t count : {1000, 2000, 5000, 10000, 20000}) {
    if (static_cast<double>(count) > max_count) break;
    for (int seed = 1; seed <= seeds; ++seed) {
      const ohm::Domain d = cylinder(count, static_cast<std::uint64_t>(seed));
      const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
      const auto r = ohm::solve_electric(d, net, faces(d), cg);
      double mean_radius = 0;
      for (double x : d.radius) mean_radius += x;
      mean_radius /= static_cast<double>(d.count());
      const double error = 100 * (r.resistance - r_th) / r_th;
      std::printf("%8zu %5d %8.1f %8zu %14.6e %+9.2f %6d %9.4f\n", d.count(), seed, 1e6 * mean_radius,
                  d.bond_count(), r.resistance, error, r.report.iterations, r.report.seconds);
      std::fflush(stdout);
      t3 << d.count() << "," << seed << "," << 1e6 * mean_radius << "," << d.bond_count() << "," << r.resistance
         << "," << r_th << "," << error << "," << r.report.iterations << "," << r.report.seconds << "\n";
    }
  }

  // Table 1: solver times on one 5000-element domain, same conditions.
  const ohm::Domain d = cylinder(5000, 1);
  const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
  const auto bc = faces(d);
  auto best_of_5 = [&](const char* solver, int threads, double& resistance) {
    omp_set_num_threads(threads);
    ohm::ElectricSettings s = cg;
    s.solver.name = solver;
    double best = 1e300;
    for (int k = 0; k < 5; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = ohm::solve_electric(d, net, bc, s);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      resistance = r.resistance;
    }
    return best;
  };
  std::ofstream t1(prefix + "_solvers.csv");
  t1 << "solver,threads,seconds,ratio_to_cg_1thread,resistance\n";
  double r_cg = 0;
  const double base = best_of_5("cg", 1, r_cg);
  std::printf("\nTable 1: solvers on %zu elements, %zu bonds (whole solve_electric call, best of 5)\n", d.count(),
              d.bond_count());
  std::printf("%10s %8s %10s %8s %16s   paper (i7-4980HQ, 1 core)\n", "solver", "threads", "ms", "ratio",
              "R ohm");
  const struct {
    const char* solver;
    int threads;
    const char* paper;
  } rows[] = {{"cg", 1, "CG 24 ms"},     {"cg", 2, ""},       {"eigen-cg", 1, ""},
              {"cholesky", 1, "33 ms"}, {"ldlt", 1, ""},     {"lu", 1, "114 ms"}};
  for (const auto& row : rows) {
    double resistance = 0;
    const double t = (row.solver == std::string("cg") && row.threads == 1) ? base : best_of_5(row.solver, row.threads, resistance);
    if (row.solver == std::string("cg") && row.threads == 1) resistance = r_cg;
    std::printf("%10s %8d %10.2f %8.2f %16.9e   %s\n", row.solver, row.threads, 1e3 * t, t / base, resistance, row.paper);
    t1 << row.solver << "," << row.threads << "," << t << "," << t / base << "," << resistance << "\n";
  }
  std::printf("wrote %s_uniform_cylinder.csv and %s_solvers.csv\n", prefix.c_str(), prefix.c_str());
}

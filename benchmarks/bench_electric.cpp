// The paper's electrical tables, measured here.
//
// Run:    ./build/benchmarks/bench_electric accuracy [max_count] [seeds] [min_count]   (OMP_NUM_THREADS=2)
//         ./build/benchmarks/bench_electric solvers [max_elements]         (threads set inside)
// Prints: accuracy: Table 3 of the paper beside ours: for the cylinder
//         r = 1 mm, l = 5 mm at 1000 .. max_count elements (default 20000)
//         and 3 seeds, the mean radius, the error of R against rho_e l / A
//         for each seed and their mean, and the wall time of the packing and
//         of the solve; 40000 and 80000 (no paper row) when max_count
//         allows. CSV: benchmarks/results/electric_accuracy.csv; with
//         min_count, the rows below it are kept from the CSV already there,
//         so the large sizes can be run on their own.
//         solvers: Table 1: on the 5000-element packed cylinder and on cubic
//         lattices of ~10^5 and ~10^6 elements, with 1 thread: our
//         matrix-free CG (Jacobi-, multigrid- and SSOR-preconditioned), eigen-cg,
//         cholesky (LLT) and lu (factorisation and solve timed apart), to the
//         relative residual 1e-10, plus our CGs with 2 threads; time, iterations, ratio to our cg on 1 thread, and
//         cg's and ssor-cg's (the default) time per iteration against the
//         memory-bandwidth bound (bytes one iteration moves / measured triad
//         bandwidth); then the floor of a CG at ssor-cg's iterations (one
//         product with K each, plus the part of the call every solver
//         shares) and, at 5000 elements, the target read on this machine
//         (eigen-cg-d, the paper's method, / 20).
//         CSV: benchmarks/results/electric_solvers.csv, electric_floor.csv.
//         ./build/benchmarks/bench_electric solvers_packed [count=1e5] [domain.h5]:
//         the same on a packed cylinder of count elements only (the packing
//         takes ~10 ms per element on 2 threads; with domain.h5 it is loaded
//         from that state file when the file holds count elements, else
//         packed and saved there for the next run); CSV
//         electric_solvers_packed.csv, electric_floor_packed.csv.
//         ./build/benchmarks/bench_electric ssor [max_elements=1e6] [packing.h5]:
//         ssor-cg's relaxation factor and block size on the same domains
//         (iterations, time on 1 and 2 threads), and on the packing saved in
//         packing.h5 if given (solvers_packed's file); CSV electric_ssor.csv.
//         Then the automatic factor on the ~10^5 lattice shifted and with
//         random conductances (if max_elements allows it); CSV
//         electric_ssor_variants.csv.
//         ./build/benchmarks/bench_electric lanes [max_elements=1e5]
//         [packing_20000.h5] [packing_100000.h5]: ssor-cg's sweeps in
//         256-bit vectors against row by row, on the 5000- and 20 000-
//         element packings (the latter read from or saved to the file), the
//         10^5 packing if its file is given, and the ~10^5 lattice (one
//         thread, taking turns); CSV electric_ssor_lanes.csv.
//         ./build/benchmarks/bench_electric regions [max_elements=1e5]: what
//         entering an OpenMP region costs (an empty parallel loop, 1 and 2
//         threads), and whole solves of cg and ssor-cg on the Table 1
//         domains with loops below core/parallel_for.h's threshold run on
//         one thread (the default) against every loop shared (as before it),
//         on 2 threads (on one, every loop runs on it either way),
//         interleaved, best of 5; CSV electric_regions.csv.
//         ./build/benchmarks/bench_electric warm [packing.h5]: the residual
//         each solver reports against b - K u measured from its potentials,
//         from zero and from far warm starts, on the 5000-element packing
//         (or the one saved in packing.h5), and what measuring it costs;
//         CSV electric_warm_starts.csv.
//         ./build/benchmarks/bench_electric kept [max_elements=1e5]
//         [packing_20000.h5]: 20 warm-started re-solves of drifting
//         conductances with ssor-cg's split kept between them (SolverKept)
//         against set up afresh, on the 5000 and 20 000 packings and the
//         ~10^5 lattice (1 thread, taking turns); CSV electric_kept.csv.
//         ./build/benchmarks/bench_electric deflated [max_elements=1.1e6]
//         [packing_20000.h5]: deflated-ssor-cg against ssor-cg, whole
//         solves from zero in turns at the automatic rows per aggregate
//         (256, or elements / 1024 above 2^18) and at 64 and 1024, on the 5000 and 20 000 packings and the ~10^5 and
//         ~10^6 lattices (1 thread); CSV electric_deflated.csv.
#include <omp.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/parallel_for.h"
#include "free_system.h"
#include "results_csv.h"
#include "electric/deflation.h"
#include "electric/electric_solve.h"
#include "electric/network_laplacian.h"
#include "electric/residual_check.h"
#include "electric/ssor_cg.h"
#include "electric/sweep_order.h"
#include "geometry/cylinder.h"
#include "io/state_file.h"
#include "packing/compaction.h"
#include "packing/lattice.h"

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

ohm::ShapePtr paper_cylinder() { return std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, 1e-3, 5e-3); }

ohm::Domain packed(std::size_t count, std::uint64_t seed) {
  ohm::PackParameters p;
  p.shape = paper_cylinder();
  p.count = count;
  p.seed = seed;
  p.material.resistivity = 0.73e-6;
  p.progress = false;
  return ohm::pack(p).domain;
}

ohm::ElectricalConditions end_faces(const ohm::Domain& d) {
  ohm::ElectricalConditions bc;
  bc.potentials.push_back({"top", ohm::face_elements(d, ohm::Face::zmin).elements, 1.0});
  bc.potentials.push_back({"bottom", ohm::face_elements(d, ohm::Face::zmax).elements, 0.0});
  return bc;
}

const double r_th = 0.73e-6 * 5e-3 / (std::numbers::pi * 1e-6);

void accuracy(double max_count, int seeds, double min_count) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  ohm::ElectricSettings cg;
  cg.solver.name = "cg";
  cg.solver.tolerance = 1e-10;
  struct PaperRow {
    std::size_t n;
    double radius, e1, e2, e3;
  };
  const PaperRow paper[] = {{1000, 133, 6.08, 10.51, 9.19},
                            {2000, 106, 12.28, 12.57, 15.56},
                            {5000, 78, 4.11, 5.80, 4.04},
                            {10000, 62, 4.41, 3.60, 3.31},
                            {20000, 49, 2.60, 2.92, 3.04},
                            {40000, NAN, NAN, NAN, NAN},
                            {80000, NAN, NAN, NAN, NAN}};
  std::ofstream csv = results_csv("electric_accuracy.csv",
                                  "elements,seed,mean_radius_um,bonds,resistance,analytic,error_percent,iterations,"
                                  "pack_seconds,solve_seconds,paper_radius_um,paper_error_percent",
                                  min_count);  // the rows below min_count from an earlier run
  std::printf("Table 3, uniform cylinder: error of R against rho_e l / A = %.6e ohm; OMP_NUM_THREADS=%d\n", r_th,
              omp_get_max_threads());
  std::printf("%8s | %6s %24s %7s | %6s %24s %7s | %8s %8s\n", "elements", "r um", "errors % (seeds 1..3)", "mean",
              "paper", "paper errors %", "mean", "pack s", "solve s");
  for (const PaperRow& row : paper) {
    if (static_cast<double>(row.n) > max_count) break;
    if (static_cast<double>(row.n) < min_count) continue;
    double errors[3] = {0, 0, 0}, radius = 0, pack_s = 0, solve_s = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto t0 = Clock::now();
      const ohm::Domain d = packed(row.n, static_cast<std::uint64_t>(seed));
      const double tp = since(t0);
      const auto t1 = Clock::now();
      const auto r = ohm::solve_electric(d, ohm::build_network(d, surfaces), end_faces(d), cg);
      const double ts = since(t1);
      double mean_radius = 0;
      for (double x : d.radius) mean_radius += x;
      mean_radius /= static_cast<double>(d.count());
      const double paper_error = seed == 1 ? row.e1 : seed == 2 ? row.e2 : row.e3;
      errors[std::min(seed, 3) - 1] = 100 * (r.resistance - r_th) / r_th;
      radius += mean_radius / seeds;
      pack_s += tp / seeds;
      solve_s += ts / seeds;
      csv << d.count() << "," << seed << "," << 1e6 * mean_radius << "," << d.bond_count() << "," << r.resistance
          << "," << r_th << "," << errors[std::min(seed, 3) - 1] << "," << r.report.iterations << "," << tp << ","
          << ts << ",";
      if (std::isnan(row.radius)) csv << ",\n";  // no paper row at this size
      else csv << row.radius << "," << paper_error << "\n";
    }
    double mean = 0;
    for (int s = 0; s < std::min(seeds, 3); ++s) mean += errors[s] / std::min(seeds, 3);
    std::printf("%8zu | %6.1f %+7.2f %+7.2f %+7.2f %+7.2f | ", row.n, 1e6 * radius, errors[0], errors[1], errors[2],
                mean);
    if (std::isnan(row.radius))
      std::printf("%6s %23s %7s | ", "-", "(not in the paper)", "-");
    else
      std::printf("%6.0f %7.2f %7.2f %7.2f %7.2f | ", row.radius, row.e1, row.e2, row.e3, (row.e1 + row.e2 + row.e3) / 3);
    std::printf("%8.2f %8.4f\n", pack_s, solve_s);
    std::fflush(stdout);
  }
  std::printf("(mean pack and solve times per seed; CSV in benchmarks/results/electric_accuracy.csv)\n");
}

// STREAM triad a = b + s c on arrays far larger than the caches, GB/s.
double triad_bandwidth(int threads) {
  omp_set_num_threads(threads);
  const std::size_t n = 1 << 25;  // 3 x 256 MiB
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  double best = 1e300;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = Clock::now();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    best = std::min(best, since(t0));
  }
  return 3.0 * 8.0 * static_cast<double>(n) / best / 1e9;
}

template <class F>
double best_of(int repeats, F&& f) {
  double best = 1e300;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, since(t0));
  }
  return best;
}

// ssor-cg's split as solve_electric makes it on K: the sweep levels in
// slabs across the field, the relaxation and levels ssor_setup chooses.
struct SolveElectricSplit {
  std::vector<std::int32_t> levels;
  ohm::SolverSettings settings;
  ohm::SsorSetup chosen;
  std::unique_ptr<const ohm::SsorSystem> split;
  SolveElectricSplit(const ohm::Domain& d, const ohm::ElectricalConditions& bc, const ohm::NetworkLaplacian& K,
                     const ohm::SolverSettings& solver)
      : levels(ohm::field_sweep_levels(d, bc, ohm::Communicator::self())), settings(solver) {
    settings.sweep_levels = &levels;
    chosen = ohm::ssor_setup(K, settings);
    split = std::make_unique<const ohm::SsorSystem>(K, chosen.relaxation, ohm::SsorSystem::default_block_rows,
                                                     chosen.levels, ohm::SsorSystem::Sweeps::wide,
                                                     ohm::SsorSystem::Reuse::once, chosen.cut_levels);
  }
  SolveElectricSplit(const SolveElectricSplit&) = delete;  // settings point at levels
  SolveElectricSplit& operator=(const SolveElectricSplit&) = delete;
};

// The operator's product (SELL-C-sigma: rows sorted by degree within
// windows of sigma rows) against the two layouts it replaced, kept here
// only as references: SELL-C with rows in curve order (each chunk of 8
// consecutive rows padded to its longest) and the plain CSR row loop. One
// thread, the same vectors; the three take turns (best of 15 x 1000
// products each), so that this machine's drifting speed hits them alike.
void operator_layouts(const ohm::Domain& d, const ohm::ElectricalNetwork& net) {
  omp_set_num_threads(1);
  const std::size_t n = d.count();
  const ohm::NetworkLaplacian K(d.bonds, net.conductance, std::vector<char>(n, 1));
  const ohm::BondGraph& g = d.bonds;
  std::vector<double> coupling(g.neighbor.size());
  for (std::size_t k = 0; k < coupling.size(); ++k) coupling[k] = net.conductance[g.bond[k]];
  // SELL-C in curve order: chunk c holds rows [8 c, 8 c + 8).
  constexpr std::size_t C = 8;
  const std::size_t chunks = (n + C - 1) / C;
  std::vector<std::int64_t> start(chunks + 1, 0);
  for (std::size_t c = 0; c < chunks; ++c) {
    std::int64_t width = 0;
    for (std::size_t i = c * C; i < std::min(n, c * C + C); ++i) width = std::max(width, g.offset[i + 1] - g.offset[i]);
    start[c + 1] = start[c] + width * static_cast<std::int64_t>(C);
  }
  std::vector<ohm::index_t> column(static_cast<std::size_t>(start[chunks]));
  std::vector<double> value(column.size(), 0.0);
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t r = 0; r < C; ++r) {
      const std::size_t i = std::min(n - 1, c * C + r);
      for (std::int64_t s = 0; s < (start[c + 1] - start[c]) / static_cast<std::int64_t>(C); ++s) {
        const auto e = static_cast<std::size_t>(start[c] + s * static_cast<std::int64_t>(C)) + r;
        const std::int64_t k = g.offset[i] + s;
        const bool coupled = c * C + r < n && k < g.offset[i + 1];
        column[e] = coupled ? g.neighbor[k] : static_cast<ohm::index_t>(i);
        value[e] = coupled ? coupling[k] : 0.0;
      }
    }
  std::vector<double> x(n), y_sigma, y_sell(n), y_csr(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(0.1 * static_cast<double>(i));
  auto sell = [&] {
    for (std::size_t c = 0; c < chunks; ++c) {
      double s[C];
      for (std::size_t r = 0; r < C; ++r) s[r] = c * C + r < n ? K.diagonal()[c * C + r] * x[c * C + r] : 0.0;
      for (std::int64_t e = start[c]; e < start[c + 1]; e += static_cast<std::int64_t>(C))
        for (std::size_t r = 0; r < C; ++r) s[r] -= value[e + r] * x[column[e + r]];
      for (std::size_t r = 0; r < C && c * C + r < n; ++r) y_sell[c * C + r] = s[r];
    }
  };
  auto csr = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      double s = K.diagonal()[i] * x[i];
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) s -= coupling[k] * x[g.neighbor[k]];
      y_csr[i] = s;
    }
  };
  const int repeats = 1000;
  double sigma_s = 1e300, sell_s = 1e300, csr_s = 1e300;
  // One turn: `repeats` products, the best turn kept.
  auto turn = [&](double& best, auto&& product) {
    const auto t0 = Clock::now();
    for (int r = 0; r < repeats; ++r) product();
    best = std::min(best, since(t0));
  };
  for (int round = 0; round < 15; ++round) {
    turn(sigma_s, [&] { K.apply(x, y_sigma); });
    turn(sell_s, sell);
    turn(csr_s, csr);
  }
  double difference = 0;
  for (std::size_t i = 0; i < n; ++i)
    difference = std::max({difference, std::abs(y_sigma[i] - y_csr[i]), std::abs(y_sell[i] - y_csr[i])});
  // Stored entries (padding included) per coupling.
  const double couplings = static_cast<double>(g.offset[n]);
  std::printf("  operator y = K x, 1 thread, best of 15 x %d, taking turns: SELL-C-sigma %.1f us (%.3f entries per "
              "coupling); SELL-C in curve order %.1f us (%.3f; ratio %.2f); CSR rows %.1f us (ratio %.2f); largest "
              "difference %.1e\n",
              repeats, 1e6 * sigma_s / repeats, static_cast<double>(K.stored_entries()) / couplings,
              1e6 * sell_s / repeats, static_cast<double>(start[chunks]) / couplings, sell_s / sigma_s,
              1e6 * csr_s / repeats, csr_s / sigma_s, difference);
}

// One product y = K x on 1 thread, the best of 15 turns of products (each
// turn about 2 x 10^7 stored entries): what the cheapest CG iteration,
// one whose preconditioner costs nothing, cannot do without.
double product_seconds(const ohm::NetworkLaplacian& K) {
  omp_set_num_threads(1);
  std::vector<double> x(K.size()), y;
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.1 * static_cast<double>(i));
  const int repeats = std::max(1, static_cast<int>(2e7 / static_cast<double>(K.stored_entries() + 1)));
  double best = 1e300;
  for (int turn = 0; turn < 15; ++turn) {
    const auto t0 = Clock::now();
    for (int r = 0; r < repeats; ++r) K.apply(x, y);
    best = std::min(best, since(t0) / repeats);
  }
  return best;
}

// The domains of Table 1: a packed cylinder (spacing 0) and cubic lattices
// of ~10^5 and ~10^6 elements filling the same cylinder.
struct Table1Case {
  const char* name;
  double spacing;  // 0: packed; else the lattice spacing
};
const Table1Case table1_cases[] = {{"packed cylinder", 0.0}, {"cubic lattice", 5e-3 / 93}, {"cubic lattice", 5e-3 / 200}};

// Builds the case's domain (packed_count elements for the packing, read
// from or saved to `cache` when one is named); false when a lattice would
// have more than max_elements.
bool table1_domain(const Table1Case& c, double max_elements, std::size_t packed_count, ohm::Domain& d,
                   const std::string& cache = "") {
  if (c.spacing == 0) {
    if (!cache.empty() && std::filesystem::exists(cache)) {
      d = ohm::load_domain(cache);
      if (d.count() == packed_count) {
        std::printf("packing read from %s\n", cache.c_str());
        return true;
      }
      std::printf("%s holds %zu elements, not %zu: packing again\n", cache.c_str(), d.count(), packed_count);
    }
    d = packed(packed_count, 1);
    if (!cache.empty()) ohm::save_domain(d, cache);
    return true;
  }
  if (std::numbers::pi * 1e-6 * 5e-3 / std::pow(c.spacing, 3) > max_elements * 1.2) return false;
  ohm::LatticeParameters p;
  p.shape = paper_cylinder();
  p.spacing = c.spacing;
  p.material.resistivity = 0.73e-6;
  d = ohm::make_lattice(p);
  return true;
}

// packed_count > 0: only a packed cylinder of that many elements (Table 1
// on a packing instead of a lattice), into electric_solvers_packed.csv.
void solvers(double max_elements, std::size_t packed_count = 0, const std::string& cache = "") {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  const double bandwidth = triad_bandwidth(1);
  std::ofstream csv = results_csv(packed_count ? "electric_solvers_packed.csv" : "electric_solvers.csv",
                                  "domain,elements,bonds,solver,threads,setup_seconds,solve_seconds,total_seconds,"
                                  "iterations,ratio_to_cg");
  std::ofstream floor_csv = results_csv(packed_count ? "electric_floor_packed.csv" : "electric_floor.csv",
                                        "domain,elements,iterations,product_seconds,iterations_floor_seconds,"
                                        "shared_seconds,ssor_solve_seconds,ssor_total_seconds,"
                                        "eigen_cg_defaults_seconds,target_seconds");
  std::printf("Table 1 on this machine: triad bandwidth %.1f GB/s (1 thread), relative residual 1e-10\n", bandwidth);
  const std::size_t cases = packed_count ? 1 : std::size(table1_cases);
  for (std::size_t k = 0; k < cases; ++k) {
    const Table1Case& c = table1_cases[k];
    ohm::Domain d;
    if (!table1_domain(c, max_elements, packed_count ? packed_count : 5000, d, packed_count ? cache : "")) break;
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const auto bc = end_faces(d);
    const std::size_t n = d.count(), m = d.bond_count();
    std::printf("\n%s: %zu elements, %zu bonds\n", c.name, n, m);
    std::printf("%10s %7s %12s %12s %12s %6s %8s\n", "solver", "threads", "setup ms", "solve ms", "total ms", "iter",
                "ratio");
    ohm::ElectricSettings s;
    s.solver.tolerance = 1e-10;
    // Our CG (Jacobi, multigrid- and SSOR-preconditioned), 1 and 2 threads.
    // Setup: components, right-hand side, operator and (amg-cg) the
    // multigrid hierarchy or (ssor-cg) the split couplings; solve: the CG
    // iterations; total: the whole solve_electric call.
    double cg1 = 0, cg1_solve = 0, ssor1 = 0, ssor1_solve = 0;
    int cg1_iterations = 0, ssor1_iterations = 0;
    for (const char* solver : {"cg", "amg-cg", "ssor-cg"}) {
      s.solver.name = solver;
      for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        double solve = 1e300;
        int iterations = 0;
        const double t = best_of(n > 200000 ? 2 : 5, [&] {
          const auto r = ohm::solve_electric(d, net, bc, s);
          iterations = r.report.iterations;
          solve = std::min(solve, r.report.seconds - r.report.setup_seconds);
        });
        if (threads == 1 && s.solver.name == "cg") cg1 = t, cg1_solve = solve, cg1_iterations = iterations;
        if (threads == 1 && s.solver.name == "ssor-cg") ssor1 = t, ssor1_solve = solve, ssor1_iterations = iterations;
        std::printf("%10s %7d %12.3f %12.3f %12.3f %6d %8.2f\n", solver, threads, 1e3 * (t - solve), 1e3 * solve,
                    1e3 * t, iterations, t / cg1);
        csv << c.name << "," << n << "," << m << "," << solver << "," << threads << "," << t - solve << "," << solve
            << "," << t << "," << iterations << "," << t / cg1 << "\n";
      }
    }
    s.solver.name = "cg";
    // Bandwidth bound of one CG iteration (1 thread): the operator reads the
    // row offset, diagonal, free mask and x_i and writes y (33 B/row), and per
    // CSR entry (2 per bond) the neighbour index, coupling and x_j (20 B, x_j
    // counted as if never cached); the vector passes move
    // 11 doubles per row (p.q; x, r, p, q, D^-1 in the fused update with x
    // and r written back; D^-1, r, p read and p written for the new p).
    const double bytes = static_cast<double>(n) * (8 + 8 + 1 + 8 + 8 + 11 * 8) +
                         2.0 * static_cast<double>(m) * (4 + 8 + 8);
    const double per_iteration = cg1_solve / cg1_iterations;
    // Above 100 %: faster than DRAM could feed it, so caches serve part of the traffic.
    std::printf("  cg per iteration %.3f ms; DRAM-bandwidth bound %.3f ms (%.1f MB moved); speed %.0f %% of the bound's\n",
                1e3 * per_iteration, 1e3 * bytes / (bandwidth * 1e9), bytes / 1e6,
                100 * (bytes / (bandwidth * 1e9)) / per_iteration);

    if (c.spacing == 0) operator_layouts(d, net);

    // Eigen on the assembled K (1 thread), factorisation and solve apart.
    omp_set_num_threads(1);
    const FreeSystem system(d, net, bc);
    const ohm::NetworkLaplacian K(d.bonds, net.conductance, system.free);
    {
      // The same bound for ssor-cg (the default solver), on the split its
      // solve_electric made: per row, the backward sweep reads x, d, r, p and
      // 1 / D~ and writes x, p and t (64 B), the forward sweep reads p, t,
      // D - 2 D~ and 1 / D~ and writes y and q (48 B), the CG's pass reads r,
      // q and d and writes r (32 B); per stored coupling (padding included)
      // its column, conductance and the value it gathers (20 B, never cached).
      const SolveElectricSplit made(d, bc, K, s.solver);
      const ohm::SsorSystem& split = *made.split;
      const double ssor_bytes = static_cast<double>(n) * (64 + 48 + 32) +
                                static_cast<double>(split.stored_couplings()) * (4 + 8 + 8);
      const double ssor_iteration = ssor1_solve / ssor1_iterations;
      std::printf("  ssor-cg per iteration %.3f ms; DRAM-bandwidth bound %.3f ms (%.1f MB moved); speed %.0f %% of the "
                  "bound's\n",
                  1e3 * ssor_iteration, 1e3 * ssor_bytes / (bandwidth * 1e9), ssor_bytes / 1e6,
                  100 * (ssor_bytes / (bandwidth * 1e9)) / ssor_iteration);
    }
    std::vector<std::int64_t> compact;
    const auto t_assemble = Clock::now();
    const Eigen::SparseMatrix<double> A = K.assemble(compact);
    const double assemble = since(t_assemble);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(A.rows());
    for (std::size_t i = 0; i < n; ++i)
      if (system.free[i]) b[compact[i]] = system.rhs[i];
    auto time_direct = [&](const char* name, auto& solver) {
      if (A.rows() > 200000) {
        std::printf("%10s %7d %12s   (skipped above 2 x 10^5 unknowns: fill-in)\n", name, 1, "-");
        return;
      }
      const int repeats = A.rows() > 20000 ? 1 : 3;  // a 10^5 factorisation takes a minute
      const double setup = best_of(repeats, [&] { solver.compute(A); });
      Eigen::VectorXd x;
      const double solve = best_of(repeats, [&] { x = solver.solve(b); });
      const double total = assemble + setup + solve;
      std::printf("%10s %7d %12.3f %12.3f %12.3f %6s %8.2f\n", name, 1, 1e3 * (assemble + setup), 1e3 * solve,
                  1e3 * total, "-", total / cg1);
      csv << c.name << "," << n << "," << m << "," << name << ",1," << assemble + setup << "," << solve << ","
          << total << ",0," << total / cg1 << "\n";
    };
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt;
    time_direct("cholesky", llt);
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    time_direct("lu", lu);
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> ecg;
    ecg.setTolerance(1e-10);
    ecg.compute(A);
    Eigen::VectorXd x;
    const double solve = best_of(3, [&] { x = ecg.solve(b); });
    std::printf("%10s %7d %12.3f %12.3f %12.3f %6ld %8.2f\n", "eigen-cg", 1, 1e3 * assemble, 1e3 * solve,
                1e3 * (assemble + solve), static_cast<long>(ecg.iterations()), (assemble + solve) / cg1);
    csv << c.name << "," << n << "," << m << ",eigen-cg,1," << assemble << "," << solve << "," << assemble + solve
        << "," << ecg.iterations() << "," << (assemble + solve) / cg1 << "\n";
    // The paper's method on this machine: its code called Eigen's
    // ConjugateGradient (section 2.2), here as Eigen ships it (the lower
    // triangle, the diagonal preconditioner, tolerance machine epsilon),
    // since the paper gives no settings. Its time in the same run measures
    // this machine against the paper's i7-4980HQ for that method, so that
    // the target (ssor-cg 20 times faster than the paper's 24 ms) can be
    // read as a ratio here on any CPU the run lands on.
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>> paper_cg;
    paper_cg.compute(A);
    const double paper_solve = best_of(n > 200000 ? 1 : 3, [&] { x = paper_cg.solve(b); });
    const double paper_total = assemble + paper_solve;
    std::printf("%10s %7d %12.3f %12.3f %12.3f %6ld %8.2f   (Eigen's defaults: residual %.1e)\n", "eigen-cg-d", 1,
                1e3 * assemble, 1e3 * paper_solve, 1e3 * paper_total, static_cast<long>(paper_cg.iterations()),
                paper_total / cg1, paper_cg.error());
    csv << c.name << "," << n << "," << m << ",eigen-cg-defaults,1," << assemble << "," << paper_solve << ","
        << paper_total << "," << paper_cg.iterations() << "," << paper_total / cg1 << "\n";
    std::printf("  ssor-cg (1 thread) against Eigen's CG at its defaults: %.1f times faster (whole call), %.1f (solve "
                "alone)\n",
                paper_total / ssor1, paper_solve / ssor1_solve);
    // The floor of a CG at ssor-cg's iterations: each iteration one product
    // with K (Eisenstat's sweeps visit each coupling once, as a product does,
    // so no preconditioner of the SSOR family costs less), nothing else, plus
    // the part of the call that every solver shares (cg's set-up and
    // results: roles, components, right-hand side, K, currents, Kirchhoff).
    const double product = product_seconds(K);
    const double iterations_floor = ssor1_iterations * product;
    const double shared = cg1 - cg1_solve;
    std::printf("  floor at ssor-cg's %d iterations: one product each, %.1f us (1 thread) -> %.3f ms; with the part "
                "every solver shares (%.3f ms) %.3f ms; ssor-cg's whole call %.2f times that, its iterations %.2f "
                "times theirs\n",
                ssor1_iterations, 1e6 * product, 1e3 * iterations_floor, 1e3 * shared, 1e3 * (iterations_floor + shared),
                ssor1 / (iterations_floor + shared), ssor1_solve / iterations_floor);
    // The target, 20 times the paper's 24 ms, read on this machine through
    // the paper's method timed here (eigen-cg-d against the paper's 24 ms).
    const bool target_case = c.spacing == 0 && packed_count == 0;
    const double target = paper_total / 20;
    if (target_case)
      std::printf("  target (20 times the paper's CG, read here as eigen-cg-d / 20): %.3f ms; ssor-cg's whole call is "
                  "%.2f times it, its solve alone %.2f, the floor's iterations alone %.2f; it has room for %.1f "
                  "products after the shared part, %.1f without it\n",
                  1e3 * target, ssor1 / target, ssor1_solve / target, iterations_floor / target,
                  (target - shared) / product, target / product);
    floor_csv << c.name << "," << n << "," << ssor1_iterations << "," << product << "," << iterations_floor << ","
              << shared << "," << ssor1_solve << "," << ssor1 << "," << paper_total << ",";
    if (target_case) floor_csv << target;
    floor_csv << "\n";
  }
  std::printf("\npaper (5000 elements, i7-4980HQ, 1 core): CG 24 ms, Cholesky 33 ms, LU 114 ms\n");
}

// ssor-cg's two choices on the same domains as Table 1, one solve each to
// 1e-10 from zero: the relaxation factor (blocks of the default size, 1
// thread), then the block size at the automatic factor on 1 and 2 threads,
// beside Jacobi's cg; then the same on the packing in `packing` (a state
// file, such as solvers_packed's), if one is named.
// CSV: benchmarks/results/electric_ssor.csv.
void ssor_choices(double max_elements, const std::string& packing) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_ssor.csv",
                                  "domain,elements,solver,relaxation,block_rows,threads,iterations,seconds");
  std::printf("ssor-cg: relaxation factor and block size; relative residual 1e-10, solves from zero\n");
  std::vector<std::pair<const char*, ohm::Domain>> domains;
  for (const Table1Case& c : table1_cases) {
    ohm::Domain d;
    if (!table1_domain(c, max_elements, 5000, d)) break;
    domains.emplace_back(c.name, std::move(d));
  }
  if (!packing.empty()) domains.emplace_back("packed cylinder", ohm::load_domain(packing));
  for (const auto& [name, d] : domains) {
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const FreeSystem system(d, net, end_faces(d));
    const ohm::NetworkLaplacian K(d.bonds, net.conductance, system.free);
    const std::size_t n = d.count();
    const std::size_t unknowns = static_cast<std::size_t>(std::count(system.free.begin(), system.free.end(), 1));
    const int repeats = n > 200000 ? 1 : n > 20000 ? 3 : 9;
    const double automatic = ohm::relaxation_for(K, ohm::SolverSettings{});
    std::printf("\n%s: %zu elements, %zu unknowns, automatic relaxation %.3f\n", name, n, unknowns, automatic);
    std::printf("%8s %10s %10s %7s %6s %10s\n", "solver", "relaxation", "block rows", "threads", "iter", "ms");
    auto run = [&](const char* solver, double omega, std::size_t block, int threads) {
      omp_set_num_threads(threads);
      ohm::SolverSettings s;
      s.name = solver;
      s.tolerance = 1e-10;
      s.relaxation = omega;
      ohm::SolveReport r;
      const double t = best_of(repeats, [&] {
        std::vector<double> x(n, 0.0);
        r = std::string(solver) == "cg" ? ohm::solve_network(K, system.rhs, x, s) : ohm::ssor_cg(K, system.rhs, x, s, block);
      });
      const double shown = omega == 0 ? automatic : omega;
      std::printf("%8s %10.3f %10zu %7d %6d %10.2f\n", solver, std::string(solver) == "cg" ? 0.0 : shown,
                  std::string(solver) == "cg" ? 0 : block, threads, r.iterations, 1e3 * t);
      csv << name << "," << n << "," << solver << "," << shown << "," << block << "," << threads << "," << r.iterations
          << "," << t << "\n";
    };
    run("cg", 0, 0, 1);
    for (double omega : {1.0, 1.3, 1.5, 1.7, 1.8, 1.9, 0.0}) run("ssor-cg", omega, ohm::SsorSystem::default_block_rows, 1);
    for (std::size_t block : {std::size_t{8192}, std::size_t{32768}, std::size_t{131072}, std::size_t{262144}, std::size_t{524288}, n})
      for (int threads : {1, 2}) run("ssor-cg", 0.0, block, threads);
  }
}

// The automatic relaxation factor where a regular mesh's rule alone (2 /
// (1 + 8 n^(-1/3))) misses: the ~10^5 lattice with a diagonal shift of a
// tenth of each diagonal (an implicit heat step's C / dt) and with its
// conductances spread log-uniformly over two decades (seed 7). Iterations
// at omega = 1.0, 1.1 ... 1.9, at that rule's omega and at the automatic
// one; manufactured solutions, 1 thread. CSV: electric_ssor_variants.csv.
void ssor_relaxation_variants(double max_elements) {
  ohm::Domain d;
  if (!table1_domain(table1_cases[1], max_elements, 0, d)) return;
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_ssor_variants.csv", "system,unknowns,relaxation,automatic,iterations");
  ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
  const std::size_t n = d.count();
  std::vector<char> free(n, 1);
  for (const auto& p : end_faces(d).potentials)
    for (ohm::index_t i : p.elements) free[i] = 0;
  const auto unknowns = static_cast<std::size_t>(std::count(free.begin(), free.end(), 1));
  std::vector<double> truth(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) truth[i] = free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
  omp_set_num_threads(1);
  auto scan = [&](const char* name, const ohm::NetworkLaplacian& K) {
    std::vector<double> rhs;
    K.apply(truth, rhs);
    std::printf("\n%s, %zu unknowns:", name, unknowns);
    std::vector<double> omegas;
    for (int k = 0; k <= 9; ++k) omegas.push_back(1.0 + 0.1 * k);
    omegas.push_back(ohm::automatic_relaxation(unknowns));  // the regular mesh's rule alone
    omegas.push_back(ohm::relaxation_for(K, ohm::SolverSettings{}));
    for (std::size_t k = 0; k < omegas.size(); ++k) {
      ohm::SolverSettings s;
      s.tolerance = 1e-10;
      s.relaxation = omegas[k];
      std::vector<double> x(n, 0.0);
      const int iterations = ohm::ssor_cg(K, rhs, x, s).iterations;
      const char* label = k + 2 == omegas.size() ? " (n only)" : k + 1 == omegas.size() ? " (automatic)" : "";
      std::printf("  %.3f%s: %d", omegas[k], label, iterations);
      csv << name << "," << unknowns << "," << omegas[k] << "," << (k + 1 == omegas.size()) << "," << iterations << "\n";
    }
    std::printf("\n");
  };
  const ohm::NetworkLaplacian plain(d.bonds, net.conductance, free);
  std::vector<double> shift(n);
  for (std::size_t i = 0; i < n; ++i) shift[i] = 0.1 * plain.diagonal()[i];
  scan("lattice, diagonal shift 0.1 d", ohm::NetworkLaplacian(d.bonds, net.conductance, free, shift));
  std::mt19937 random(7);
  std::uniform_real_distribution<double> exponent(0.0, std::log(100.0));
  for (double& c : net.conductance) c *= std::exp(exponent(random));
  scan("lattice, conductances over two decades", ohm::NetworkLaplacian(d.bonds, net.conductance, free));
}

// ssor-cg's sweeps four rows at a time (ssor_cg.h): in 256-bit vectors
// (AVX2) against the same chunks row by row, on packings of 5000, 20 000
// and (given its file) 10^5 elements and the ~10^5 lattice, one thread, the
// two taking turns (best of rounds x solves), since this machine's speed
// drifts. Both give the same bits; the padding is the stored couplings over
// the couplings.
void ssor_lanes(double max_elements, const std::string& cache_20000, const std::string& cache_100000) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_ssor_lanes.csv",
                                  "domain,elements,rows_per_chunk,padding,lanes,iterations,setup_seconds,"
                                  "solve_seconds,ratio_to_plain");
  std::printf("ssor-cg: sweeps in 256-bit vectors against row by row; 1 thread, relative residual 1e-10, solves from zero\n");
  struct Case {
    const char* name;
    std::size_t packed;  // elements of a packing, or 0: the 10^5 lattice
  };
  const int threads = omp_get_max_threads();
  for (const Case c : {Case{"packed cylinder", 5000}, Case{"packed cylinder", 20000}, Case{"packed cylinder", 100000},
                       Case{"cubic lattice", 0}}) {
    omp_set_num_threads(threads);
    ohm::Domain d;
    if (c.packed == 100000 && cache_100000.empty()) continue;  // packing it takes ~17 min
    const std::string cache = c.packed == 20000 ? cache_20000 : c.packed == 100000 ? cache_100000 : "";
    if (c.packed > max_elements ||
        !table1_domain(c.packed ? table1_cases[0] : table1_cases[1], max_elements, c.packed, d, cache))
      continue;
    omp_set_num_threads(1);  // after the packing, which uses every thread
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const ohm::ElectricalConditions bc = end_faces(d);
    const FreeSystem system(d, net, bc);
    const ohm::NetworkLaplacian K(d.bonds, net.conductance, system.free);
    const std::size_t n = d.count();
    const std::vector<std::int32_t> levels = ohm::field_sweep_levels(d, bc, ohm::Communicator::self());
    ohm::SolverSettings s;
    s.tolerance = 1e-10;
    s.sweep_levels = &levels;
    const ohm::SsorSetup chosen = ohm::ssor_setup(K, s);
    const int rounds = 5, solves = n > 50000 ? 2 : n > 10000 ? 5 : 40;
    double setup[2] = {1e300, 1e300}, solve[2] = {1e300, 1e300};
    int iterations[2] = {};
    std::vector<double> x[2];
    std::size_t chunks = 0, stored = 0;
    for (int round = 0; round < rounds; ++round)
      for (int wide = 0; wide < 2; ++wide) {
        const auto t0 = Clock::now();
        const ohm::SsorSystem A(K, chosen.relaxation, ohm::SsorSystem::default_block_rows, chosen.levels,
                                wide ? ohm::SsorSystem::Sweeps::wide : ohm::SsorSystem::Sweeps::row_by_row);
        setup[wide] = std::min(setup[wide], since(t0));
        chunks = A.chunks(), stored = A.stored_couplings();
        solve[wide] = std::min(solve[wide], best_of(solves, [&] {
                                 x[wide].assign(n, 0.0);
                                 iterations[wide] = ohm::ssor_cg(A, K, system.rhs, x[wide], s).iterations;
                               }));
      }
    std::size_t couplings = 0;  // between free elements, each counted in L and in U
    for (std::size_t i = 0; i < n; ++i)
      for (std::int64_t k = d.bonds.offset[i]; k < d.bonds.offset[i + 1]; ++k)
        couplings += system.free[i] && system.free[static_cast<std::size_t>(d.bonds.neighbor[k])];
    const bool same = std::memcmp(x[0].data(), x[1].data(), n * sizeof(double)) == 0;
    const double per_chunk = static_cast<double>(n) / static_cast<double>(chunks);
    const double padding = static_cast<double>(stored) / static_cast<double>(couplings);
    std::printf("\n%s: %zu elements (%s), %.2f rows per chunk, stored couplings %.3f x the couplings; same bits: %s\n",
                c.name, n, chosen.levels ? "slabs" : "curve", per_chunk, padding, same ? "yes" : "NO");
    std::printf("%8s %6s %10s %10s %8s\n", "lanes", "iter", "setup us", "solve ms", "ratio");
    for (int wide = 1; wide >= 0; --wide) {
      const char* name = wide ? "256-bit" : "plain";
      std::printf("%8s %6d %10.1f %10.3f %8.2f\n", name, iterations[wide], 1e6 * setup[wide], 1e3 * solve[wide],
                  solve[wide] / solve[0]);
      csv << c.name << "," << n << "," << per_chunk << "," << padding << "," << name << "," << iterations[wide] << ","
          << setup[wide] << "," << solve[wide] << "," << solve[wide] / solve[0] << "\n";
    }
  }
}

// The fork-join cost and what running short loops on one thread saves.
void regions(double max_elements) {
  std::printf("An empty omp parallel for over 8 entries, best of 5 x 100000:\n");
  std::vector<double> a(8, 0.0);
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const double t = best_of(5, [&] {
      for (int r = 0; r < 100000; ++r) {
#pragma omp parallel for schedule(static)
        for (int i = 0; i < 8; ++i) a[i] += 1.0;
      }
    });
    std::printf("  %d thread(s): %.2f us per region\n", threads, 1e6 * t / 100000);
  }
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_regions.csv",
                                  "domain,elements,solver,threads,short_loops_one_thread_ms,every_loop_shared_ms,"
                                  "ratio");
  const std::size_t default_rows = ohm::serial_below_rows;
  for (const Table1Case& c : table1_cases) {
    ohm::Domain d;
    if (!table1_domain(c, max_elements, 5000, d)) break;
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const auto bc = end_faces(d);
    std::printf("\n%s, %zu elements: whole solve_electric, relative residual 1e-10\n", c.name, d.count());
    std::printf("%10s %7s %18s %18s %7s\n", "solver", "threads", "short loops 1T ms", "all shared ms", "ratio");
    ohm::ElectricSettings s;
    s.solver.tolerance = 1e-10;
    for (const char* solver : {"cg", "ssor-cg"})
      for (int threads : {2}) {  // on one thread every loop runs on it whatever the threshold
        s.solver.name = solver;
        omp_set_num_threads(threads);
        double best[2] = {1e300, 1e300};  // [0]: default threshold, [1]: every loop shared
        for (int round = 0; round < 5; ++round)
          for (int k = 0; k < 2; ++k) {
            ohm::serial_below_rows = k == 0 ? default_rows : 0;
            best[k] = std::min(best[k], best_of(1, [&] { ohm::solve_electric(d, net, bc, s); }));
          }
        ohm::serial_below_rows = default_rows;
        std::printf("%10s %7d %18.3f %18.3f %7.2f\n", solver, threads, 1e3 * best[0], 1e3 * best[1], best[0] / best[1]);
        csv << c.name << "," << d.count() << "," << solver << "," << threads << "," << 1e3 * best[0] << ","
            << 1e3 * best[1] << "," << best[0] / best[1] << "\n";
      }
  }
}

// The domains of the ssor-cg comparisons: the 5000- and 20 000-element
// packings (the latter read from or saved to cache_20000) and the ~10^5
// lattice (or the ~10^6 one). False past max_elements. Packs on
// `threads`, then leaves one.
struct SsorCase {
  const char* name;
  std::size_t packed;  // elements of a packing, or 0: a lattice,
  int lattice = 1;     // table1_cases[lattice] (1: 95 511 elements, 2: 974 400)
};
constexpr SsorCase ssor_cases[] = {{"packed cylinder", 5000}, {"packed cylinder", 20000}, {"cubic lattice", 0}};
bool ssor_case_domain(const SsorCase& c, double max_elements, const std::string& cache_20000, int threads,
                      ohm::Domain& d) {
  omp_set_num_threads(threads);
  if (c.packed > max_elements ||
      !table1_domain(c.packed ? table1_cases[0] : table1_cases[c.lattice], max_elements, c.packed, d,
                     c.packed == 20000 ? cache_20000 : ""))
    return false;
  omp_set_num_threads(1);  // after the packing, which uses every thread
  return true;
}

// ssor-cg's sweeps in slabs across the field (the default, sweep_order.h)
// against the element order (the Morton curve: levels all equal, so the
// slabs are declined), whole solve_electric calls taking turns, one thread,
// relative residual 1e-10. The 20 000-element packing is read from or
// saved to `cache`. CSV electric_ssor_sweeps.csv.
void ssor_sweeps(double max_elements, const std::string& cache) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_ssor_sweeps.csv",
                                  "domain,elements,order,iterations,relaxation,setup_ms,solve_ms,total_ms,"
                                  "total_ratio_to_curve");
  std::printf("ssor-cg: sweeps in slabs across the field against the curve order; whole solve_electric, 1 thread, "
              "relative residual 1e-10, best of the rounds taken in turns\n");
  const int threads = omp_get_max_threads();
  for (const SsorCase& c : ssor_cases) {
    ohm::Domain d;
    if (!ssor_case_domain(c, max_elements, cache, threads, d)) break;
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const auto bc = end_faces(d);
    const std::vector<std::int32_t> same_level(d.count(), 0);
    const int rounds = d.count() > 50000 ? 4 : 10, solves = d.count() > 50000 ? 2 : d.count() > 10000 ? 5 : 30;
    ohm::ElectricSolution last[2];
    double total[2] = {1e300, 1e300}, solve[2] = {1e300, 1e300}, setup[2] = {1e300, 1e300};
    for (int round = 0; round < rounds; ++round)
      for (int k = 0; k < 2; ++k) {  // 0: slabs, 1: the curve
        ohm::ElectricSettings s;
        s.solver.name = "ssor-cg";
        s.solver.tolerance = 1e-10;
        if (k == 1) s.solver.sweep_levels = &same_level;
        for (int r = 0; r < solves; ++r) {
          const auto t0 = Clock::now();
          last[k] = ohm::solve_electric(d, net, bc, s);
          total[k] = std::min(total[k], since(t0));
          solve[k] = std::min(solve[k], last[k].report.seconds - last[k].report.setup_seconds);
          setup[k] = std::min(setup[k], last[k].report.setup_seconds);
        }
      }
    std::printf("\n%s: %zu elements (R %.9e against %.9e along the curve)\n", c.name, d.count(), last[0].resistance,
                last[1].resistance);
    std::printf("%8s %6s %8s %10s %10s %10s %8s\n", "order", "iter", "omega", "setup ms", "solve ms", "total ms", "ratio");
    for (int k = 0; k < 2; ++k) {
      const char* order = k == 0 ? "slabs" : "curve";
      std::printf("%8s %6d %8.3f %10.3f %10.3f %10.3f %8.2f\n", order, last[k].report.iterations,
                  last[k].report.relaxation, 1e3 * setup[k], 1e3 * solve[k], 1e3 * total[k], total[k] / total[1]);
      csv << c.name << "," << d.count() << "," << order << "," << last[k].report.iterations << ","
          << last[k].report.relaxation << "," << 1e3 * setup[k] << "," << 1e3 * solve[k] << "," << 1e3 * total[k] << ","
          << total[k] / total[1] << "\n";
    }
  }
  omp_set_num_threads(threads);
}

// ssor-cg's parts and their separator (ssor_cg.h): one part, then 2, 4
// and 8, and the automatic count, each on 1 and 2 threads, whole ssor_cg
// calls on K with the sweep levels solve_electric gives (slabs across the
// field), relative residual 1e-10, from zero, the configurations taking
// turns in one process (best of the rounds). The packing of 20 000
// elements is read from `cache` or made (~5 min); the 974 400-element
// lattice above 5 x 10^5 elements only.
// CSV: benchmarks/results/electric_ssor_parts.csv.
void ssor_parts(double max_elements, const std::string& cache) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_ssor_parts.csv",
                                  "domain,elements,parts,blocks,separator_rows,threads,iterations,setup_ms,solve_ms,"
                                  "total_ms,ratio_to_one_part_one_thread");
  std::printf("ssor-cg: parts and their separator; whole ssor_cg calls, relative residual 1e-10, best of the rounds "
              "taken in turns\n");
  const int threads = omp_get_max_threads();
  const SsorCase cases[] = {{"packed cylinder", 20000}, {"cubic lattice", 0, 1}, {"cubic lattice", 0, 2}};
  for (const SsorCase& c : cases) {
    ohm::Domain d;
    if (!ssor_case_domain(c, max_elements, cache, threads, d)) continue;
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const auto bc = end_faces(d);
    const FreeSystem system(d, net, bc);
    const ohm::NetworkLaplacian K(d.bonds, net.conductance, system.free);
    const std::vector<std::int32_t> levels = ohm::field_sweep_levels(d, bc, ohm::Communicator::self());
    ohm::SolverSettings settings;
    settings.tolerance = 1e-10;
    settings.sweep_levels = &levels;
    const std::size_t n = d.count();
    // rows per part: one part (more rows than K has), 2, 4, 8 parts, automatic
    const std::size_t whole = n + 1;
    const std::vector<std::size_t> rows = {whole, (n + 1) / 2, (n + 3) / 4, (n + 7) / 8,
                                           ohm::SsorSystem::default_block_rows};
    const int rounds = n > 500000 ? 2 : 5, solves = n > 500000 ? 1 : 3;
    const std::size_t configs = rows.size() * 2;
    std::vector<double> total(configs, 1e300), solve(configs, 1e300), setup(configs, 1e300);
    std::vector<int> iterations(configs, 0);
    for (int round = 0; round < rounds; ++round)
      for (std::size_t k = 0; k < configs; ++k) {
        omp_set_num_threads(static_cast<int>(k % 2) + 1);
        for (int r = 0; r < solves; ++r) {
          std::vector<double> x(n, 0.0);
          const auto t0 = Clock::now();
          const ohm::SolveReport report = ohm::ssor_cg(K, system.rhs, x, settings, rows[k / 2]);
          total[k] = std::min(total[k], since(t0));
          solve[k] = std::min(solve[k], report.seconds - report.setup_seconds);
          setup[k] = std::min(setup[k], report.setup_seconds);
          iterations[k] = report.iterations;
        }
      }
    std::printf("\n%s: %zu elements\n", c.name, n);
    std::printf("%10s %7s %10s %7s %6s %10s %10s %10s %8s\n", "parts", "blocks", "separator", "threads", "iter",
                "setup ms", "solve ms", "total ms", "ratio");
    const ohm::SsorSetup chosen = ohm::ssor_setup(K, settings);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      // The split each configuration made, for its parts and separator.
      const ohm::SsorSystem A(K, chosen.relaxation, rows[r], chosen.levels, ohm::SsorSystem::Sweeps::wide,
                              ohm::SsorSystem::Reuse::once, chosen.cut_levels);
      const std::size_t separator = A.separator_rows(), parts = A.parts();
      const std::string label =
          rows[r] == ohm::SsorSystem::default_block_rows ? "auto (" + std::to_string(parts) + ")" : std::to_string(parts);
      for (std::size_t k = 2 * r; k < 2 * r + 2; ++k) {
        std::printf("%10s %7zu %10zu %7zu %6d %10.3f %10.3f %10.3f %8.2f\n", label.c_str(), A.blocks(), separator,
                    k % 2 + 1, iterations[k], 1e3 * setup[k], 1e3 * solve[k], 1e3 * total[k], total[k] / total[0]);
        csv << c.name << "," << n << "," << label << "," << A.blocks() << "," << separator << "," << k % 2 + 1 << ","
            << iterations[k] << "," << 1e3 * setup[k] << "," << 1e3 * solve[k] << "," << 1e3 * total[k] << ","
            << total[k] / total[0] << "\n";
      }
    }
  }
  omp_set_num_threads(threads);
}

// The residual the solvers report against b - K u computed here from the
// returned potentials and the bonds (an independent sum: every free
// element's net current, sum over its bonds of c (u_j - u_i), against the
// current its imposed neighbours drive into it), from zero and from warm
// starts of random potentials `scale` times the applied 1 V, on the packed
// cylinder (Table 1's, or the one in `packing`). Then what the check costs:
// check_residual against one product with K. CSV electric_warm_starts.csv.
void warm_starts(const std::string& packing) {
  ohm::Domain d;
  table1_domain(table1_cases[0], 0, 5000, d, packing);
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
  const auto bc = end_faces(d);
  std::vector<char> imposed(d.count(), 0);
  for (const auto& p : bc.potentials)
    for (ohm::index_t i : p.elements) imposed[i] = 1;
  ohm::ElectricSettings direct;
  direct.solver.name = "cholesky";
  const double r_direct = ohm::solve_electric(d, net, bc, direct).resistance;
  const ohm::BondGraph& g = d.bonds;
  auto measured = [&](const std::vector<double>& u) {
    double rr = 0.0, bb = 0.0;
    for (std::size_t i = 0; i < d.count(); ++i) {
      if (imposed[i] || !std::isfinite(u[i])) continue;
      double net_current = 0.0, driven = 0.0;
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const double c = net.conductance[g.bond[k]];
        const auto j = g.neighbor[k];
        if (c == 0.0 || !std::isfinite(u[j])) continue;
        net_current += c * (u[j] - u[i]);
        if (imposed[j]) driven += c * u[j];
      }
      rr += net_current * net_current;
      bb += driven * driven;
    }
    return std::sqrt(rr / bb);
  };
  omp_set_num_threads(1);
  std::ofstream csv = results_csv("electric_warm_starts.csv",
                                  "elements,tolerance,start_scale,solver,iterations,restarts,reported_residual,"
                                  "measured_residual,residual_floor,resistance_error");
  std::printf("%zu packed elements, 1 V, 1 thread; warm starts: random potentials of |u| up to scale x 1 V\n",
              d.count());
  std::printf("%9s %7s %8s %6s %8s %12s %12s %12s %10s\n", "tolerance", "scale", "solver", "iter", "restarts",
              "reported", "measured", "floor", "R error");
  for (double tolerance : {1e-10, 1e-12})
    for (double scale : {0.0, 1e3, 1e6, 1e9})
      for (const char* solver : {"cg", "ssor-cg", "amg-cg"}) {
        ohm::ElectricSettings s;
        s.solver.name = solver;
        s.solver.tolerance = tolerance;
        std::mt19937_64 random(1);
        std::uniform_real_distribution<double> uniform(-scale, scale);
        std::vector<double> start(d.count());
        for (double& v : start) v = uniform(random);
        const ohm::ElectricSolution r = ohm::solve_electric(d, net, bc, s, scale > 0 ? &start : nullptr);
        const double error = r.resistance / r_direct - 1, residual = measured(r.potential);
        std::printf("%9.0e %7.0e %8s %6d %8d %12.3e %12.3e %12.3e %+10.1e\n", tolerance, scale, solver,
                    r.report.iterations, r.report.restarts, r.report.residual, residual, r.report.residual_floor, error);
        csv << d.count() << "," << tolerance << "," << scale << "," << solver << "," << r.report.iterations << ","
            << r.report.restarts << "," << r.report.residual << "," << residual << "," << r.report.residual_floor
            << "," << error << "\n";
      }
  // The check's cost: one pass over the bonds, against one product with K.
  std::vector<char> free(d.count(), 1);
  for (std::size_t i = 0; i < d.count(); ++i) free[i] = !imposed[i];
  const ohm::NetworkLaplacian K(d.bonds, net.conductance, free);
  std::vector<double> u(d.count(), 0.5), b(d.count(), 1.0), y;
  double sink = 0.0;
  const double check = best_of(2000, [&] { sink += ohm::check_residual(K, b, u).residual; });
  const double product = best_of(2000, [&] { K.apply(u, y); });
  std::printf("check_residual %.1f us, one product with K %.1f us (best of 2000, 1 thread)\n", 1e6 * check,
              1e6 * product);
  if (!(sink > 0)) std::printf("(the checked residuals summed to %g)\n", sink);  // keeps the loop
}

// Re-solves as a time loop makes them: 20 solves of one network whose
// conductances drift (b-th multiplied by 1 + 1e-3 k sin b at the k-th, as
// resistivities following a temperature would), each warm-started from the
// last potentials, with ssor-cg's split kept between them (SolverKept) and
// set up afresh, the two sequences taking turns (best of 5), 1 thread. The
// potentials of the last solve must be the same bits. CSV electric_kept.csv.
void kept_resolves(double max_elements, const std::string& cache_20000) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_kept.csv",
                                  "domain,elements,solves,iterations,kept_ms_per_solve,afresh_ms_per_solve,ratio,"
                                  "splits_reused");
  std::printf("ssor-cg re-solves with the split kept (SolverKept) against set up afresh: 20 warm-started solves of "
              "drifting conductances, 1 thread, relative residual 1e-10, best of 5 in turns\n");
  const int threads = omp_get_max_threads();
  for (const SsorCase& c : ssor_cases) {
    ohm::Domain d;
    if (!ssor_case_domain(c, max_elements, cache_20000, threads, d)) break;
    const ohm::ElectricalNetwork base = ohm::build_network(d, surfaces);
    const ohm::ElectricalConditions bc = end_faces(d);
    constexpr int solves = 20;
    std::vector<ohm::ElectricalNetwork> drifted(solves, base);
    for (int k = 0; k < solves; ++k)
      for (std::size_t b = 0; b < base.conductance.size(); ++b)
        drifted[k].conductance[b] *= 1.0 + 1e-3 * k * std::sin(static_cast<double>(b));
    double best[2] = {1e300, 1e300};
    int iterations = 0, reused = 0;
    std::vector<double> last[2];
    for (int round = 0; round < 5; ++round)
      for (int keep = 1; keep >= 0; --keep) {
        ohm::SolverKept kept;
        ohm::ElectricSettings s;
        s.solver.name = "ssor-cg";
        s.solver.tolerance = 1e-10;
        if (keep) s.solver.kept = &kept;
        std::vector<double> start;
        int total = 0;
        const auto t0 = Clock::now();
        for (int k = 0; k < solves; ++k) {
          const auto r = ohm::solve_electric(d, drifted[k], bc, s, start.empty() ? nullptr : &start);
          total += r.report.iterations;
          start = r.potential;
        }
        best[keep] = std::min(best[keep], since(t0));
        last[keep] = start;
        iterations = total;
        if (keep) reused = kept.reused;
      }
    const bool same = std::memcmp(last[0].data(), last[1].data(), d.count() * sizeof(double)) == 0;
    std::printf("%s, %zu elements: %d iterations in %d solves; kept %.3f ms per solve, afresh %.3f, ratio %.2f; "
                "splits reused %d; last potentials %s\n",
                c.name, d.count(), iterations, solves, 1e3 * best[1] / solves, 1e3 * best[0] / solves,
                best[1] / best[0], reused, same ? "the same bits" : "DIFFER");
    csv << c.name << "," << d.count() << "," << solves << "," << iterations << "," << 1e3 * best[1] / solves << ","
        << 1e3 * best[0] / solves << "," << best[1] / best[0] << "," << reused << "\n";
  }
  omp_set_num_threads(threads);
}

// deflated-ssor-cg (deflation.h) against ssor-cg, whole solve_electric
// calls from zero taking turns (best of the rounds), one thread, relative
// residual 1e-10, at the automatic rows per aggregate (Deflation::rows_for)
// and at 64 and 1024: the 5000 and 20 000 packings, the ~10^5 lattice and,
// up to max_elements, the ~10^6 one. CSV electric_deflated.csv.
void deflated(double max_elements, const std::string& cache_20000) {
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv("electric_deflated.csv",
                                  "domain,elements,solver,aggregate_rows,aggregates,iterations,setup_ms,solve_ms,"
                                  "total_ms,ratio_to_ssor_cg");
  std::printf("deflated-ssor-cg against ssor-cg: whole solve_electric from zero, 1 thread, relative residual 1e-10, "
              "best of the rounds taken in turns\n");
  const int threads = omp_get_max_threads();
  const SsorCase cases[] = {ssor_cases[0], ssor_cases[1], ssor_cases[2], {"cubic lattice", 0, 2}};
  for (const SsorCase& c : cases) {
    ohm::Domain d;
    if (!ssor_case_domain(c, max_elements, cache_20000, threads, d)) break;
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const ohm::ElectricalConditions bc = end_faces(d);
    struct Run {
      const char* solver;
      std::size_t rows;
      double best = 1e300, setup = 0, solve = 0;
      int iterations = 0;
      std::size_t aggregates = 0;
    };
    std::vector<Run> runs = {{"ssor-cg", 0}, {"deflated-ssor-cg", 0}, {"deflated-ssor-cg", 64},
                             {"deflated-ssor-cg", 1024}};
    const int rounds = d.count() > 500000 ? 2 : d.count() > 50000 ? 4 : 20;
    for (int round = 0; round < rounds; ++round)
      for (Run& run : runs) {
        ohm::ElectricSettings s;
        s.solver.name = run.solver;
        s.solver.tolerance = 1e-10;
        s.solver.aggregate_rows = run.rows;
        const auto t0 = Clock::now();
        const auto r = ohm::solve_electric(d, net, bc, s);
        const double t = since(t0);
        if (t < run.best) {
          run.best = t;
          run.setup = t - (r.report.seconds - r.report.setup_seconds);
          run.solve = r.report.seconds - r.report.setup_seconds;
        }
        run.iterations = r.report.iterations;
        run.aggregates = r.report.aggregates;
      }
    for (const Run& run : runs) {
      const double ratio = run.best / runs[0].best;
      const std::size_t rows = run.aggregates ? ohm::Deflation::rows_for(d.count(), run.rows) : 0;
      std::printf("%s, %zu elements: %-16s rows %4zu: %5zu aggregates, %3d iterations; set-up %.3f ms, iterations "
                  "%.3f ms, whole %.3f ms, ratio to ssor-cg %.2f\n",
                  c.name, d.count(), run.solver, rows, run.aggregates, run.iterations, 1e3 * run.setup,
                  1e3 * run.solve, 1e3 * run.best, ratio);
      csv << c.name << "," << d.count() << "," << run.solver << "," << rows << "," << run.aggregates << ","
          << run.iterations << "," << 1e3 * run.setup << "," << 1e3 * run.solve << "," << 1e3 * run.best << ","
          << ratio << "\n";
    }
  }
  omp_set_num_threads(threads);
}
// Table 1's 5000-element ssor-cg call taken apart: each part timed on its
// own with the arguments solve_electric gives it (the levels it makes, the
// relaxation and levels ssor_setup chooses), best of 10 rounds of 50 calls
// taking turns with the whole call, so that the machine's drift hits them
// alike. The whole call less the parts is the rest of solve_electric.
void breakdown(const std::string& cache) {
  omp_set_num_threads(1);
  ohm::Domain d;
  table1_domain(table1_cases[0], 0, 5000, d, cache);
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
  const auto bc = end_faces(d);
  const FreeSystem system(d, net, bc);
  ohm::ElectricSettings s;
  s.solver.tolerance = 1e-10;
  s.solver.name = "ssor-cg";
  const ohm::NetworkLaplacian K(d.bonds, net.conductance, system.free);
  const SolveElectricSplit made(d, bc, K, s.solver);
  const ohm::SolverSettings& swept = made.settings;
  const ohm::SsorSetup& chosen = made.chosen;
  std::vector<double> x;
  int iterations = 0;
  struct Part {
    const char* name;
    std::function<void()> run;
    double best = 1e300;
  };
  std::vector<Part> parts = {
      {"whole solve_electric", [&] { iterations = ohm::solve_electric(d, net, bc, s).report.iterations; }},
      {"K (diagonal)", [&] { const ohm::NetworkLaplacian k(d.bonds, net.conductance, system.free); }},
      {"sweep levels (slabs)", [&] { const auto l = ohm::field_sweep_levels(d, bc, ohm::Communicator::self()); }},
      {"relaxation pass", [&] { ohm::ssor_setup(K, swept); }},
      {"split of the couplings",
       [&] { const ohm::SsorSystem a(K, chosen.relaxation, ohm::SsorSystem::default_block_rows, chosen.levels); }},
      {"iterations",
       [&] {
         x.assign(d.count(), 0.0);
         ohm::ssor_cg(*made.split, K, system.rhs, x, swept);
       }},
      {"residual check", [&] { ohm::check_residual(K, system.rhs, x); }},  // of the iterations' x
  };
  for (int round = 0; round < 10; ++round)
    for (Part& part : parts) part.best = std::min(part.best, best_of(50, part.run));
  std::ofstream csv = results_csv("electric_breakdown.csv", "part,ms,share");
  const double whole = parts[0].best;
  double rest = whole;
  std::printf("ssor-cg solve_electric, packed cylinder of %zu elements, 1 thread, %d iterations (best of 10 x 50):\n",
              d.count(), iterations);
  for (const Part& part : parts) {
    if (&part != &parts[0]) rest -= part.best;
    std::printf("  %-24s %8.3f ms %6.1f %%\n", part.name, 1e3 * part.best, 100 * part.best / whole);
    csv << part.name << "," << 1e3 * part.best << "," << part.best / whole << "\n";
  }
  std::printf("  %-24s %8.3f ms %6.1f %%\n", "rest of the call", 1e3 * rest, 100 * rest / whole);
  csv << "rest of the call," << 1e3 * rest << "," << rest / whole << "\n";
}
}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "accuracy";
  if (what == "accuracy")
    accuracy(argc > 2 ? std::atof(argv[2]) : 20000, argc > 3 ? std::atoi(argv[3]) : 3, argc > 4 ? std::atof(argv[4]) : 0);
  else if (what == "solvers") solvers(argc > 2 ? std::atof(argv[2]) : 1e6);
  else if (what == "solvers_packed")
    solvers(0, argc > 2 ? static_cast<std::size_t>(std::atof(argv[2])) : 100000, argc > 3 ? argv[3] : "");
  else if (what == "ssor") {
    const double max_elements = argc > 2 ? std::atof(argv[2]) : 1e6;
    ssor_choices(max_elements, argc > 3 ? argv[3] : "");
    ssor_relaxation_variants(max_elements);
  }
  else if (what == "regions") regions(argc > 2 ? std::atof(argv[2]) : 1e5);
  else if (what == "lanes")
    ssor_lanes(argc > 2 ? std::atof(argv[2]) : 1e5, argc > 3 ? argv[3] : "", argc > 4 ? argv[4] : "");
  else if (what == "warm") warm_starts(argc > 2 ? argv[2] : "");
  else if (what == "sweeps") ssor_sweeps(argc > 2 ? std::atof(argv[2]) : 1e5, argc > 3 ? argv[3] : "");
  else if (what == "parts") ssor_parts(argc > 2 ? std::atof(argv[2]) : 1.1e6, argc > 3 ? argv[3] : "");
  else if (what == "kept") kept_resolves(argc > 2 ? std::atof(argv[2]) : 1e5, argc > 3 ? argv[3] : "");
  else if (what == "deflated") deflated(argc > 2 ? std::atof(argv[2]) : 1.1e6, argc > 3 ? argv[3] : "");
  else if (what == "breakdown") breakdown(argc > 2 ? argv[2] : "");
  else {
    std::fprintf(stderr, "usage: bench_electric accuracy [max_count] [seeds] [min_count] | solvers [max_elements] | solvers_packed [count] [domain.h5] | ssor [max_elements] [packing.h5] | regions [max_elements] | lanes [max_elements] [packing_20000.h5] [packing_100000.h5] | warm [packing.h5] | sweeps [max_elements] [packing_20000.h5] | parts [max_elements] [packing_20000.h5] | kept [max_elements] [packing_20000.h5] | deflated [max_elements] [packing_20000.h5] | breakdown [packing_5000.h5]\n");
    return 2;
  }
}

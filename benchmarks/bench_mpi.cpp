// Distributed scaling (issue 7): the electrical solve and explicit heat steps
// on cubic lattices filling the paper's cylinder (r 1 mm, l 5 mm) at ~10^5
// and ~10^6 elements, measured in one run three ways:
//   1 rank  x 1 thread     (rank 0 alone, Communicator::self)
//   1 rank  x 2 threads    (the same, OMP 2)
//   2 ranks x 1 thread     (both ranks, Communicator::world)
// each with the Jacobi CG ("cg"), the multigrid one ("amg-cg", whose
// setup is counted in its CG time) and the SSOR one ("ssor-cg").
// While rank 0 runs alone, rank 1 waits in a sleeping poll (not a spinning
// barrier), so it does not steal the second core. The ways take turns over
// three rounds and each keeps its best time.
//
// Run:    mpirun -np 2 ./build/benchmarks/bench_mpi [max_elements]      (default 1.1e6)
//         (as root add --allow-run-as-root)
// Prints: per size and way: CG time, iterations, whole solve, time per
//         explicit heat step (gathered after each step, and exchanging only the
//         halo), speed-up against 1 x 1; the communication per
//         CG iteration per rank (halo values sent, reduction partials
//         received) and per heat step; and what the measured costs predict
//         for 64 ranks and 10^8 elements.
// CSV:    benchmarks/results/mpi_scaling.csv
#include <mpi.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>

#include "electric/electric_solve.h"
#include "electric/network_laplacian.h"
#include "geometry/cylinder.h"
#include "packing/lattice.h"
#include "parallel/communicator.h"
#include "thermal/heat_conduction.h"

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Rank 0 runs `work`; the others wait for it without spinning.
void on_rank0_alone(const std::function<void()>& work) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) work();
  MPI_Request done;
  MPI_Ibarrier(MPI_COMM_WORLD, &done);
  int finished = 0;
  while (!finished) {
    MPI_Test(&done, &finished, MPI_STATUS_IGNORE);
    if (!finished) usleep(200);
  }
}

struct Timing {
  double solve = 0, cg = 0, step = 0, halo_step = 0;  // heat steps: gathered after each, or halo only
  int iterations = 0;
};

Timing measure(const ohm::Domain& d, const ohm::ElectricalNetwork& net, const ohm::ElectricalConditions& bc,
               const ohm::HeatConduction& heat, const ohm::Communicator& ranks, const char* solver, int repeats,
               int steps) {
  Timing t;
  t.solve = t.cg = t.step = 1e300;
  ohm::ElectricSettings s;
  s.solver.name = solver;
  s.solver.tolerance = 1e-10;
  s.solver.communicator = &ranks;
  std::vector<double> potential;
  for (int k = 0; k < repeats; ++k) {
    MPI_Barrier(ranks.handle());
    const auto t0 = Clock::now();
    const ohm::ElectricSolution r = ohm::solve_electric(d, net, bc, s);
    t.solve = std::min(t.solve, since(t0));
    t.cg = std::min(t.cg, r.report.seconds);  // amg-cg: its setup included
    t.iterations = r.report.iterations;
  }
  std::vector<double> T(d.count(), 293.15), Q(d.count(), 1e-6);
  const double dt = heat.explicit_step_limit();
  MPI_Barrier(ranks.handle());
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) heat.step_explicit(T, Q, dt, ranks);
  t.step = since(t0) / steps;
  MPI_Barrier(ranks.handle());
  const auto t1 = Clock::now();
  for (int k = 0; k < steps; ++k) heat.step_explicit(T, Q, dt, ranks, false);
  t.halo_step = since(t1) / steps;
  heat.gather_temperatures(T, ranks);
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 2) {
    if (rank == 0) std::fprintf(stderr, "bench_mpi: run it with mpirun -np 2 (got %d ranks)\n", size);
    MPI_Finalize();
    return 2;
  }
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 1.1e6;
  const ohm::Communicator& world = ohm::Communicator::world();
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv;
  if (rank == 0) {
    std::filesystem::create_directories("benchmarks/results");
    csv.open("benchmarks/results/mpi_scaling.csv");
    csv << "elements,bonds,way,solver,ranks,threads,cg_seconds,iterations,solve_seconds,step_seconds,cg_speedup,step_speedup,"
           "halo_values_per_rank,reduction_values_per_iteration,halo_step_seconds,halo_step_speedup\n";
    std::printf("Distributed scaling on this machine (2 cores): CG to 1e-10, explicit heat steps\n");
  }
  for (double spacing : {5e-3 / 93, 5e-3 / 200}) {
    const double estimate = std::numbers::pi * 1e-6 * 5e-3 / std::pow(spacing, 3);
    if (estimate > max_elements * 1.2) break;
    ohm::LatticeParameters p;
    p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, 1e-3, 5e-3);
    p.spacing = spacing;
    p.material.resistivity = 0.73e-6;
    p.material.density = 7900;
    p.material.specific_heat = 500;
    p.material.conductivity = 15;
    const ohm::Domain d = ohm::make_lattice(p);
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    ohm::ElectricalConditions bc;
    bc.potentials.push_back({"top", ohm::face_elements(d, ohm::Face::zmin).elements, 1.0});
    bc.potentials.push_back({"bottom", ohm::face_elements(d, ohm::Face::zmax).elements, 0.0});
    const ohm::ThermalConditions tc;
    const ohm::HeatConduction heat(d, ohm::build_thermal_network(d, surfaces), tc);
    const std::size_t n = d.count(), m = d.bond_count();
    const int repeats = n > 200000 ? 1 : 3, steps = n > 200000 ? 20 : 100;

    struct Way {
      const char* name;
      const char* solver;
      int ranks, threads;
      Timing t;
    };
    Way ways[] = {{"1 rank x 1 thread", "cg", 1, 1, {}},      {"1 rank x 2 threads", "cg", 1, 2, {}},
                  {"2 ranks x 1 thread", "cg", 2, 1, {}},     {"1 rank x 1 thread", "amg-cg", 1, 1, {}},
                  {"1 rank x 2 threads", "amg-cg", 1, 2, {}}, {"2 ranks x 1 thread", "amg-cg", 2, 1, {}},
                  {"1 rank x 1 thread", "ssor-cg", 1, 1, {}}, {"1 rank x 2 threads", "ssor-cg", 1, 2, {}},
                  {"2 ranks x 1 thread", "ssor-cg", 2, 1, {}}};
    // Three rounds through all the ways, keeping each one's best: a slow
    // spell of this shared machine then hits every way, not just one.
    for (int round = 0; round < 3; ++round)
      for (Way& w : ways) {
        omp_set_num_threads(w.threads);
        Timing t;
        if (w.ranks == 1)
          on_rank0_alone([&] { t = measure(d, net, bc, heat, ohm::Communicator::self(), w.solver, repeats, steps); });
        else
          t = measure(d, net, bc, heat, world, w.solver, repeats, steps);
        if (round == 0 || t.cg < w.t.cg) w.t.cg = t.cg, w.t.solve = t.solve, w.t.iterations = t.iterations;
        if (round == 0 || t.step < w.t.step) w.t.step = t.step;
        if (round == 0 || t.halo_step < w.t.halo_step) w.t.halo_step = t.halo_step;
      }
    // Communication of the distributed CG: per iteration one halo exchange
    // (values sent by each rank) and two reproducible reductions gathering
    // 1 + 2 series of block partials (values received by each rank).
    std::vector<char> free(n, 1);
    const ohm::NetworkLaplacian K(d.bonds, net.conductance, free, {}, world);
    long halo = static_cast<long>(K.halo()->values_sent()), halo_max = 0;
    MPI_Allreduce(&halo, &halo_max, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
    const ohm::Partition part = world.partition(n);
    const long blocks = static_cast<long>((n + part.block - 1) / part.block);
    const long reduction_values = 3 * blocks;
    if (rank == 0) {
      std::printf("\ncubic lattice: %zu elements, %zu bonds (reduction block %zu)\n", n, m, part.block);
      std::printf("%22s %7s %10s %6s %10s %12s %10s %10s %14s %8s\n", "way", "solver", "cg ms", "iter", "solve ms",
                  "heat step ms", "cg x", "step x", "halo step ms", "x");
      const Timing& base = ways[0].t;
      for (const Way& w : ways) {
        std::printf("%22s %7s %10.2f %6d %10.2f %12.3f %10.2f %10.2f %14.3f %8.2f\n", w.name, w.solver, 1e3 * w.t.cg,
                    w.t.iterations, 1e3 * w.t.solve, 1e3 * w.t.step, base.cg / w.t.cg, base.step / w.t.step,
                    1e3 * w.t.halo_step, base.step / w.t.halo_step);
        csv << n << "," << m << "," << w.name << "," << w.solver << "," << w.ranks << "," << w.threads << "," << w.t.cg << ","
            << w.t.iterations << "," << w.t.solve << "," << w.t.step << "," << base.cg / w.t.cg << ","
            << base.step / w.t.step << "," << (w.ranks > 1 ? halo_max : 0) << ","
            << (w.ranks > 1 ? reduction_values : 0) << "," << w.t.halo_step << "," << base.step / w.t.halo_step << "\n";
      }
      std::printf("  per CG iteration per rank: halo %ld values (%.1f kB) sent, reductions %ld values (%.1f kB) "
                  "received; per heat step: %zu values (%.1f MB) gathered (every rank receives the others' share), "
                  "or %ld values sent in a halo-only step\n",
                  halo_max, 8e-3 * static_cast<double>(halo_max), reduction_values,
                  8e-3 * static_cast<double>(reduction_values), n / 2, 8e-6 * static_cast<double>(n / 2),
                  static_cast<long>(heat.halo_values_sent()));

      // What this predicts for P = 64 ranks and N = 10^8: compute per rank
      // scales with N/P (time per row per iteration measured here on one
      // thread); a subdomain of m = N/P elements of a simple-cubic lattice
      // has ghosts on its 6 faces, 6 m^(2/3), times 1.5 because Morton
      // ranges are less compact than cubes (the 2-rank halo measured here is
      // one cross-section, no guide to that); Jacobi iterations grow as
      // h^-1 ~ N^(1/3); the reductions gather 3 x ~1000 partials.
      if (n > 200000) {
        const double P = 64, N = 1e8, per_rank = N / P;
        const double row_iteration = base.cg / base.iterations / static_cast<double>(n);
        const double iterations = base.iterations * std::cbrt(N / static_cast<double>(n));
        const double ghosts = 1.5 * 6 * std::pow(per_rank, 2.0 / 3);
        const double blocks_big = std::ceil(N / static_cast<double>(ohm::reduction_block(static_cast<std::size_t>(N))));
        const double compute = per_rank * row_iteration;
        // A cluster interconnect: ~10 GB/s, ~2 us per message; each
        // reduction gathers from all 64 ranks (~log2 P message rounds).
        const double halo_time = 8 * ghosts / 10e9 + 6 * 2e-6;
        const double reduction_time = 2 * (std::log2(P) * 2e-6 + 8 * 3 * blocks_big / 10e9);
        std::printf("  predicted for 64 ranks, 10^8 elements: %.0f elements per rank, ~%.0f Jacobi-CG iterations; per "
                    "iteration %.1f ms compute, halo ~%.0f ghosts (%.2f ms), reductions %.0f partials (%.3f ms): "
                    "communication %.1f %% of an iteration, one solve ~%.0f s\n",
                    per_rank, iterations, 1e3 * compute, ghosts, 1e3 * halo_time, 3 * blocks_big,
                    1e3 * reduction_time, 100 * (halo_time + reduction_time) / (compute + halo_time + reduction_time),
                    iterations * (compute + halo_time + reduction_time));
      }
      std::fflush(stdout);
    }
  }
  MPI_Finalize();
  return 0;
}

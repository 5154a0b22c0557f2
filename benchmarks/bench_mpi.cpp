// Distributed scaling (issue 7): the electrical solve and explicit heat steps
// on cubic lattices filling the paper's cylinder (r 1 mm, l 5 mm) at ~10^5
// and ~10^6 elements, measured in one run three ways:
//   1 rank  x 1 thread     (rank 0 alone, Communicator::self)
//   1 rank  x 2 threads    (the same, OMP 2)
//   2 ranks x 1 thread     (both ranks, Communicator::world, each on its
//                           share of the domain as a scene is: its network
//                           built on the share, solve_electric(share, ...),
//                           HeatConduction(share, ...))
// each with the Jacobi CG ("cg"), the multigrid one ("amg-cg", whose
// setup is counted in its CG time) and the SSOR one ("ssor-cg").
// While rank 0 runs alone, rank 1 waits in a sleeping poll (not a spinning
// barrier), so it does not steal the second core. The ways take turns over
// three rounds and each keeps its best time.
//
// Run:    mpirun -np 2 ./build/benchmarks/bench_mpi [max_elements]      (default 1.1e6)
//         mpirun -np 2 ./build/benchmarks/bench_mpi shares [max_elements]
//         mpirun -np 2 ./build/benchmarks/bench_mpi deflated [max_elements]
//         (as root add --allow-run-as-root)
// Prints: per size and way: CG time, iterations, whole solve, time per
//         explicit heat step (gathered after each step, and exchanging only the
//         halo), speed-up against 1 x 1; the communication per
//         CG iteration per rank (halo values sent, reduction partials
//         received) and per heat step; and what the measured costs predict
//         for 64 ranks and 10^8 elements.
//         shares: what each rank holds when it keeps only its share of the
//         domain (parallel/subdomain.h) against the whole domain held by
//         every rank today: bytes of the domain and its electrical network,
//         cg, ssor-cg and amg-cg on the shares against the same solver on
//         the whole domain's rows, and the whole electrical solve both ways
//         (same bits, times side by side), and the ghosts of 8 and 64
//         shares of the same domain against the 6 m^(2/3) of a cube.
//         deflated: deflated-ssor-cg against ssor-cg on one rank and on
//         both ranks' shares, whole solves, the ratio on the same ranks.
//         parts: ssor-cg on both ranks, one thread each, each rank's rows
//         cut into parts and their separator as ssor_cg cuts them
//         (automatic) against one part per rank (sweep_parts = 1), on the lattices of ~10^5,
//         ~10^6 and ~2.4 x 10^6 elements (more than 2^20 rows per rank):
//         parts and separator rows per rank, iterations, whole ssor_cg
//         calls, the ratio, and how far the potentials differ.
// Also:   mpirun -np 2 ./build/benchmarks/bench_mpi parts [max_elements]   (default 2.5e6)
// CSV:    benchmarks/results/mpi_scaling.csv, benchmarks/results/mpi_shares.csv,
//         benchmarks/results/mpi_deflated.csv, benchmarks/results/mpi_parts.csv
#include <mpi.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <string>

#include "electric/electric_solve.h"
#include "electric/network_laplacian.h"
#include "electric/ssor_cg.h"
#include "electric/sweep_order.h"
#include "geometry/cylinder.h"
#include "packing/lattice.h"
#include "parallel/communicator.h"
#include "parallel/subdomain.h"
#include "free_system.h"
#include "results_csv.h"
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

// Best of `repeats` electrical solves (solve(settings) -> ElectricSolution):
// the whole solve, the CG (for amg-cg its set-up included), its iterations.
template <class Solve>
void time_solves(Solve&& solve, const ohm::Communicator& ranks, const char* solver, int repeats, Timing& t) {
  t.solve = t.cg = 1e300;
  ohm::ElectricSettings s;
  s.solver.name = solver;
  s.solver.tolerance = 1e-10;
  s.solver.communicator = &ranks;
  for (int k = 0; k < repeats; ++k) {
    MPI_Barrier(ranks.handle());
    const auto t0 = Clock::now();
    const ohm::ElectricSolution r = solve(s);
    t.solve = std::min(t.solve, since(t0));
    t.cg = std::min(t.cg, r.report.seconds);
    t.iterations = r.report.iterations;
  }
}

// Seconds per step of `steps` calls of step().
template <class Step>
double time_steps(Step&& step, const ohm::Communicator& ranks, int steps) {
  MPI_Barrier(ranks.handle());
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) step();
  return since(t0) / steps;
}

// On the whole domain (one rank here): a heat step gathered to every rank,
// or exchanging only the ghosts.
Timing measure(const ohm::Domain& d, const ohm::ElectricalNetwork& net, const ohm::ElectricalConditions& bc,
               const ohm::HeatConduction& heat, const ohm::Communicator& ranks, const char* solver, int repeats,
               int steps) {
  Timing t;
  time_solves([&](const ohm::ElectricSettings& s) { return ohm::solve_electric(d, net, bc, s); }, ranks, solver,
              repeats, t);
  std::vector<double> T(d.count(), 293.15), Q(d.count(), 1e-6);
  const double dt = heat.explicit_step_limit();
  t.step = time_steps([&] { heat.step_explicit(T, Q, dt, ranks); }, ranks, steps);
  t.halo_step = time_steps([&] { heat.step_explicit(T, Q, dt, ranks, false); }, ranks, steps);
  heat.gather_temperatures(T, ranks);
  return t;
}

// The same on this rank's share (both ranks): a heat step made whole on
// every rank afterwards (what a run does when resistivities follow the
// temperature), or exchanging only the ghosts (what it does otherwise).
Timing measure_share(const ohm::Subdomain& share, const ohm::ElectricalNetwork& net,
                     const ohm::ElectricalConditions& bc, const ohm::HeatConduction& heat,
                     const ohm::Communicator& ranks, const char* solver, int repeats, int steps) {
  Timing t;
  time_solves([&](const ohm::ElectricSettings& s) { return ohm::solve_electric(share, net, bc, s, ranks); }, ranks,
              solver, repeats, t);
  const std::size_t n = share.element.size();
  std::vector<double> T(n, 293.15), Q(n, 1e-6), whole;
  const double dt = heat.explicit_step_limit();
  t.step = time_steps(
      [&] {
        heat.step_explicit(T, Q, dt, ranks);
        whole = ohm::whole_element_field(share, T, ranks);
      },
      ranks, steps);
  t.halo_step = time_steps([&] { heat.step_explicit(T, Q, dt, ranks); }, ranks, steps);
  return t;
}

template <class T>
double bytes(const std::vector<T>& v) {
  return static_cast<double>(v.capacity() * sizeof(T));
}
double bytes(const ohm::Domain& d) {
  const ohm::BondGraph& g = d.bonds;
  return bytes(d.x) + bytes(d.y) + bytes(d.z) + bytes(d.radius) + bytes(d.material) + bytes(d.whole_degree) +
         bytes(g.first) + bytes(g.second) + bytes(g.length) + bytes(g.offset) + bytes(g.neighbor) + bytes(g.bond);
}
double bytes(const ohm::ElectricalNetwork& n) {
  return bytes(n.surface) + bytes(n.volume_fraction) + bytes(n.bond_surface) + bytes(n.conductance) +
         bytes(n.first_share) + bytes(n.resistivity);
}

// 1 V on the end face z = 0, 0 V on the other.
ohm::ElectricalConditions end_faces(const ohm::Domain& d) {
  ohm::ElectricalConditions bc;
  bc.potentials.push_back({"top", ohm::face_elements(d, ohm::Face::zmin).elements, 1.0});
  bc.potentials.push_back({"bottom", ohm::face_elements(d, ohm::Face::zmax).elements, 0.0});
  return bc;
}

ohm::Domain cylinder_lattice(double spacing) {
  ohm::LatticeParameters p;
  p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, 1e-3, 5e-3);
  p.spacing = spacing;
  p.material.resistivity = 0.73e-6;
  p.material.density = 7900;
  p.material.specific_heat = 500;
  p.material.conductivity = 15;
  return ohm::make_lattice(p);
}

// The lattice spacings of the ~10^5 and ~10^6 sizes, those up to max_elements.
std::vector<double> lattice_spacings(double max_elements) {
  std::vector<double> fitting;
  for (double spacing : {5e-3 / 93, 5e-3 / 200})
    if (std::numbers::pi * 1e-6 * 5e-3 / std::pow(spacing, 3) <= max_elements * 1.2) fitting.push_back(spacing);
  return fitting;
}

// On rank 0: benchmarks/results/NAME with its header line (other ranks: not open).
std::ofstream results_csv(int rank, const char* name, const char* header) {
  if (rank != 0) return std::ofstream{};
  return ::results_csv(name, header);
}

// Each rank's share against the whole domain (see the header).
void shares(double max_elements) {
  const ohm::Communicator& world = ohm::Communicator::world();
  const int rank = world.rank();
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv(
      rank, "mpi_shares.csv",
      "elements,ranks,owned_max,ghosts_max,whole_mb,share_mb_max,extract_seconds,cg_whole_seconds,cg_share_seconds,"
      "iterations,ssor_whole_seconds,ssor_share_seconds,amg_whole_seconds,amg_share_seconds,solve_whole_seconds,"
      "solve_share_seconds,same_bits,shares_64_ghosts_mean,shares_64_ghosts_max,cube_ghosts_64");
  if (rank == 0)
    std::printf("Shares of the domain on %d ranks of one thread: memory and the CG, side by side\n", world.size());
  omp_set_num_threads(1);
  for (double spacing : lattice_spacings(max_elements)) {
    const ohm::Domain d = cylinder_lattice(spacing);
    const std::size_t n = d.count();
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const FreeSystem system(d, net, end_faces(d));
    const std::vector<char>& free = system.free;
    const std::vector<double>& rhs = system.rhs;
    const auto t0 = Clock::now();
    const ohm::Subdomain share = ohm::extract_subdomain(d, world.partition(n), rank);
    const ohm::ElectricalNetwork local = ohm::build_network(share.domain, surfaces);
    const double extract = since(t0);
    std::vector<char> free_here(share.element.size());
    std::vector<double> rhs_here(share.element.size());
    for (std::size_t l = 0; l < share.element.size(); ++l) {
      free_here[l] = free[share.element[l]];
      rhs_here[l] = rhs[share.element[l]];
    }
    const ohm::NetworkLaplacian K_whole(d.bonds, net.conductance, free, {}, world);
    const ohm::NetworkLaplacian K_share(share, local.conductance, free_here, {}, world);
    // One solver on the whole domain's rows and on the shares, taking turns
    // over 3 rounds, each keeping its best; whether every potential a share
    // holds came out the same bits both ways (on every rank).
    struct SideBySide {
      double whole = 1e300, shares = 1e300;
      int iterations = 0, same = 0;
    };
    auto side_by_side = [&](const char* solver) {
      ohm::SolverSettings settings;
      settings.name = solver;
      settings.tolerance = 1e-10;
      SideBySide t;
      std::vector<double> x, u;
      for (int round = 0; round < 3; ++round) {
        x.assign(n, 0.0);
        MPI_Barrier(world.handle());
        t.whole = std::min(t.whole, ohm::solve_network(K_whole, rhs, x, settings).seconds);
        u.assign(share.element.size(), 0.0);
        MPI_Barrier(world.handle());
        const ohm::SolveReport r = ohm::solve_network(K_share, rhs_here, u, settings);
        t.shares = std::min(t.shares, r.seconds);
        t.iterations = r.iterations;
      }
      int same = 1;
      for (std::size_t l = 0; l < share.element.size(); ++l)
        same = same && std::memcmp(&u[l], &x[share.element[l]], sizeof(double)) == 0;
      MPI_Allreduce(&same, &t.same, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
      return t;
    };
    const SideBySide cg = side_by_side("cg"), ssor = side_by_side("ssor-cg"), amg = side_by_side("amg-cg");
    const double whole_s = cg.whole, share_s = cg.shares;
    const int iterations = cg.iterations;
    // The whole electrical solve (classification, components, right-hand
    // side, CG, currents, electrode currents, R): on the whole domain with
    // the CG across the ranks, and on the shares.
    const ohm::ElectricalConditions bc = end_faces(d);
    ohm::ElectricSettings electric;
    electric.solver.name = "cg";  // the figures in benchmarks/README.md
    electric.solver.tolerance = 1e-10;
    electric.solver.communicator = &world;
    double solve_whole = 1e300, solve_share = 1e300, r_whole = 0, r_share = 0;
    for (int round = 0; round < 3; ++round) {
      MPI_Barrier(world.handle());
      auto t1 = Clock::now();
      r_whole = ohm::solve_electric(d, net, bc, electric).resistance;
      solve_whole = std::min(solve_whole, since(t1));
      MPI_Barrier(world.handle());
      t1 = Clock::now();
      r_share = ohm::solve_electric(share, local, bc, electric, world).resistance;
      solve_share = std::min(solve_share, since(t1));
    }
    int same = cg.same && std::memcmp(&r_whole, &r_share, sizeof(double)) == 0, same_all = 0;
    MPI_Allreduce(&same, &same_all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    double mine[3] = {static_cast<double>(share.owned()), static_cast<double>(share.ghosts()), bytes(share.domain) + bytes(local)};
    double most[3];
    MPI_Reduce(mine, most, 3, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    if (rank != 0) continue;
    const double whole_mb = 1e-6 * (bytes(d) + bytes(net));
    std::printf("\ncubic lattice: %zu elements, %zu bonds; extraction and its network %.3f s on rank 0\n", n,
                d.bond_count(), extract);
    std::printf("  held per rank: whole domain + network %.1f MB (every rank today); largest share %.0f owned + %.0f "
                "ghosts, %.1f MB (%.2f of the whole)\n",
                whole_mb, most[0], most[1], 1e-6 * most[2], 1e-6 * most[2] / whole_mb);
    std::printf("  cg to 1e-10, %d iterations: on the whole domain's rows %.1f ms, on the shares %.1f ms (ratio %.3f); "
                "potentials and R the same bits both ways: %s\n",
                iterations, 1e3 * whole_s, 1e3 * share_s, share_s / whole_s, same_all ? "yes" : "NO");
    for (const auto& [name, t] : {std::pair{"ssor-cg", ssor}, std::pair{"amg-cg", amg}})
      std::printf("  %s to 1e-10, %d iterations: on the whole domain's rows %.1f ms, on the shares %.1f ms (ratio "
                  "%.3f); the same bits both ways: %s\n",
                  name, t.iterations, 1e3 * t.whole, 1e3 * t.shares, t.shares / t.whole, t.same ? "yes" : "NO");
    std::printf("  solve_electric (R = %.9e ohm): on the whole domain %.1f ms, on the shares %.1f ms (ratio %.3f)\n",
                r_share, 1e3 * solve_whole, 1e3 * solve_share, solve_share / solve_whole);
    // Ghosts of 8 and 64 shares of this domain (serial extraction), against
    // a cube of the same element count (6 m^(2/3)).
    double mean64 = 0, max64 = 0, cube64 = 0;
    for (int P : {8, 64}) {
      const ohm::Partition part = ohm::make_partition(n, P);
      double total = 0, largest = 0;
      for (int r = 0; r < P; ++r) {
        const double g = static_cast<double>(ohm::extract_subdomain(d, part, r).ghosts());
        total += g;
        largest = std::max(largest, g);
      }
      const double cube = 6 * std::pow(static_cast<double>(n) / P, 2.0 / 3);
      std::printf("  %2d shares of %.0f elements: ghosts mean %.0f, largest %.0f; a cube's faces 6 m^(2/3) = %.0f "
                  "(mean / cube %.2f)\n",
                  P, static_cast<double>(n) / P, total / P, largest, cube, total / P / cube);
      if (P == 64) mean64 = total / P, max64 = largest, cube64 = cube;
    }
    csv << n << "," << world.size() << "," << most[0] << "," << most[1] << "," << whole_mb << "," << 1e-6 * most[2]
        << "," << extract << "," << whole_s << "," << share_s << "," << iterations << "," << ssor.whole << ","
        << ssor.shares << "," << amg.whole << "," << amg.shares << "," << solve_whole << ","
        << solve_share << "," << same_all << "," << mean64
        << "," << max64 << "," << cube64 << "\n";
    std::fflush(stdout);
  }
}
}  // namespace

// deflated-ssor-cg against ssor-cg, one rank alone and both ranks on their
// shares (one thread each), whole solve_electric calls from zero on the
// lattices, taking turns over three rounds, each keeping its best.
void deflated(double max_elements) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  omp_set_num_threads(1);
  const ohm::Communicator& world = ohm::Communicator::world();
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv(rank, "mpi_deflated.csv",
                                  "elements,solver,ranks,solve_seconds,cg_seconds,iterations,aggregates,ratio_to_ssor_cg");
  if (rank == 0)
    std::printf("deflated-ssor-cg against ssor-cg, whole solve_electric from zero, 1 thread per rank, tolerance 1e-10\n");
  for (double spacing : lattice_spacings(max_elements)) {
    const ohm::Domain d = cylinder_lattice(spacing);
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const ohm::ElectricalConditions bc = end_faces(d);
    const ohm::Subdomain share = ohm::extract_subdomain(d, world.partition(d.count()), rank);
    const ohm::ElectricalNetwork share_net = ohm::build_network(share.domain, surfaces);
    const int repeats = d.count() > 200000 ? 1 : 3;
    struct Way {
      const char* solver;
      int ranks;
      Timing t;
      std::size_t aggregates = 0;
    };
    Way ways[] = {{"ssor-cg", 1, {}}, {"deflated-ssor-cg", 1, {}}, {"ssor-cg", 2, {}}, {"deflated-ssor-cg", 2, {}}};
    for (int round = 0; round < 3; ++round)
      for (Way& w : ways) {
        Timing t;
        std::size_t aggregates = 0;
        auto solve_here = [&](const ohm::ElectricSettings& s) {
          ohm::ElectricSolution r = w.ranks == 1 ? ohm::solve_electric(d, net, bc, s)
                                                 : ohm::solve_electric(share, share_net, bc, s, world);
          aggregates = r.report.aggregates;
          return r;
        };
        if (w.ranks == 1)
          on_rank0_alone([&] { time_solves(solve_here, ohm::Communicator::self(), w.solver, repeats, t); });
        else
          time_solves(solve_here, world, w.solver, repeats, t);
        if (round == 0 || t.solve < w.t.solve) w.t = t, w.aggregates = aggregates;
      }
    if (rank == 0) {
      std::printf("\ncubic lattice: %zu elements\n%18s %6s %12s %10s %6s %11s %8s\n", d.count(), "solver", "ranks",
                  "solve ms", "cg ms", "iter", "aggregates", "ratio");
      for (const Way& w : ways) {
        const double ratio = w.t.solve / ways[w.ranks == 1 ? 0 : 2].t.solve;
        std::printf("%18s %6d %12.2f %10.2f %6d %11zu %8.2f\n", w.solver, w.ranks, 1e3 * w.t.solve, 1e3 * w.t.cg,
                    w.t.iterations, w.aggregates, ratio);
        csv << d.count() << "," << w.solver << "," << w.ranks << "," << w.t.solve << "," << w.t.cg << ","
            << w.t.iterations << "," << w.aggregates << "," << ratio << "\n";
      }
    }
  }
}

// ssor-cg on both ranks (the whole domain's rows, which give the shares'
// bits), one thread each: each rank's rows in the parts ssor_cg cuts
// (automatic) against one part per rank (what a rank of fewer than 2^19
// rows swept before parts came to several ranks), whole ssor_cg calls
// from zero to 1e-10, taking turns over three rounds, each keeping its best.
void parts(double max_elements) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  omp_set_num_threads(1);
  const ohm::Communicator& world = ohm::Communicator::world();
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv(rank, "mpi_parts.csv",
                                  "elements,rows_per_rank,cut,parts,separator_rows,iterations,seconds,ratio_to_one_part,"
                                  "potential_difference");
  if (rank == 0)
    std::printf("ssor-cg on 2 ranks x 1 thread, each rank's rows in parts and a separator or in one part, whole "
                "ssor_cg calls from zero, tolerance 1e-10\n");
  for (double spacing : {5e-3 / 93, 5e-3 / 200, 5e-3 / 270}) {
    if (std::numbers::pi * 1e-6 * 5e-3 / std::pow(spacing, 3) > max_elements * 1.2) continue;
    const ohm::Domain d = cylinder_lattice(spacing);
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const ohm::ElectricalConditions bc = end_faces(d);
    const FreeSystem system(d, net, bc);
    const std::vector<double>& rhs = system.rhs;
    const ohm::NetworkLaplacian K(d.bonds, net.conductance, system.free, {}, world);
    const std::vector<std::int32_t> levels = ohm::field_sweep_levels(d, bc, world);
    ohm::SolverSettings settings;
    settings.name = "ssor-cg";
    settings.tolerance = 1e-10;
    settings.communicator = &world;
    settings.sweep_levels = &levels;
    struct Cut {
      const char* name;
      std::size_t parts;  // SolverSettings::sweep_parts (0: automatic)
      double seconds = 1e300;
      int iterations = 0;
      std::vector<double> x;
    };
    Cut cuts[] = {{"automatic", 0, 1e300, 0, {}}, {"one part", 1, 1e300, 0, {}}};
    for (int round = 0; round < 3; ++round)
      for (Cut& c : cuts) {
        std::vector<double> x(d.count(), 0.0);
        MPI_Barrier(MPI_COMM_WORLD);
        const auto t0 = Clock::now();
        settings.sweep_parts = c.parts;
        const ohm::SolveReport r = ohm::ssor_cg(K, rhs, x, settings);
        double seconds = since(t0);
        MPI_Allreduce(MPI_IN_PLACE, &seconds, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        if (!r.converged) throw std::runtime_error("bench_mpi parts: ssor-cg did not converge");
        c.seconds = std::min(c.seconds, seconds);
        c.iterations = r.iterations;
        c.x = std::move(x);
      }
    double difference = 0.0;  // largest over the elements, of potentials of order 1 V
    for (std::size_t i = 0; i < d.count(); ++i) difference = std::max(difference, std::abs(cuts[0].x[i] - cuts[1].x[i]));
    for (const Cut& c : cuts) {
      settings.sweep_parts = c.parts;
      const ohm::SsorSetup chosen = ohm::ssor_setup(K, settings);
      const ohm::SsorSystem A(K, chosen.relaxation, ohm::SsorSystem::rows_per_part(K.size(), c.parts), chosen.levels,
                              ohm::SsorSystem::Sweeps::wide, ohm::SsorSystem::Reuse::once, chosen.cut_levels);
      const std::size_t cut_parts = A.parts(), separator = A.separator_rows();
      // Rank 0's figures (the ranks' shares are of one size to a row).
      if (rank == 0) {
        if (c.parts == 0)
          std::printf("\ncubic lattice: %zu elements, %zu rows on rank 0\n%12s %6s %14s %6s %10s %8s\n", d.count(),
                      A.size(), "cut", "parts", "separator rows", "iter", "ms", "ratio");
        const double ratio = c.seconds / cuts[1].seconds;
        std::printf("%12s %6zu %14zu %6d %10.1f %8.2f\n", c.name, cut_parts, separator, c.iterations, 1e3 * c.seconds,
                    ratio);
        csv << d.count() << "," << A.size() << "," << c.name << "," << cut_parts << "," << separator << ","
            << c.iterations << "," << c.seconds << "," << ratio << "," << difference << "\n";
      }
    }
    if (rank == 0) std::printf("  largest difference of the potentials between the two: %.2e V\n", difference);
  }
}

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
  if (argc > 1 && std::string(argv[1]) == "shares") {
    shares(argc > 2 ? std::atof(argv[2]) : 1.1e6);
    MPI_Finalize();
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "parts") {
    parts(argc > 2 ? std::atof(argv[2]) : 2.5e6);
    MPI_Finalize();
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "deflated") {
    deflated(argc > 2 ? std::atof(argv[2]) : 1.1e6);
    MPI_Finalize();
    return 0;
  }
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 1.1e6;
  const ohm::Communicator& world = ohm::Communicator::world();
  const ohm::TableSurfaces surfaces(ohm::terreros_table());
  std::ofstream csv = results_csv(
      rank, "mpi_scaling.csv",
      "elements,bonds,way,solver,ranks,threads,cg_seconds,iterations,solve_seconds,step_seconds,cg_speedup,"
      "step_speedup,halo_values_per_rank,reduction_values_per_iteration,halo_step_seconds,halo_step_speedup");
  if (rank == 0) std::printf("Distributed scaling on this machine (2 cores): CG to 1e-10, explicit heat steps\n");
  for (double spacing : lattice_spacings(max_elements)) {
    const ohm::Domain d = cylinder_lattice(spacing);
    const ohm::ElectricalNetwork net = ohm::build_network(d, surfaces);
    const ohm::ElectricalConditions bc = end_faces(d);
    const ohm::ThermalConditions tc;
    const ohm::HeatConduction heat(d, ohm::build_thermal_network(d, surfaces), tc);
    const ohm::Subdomain share = ohm::extract_subdomain(d, world.partition(d.count()), rank);
    const ohm::ElectricalNetwork share_net = ohm::build_network(share.domain, surfaces);
    const ohm::HeatConduction share_heat(share, ohm::build_thermal_network(share.domain, surfaces), tc, world);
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
          t = measure_share(share, share_net, bc, share_heat, world, w.solver, repeats, steps);
        if (round == 0 || t.cg < w.t.cg) w.t.cg = t.cg, w.t.solve = t.solve, w.t.iterations = t.iterations;
        if (round == 0 || t.step < w.t.step) w.t.step = t.step;
        if (round == 0 || t.halo_step < w.t.halo_step) w.t.halo_step = t.halo_step;
      }
    // Communication of the distributed CG: per iteration one halo exchange
    // (values sent by each rank) and two reproducible reductions gathering
    // 1 + 2 series of block partials (values received by each rank).
    std::vector<char> free(share.element.size(), 1);
    const ohm::NetworkLaplacian K(share, share_net.conductance, free, {}, world);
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
                  static_cast<long>(share_heat.halo_values_sent()));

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

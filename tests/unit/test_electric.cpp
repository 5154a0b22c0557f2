// The electrical network: cases computable by hand (chains, a cubic block,
// two materials in series, an EMF, an imposed current), conservation of
// current, agreement of the matrix-free CG with the direct solvers, thread-
// count independence, and floating components.
#include <omp.h>

#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <numbers>
#include <random>
#include <set>

#include "core/parallel_for.h"
#include "core/error.h"
#include "dem/bond_detection.h"
#include "electric/components.h"
#include "electric/conjugate_gradient.h"
#include "electric/deflation.h"
#include "electric/electric_solve.h"
#include "electric/network.h"
#include "electric/network_laplacian.h"
#include "electric/preconditioner.h"
#include "electric/ssor_cg.h"
#include "electric/sweep_order.h"
#include "geometry/box.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "packing/compaction.h"
#include "packing/lattice.h"
#include "parallel/partition.h"

#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::WithinRel;

namespace {
const TableSurfaces terreros(terreros_table());

Domain block(int nx, int ny, int nz, double s = 1e-4, double rho = 1e-6) { return test::cubic_block(nx, ny, nz, s, rho); }

ElectricalConditions between_faces(const Domain& d, Face a, Face b, double va = 1.0, double vb = 0.0) {
  ElectricalConditions bc;
  bc.potentials.push_back({"a", face_elements(d, a).elements, va});
  bc.potentials.push_back({"b", face_elements(d, b).elements, vb});
  return bc;
}

// An iterative solution against lu's on the same network: R and every
// connected element's potential to 1e-9.
void check_against_lu(const Domain& d, const ElectricSolution& s, const ElectricSolution& lu) {
  CHECK_THAT(s.resistance, WithinRel(lu.resistance, 1e-9));
  for (std::size_t i = 0; i < d.count(); ++i)
    if (std::isfinite(lu.potential[i])) CHECK(std::abs(s.potential[i] - lu.potential[i]) < 1e-9);
}

// The elements a system K u = rhs is solved for: off the first electrode
// and bonded to it (not a rattler, whose potential lu leaves NaN, nor an
// unbonded element of the other face).
std::vector<char> free_elements(const Domain& d, const ElectricalConditions& bc, const ElectricSolution& lu) {
  std::vector<char> free(d.count(), 1);
  for (index_t i : bc.potentials[0].elements) free[i] = 0;
  for (std::size_t i = 0; i < d.count(); ++i)
    if (std::isnan(lu.potential[i]) || d.bonds.degree(static_cast<index_t>(i)) == 0) free[i] = 0;
  return free;
}

ElectricSettings with_solver(const char* name, double tolerance = 1e-12) {
  ElectricSettings s;
  s.solver.name = name;
  s.solver.tolerance = tolerance;
  return s;
}
}  // namespace

TEST_CASE("surface table: Terreros values at 6, 8, 12 and linear between") {
  CHECK_THAT(terreros.at(6).alpha, WithinRel(4.0, 1e-15));
  CHECK_THAT(terreros.at(6).fv, WithinRel(std::numbers::pi / 6, 1e-15));
  CHECK_THAT(terreros.at(12).alpha, WithinRel(std::sqrt(2.0), 1e-15));
  CHECK_THAT(terreros.at(12).fv, WithinRel(std::numbers::pi / (3 * std::sqrt(2.0)), 1e-15));
  CHECK_THAT(terreros.at(8).alpha, WithinRel(2.3094, 1e-4));
  // Inscribed-sphere relation n alpha = 4 pi / f_v holds at 6, 8 and 12.
  for (double n : {6.0, 8.0, 12.0}) CHECK_THAT(n * terreros.at(n).alpha, WithinRel(4 * std::numbers::pi / terreros.at(n).fv, 1e-12));
  CHECK_THAT(terreros.at(10).alpha, WithinRel(0.5 * (terreros.at(8).alpha + std::sqrt(2.0)), 1e-14));
  CHECK(terreros.at(2).alpha == terreros.at(6).alpha);    // held below 6
  CHECK(terreros.at(20).alpha == terreros.at(12).alpha);  // and above 12
  CHECK_THROWS_AS(TableSurfaces({{8, 1, 0.5}, {6, 1, 0.5}}), InputError);
}

TEST_CASE("a chain of N elements is N-1 equal resistors in series") {
  // Every chain element has 1 or 2 bonds: alpha held at 4, S = 4 r^2 = s^2,
  // each bond rho s / s^2.
  const double s = 1e-4, rho = 2e-6;
  const Domain d = block(10, 1, 1, s, rho);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto r = solve_electric(d, net, between_faces(d, Face::xmin, Face::xmax, 3.0, 1.0), with_solver("cg"));
  CHECK_THAT(r.resistance, WithinRel(9 * rho / s, 1e-10));
  // Linear potential along the chain.
  for (std::size_t i = 0; i < d.count(); ++i) {
    const double t = (d.x[i] - 0.5 * s) / (9 * s);
    CHECK_THAT(r.potential[i], WithinRel(3.0 - 2.0 * t, 1e-10));
  }
}

TEST_CASE("a cubic block between two faces: columns in parallel, exactly") {
  // nx ny columns of nz-1 bonds, each rho/s: R = (nz-1) rho / (s nx ny).
  const double s = 1e-4, rho = 0.73e-6;
  const Domain d = block(5, 4, 8, s, rho);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  for (const char* solver : {"cg", "deflated-ssor-cg", "cholesky", "ldlt", "lu", "eigen-cg"}) {
    INFO(solver);
    const auto r = solve_electric(d, net, bc, with_solver(solver));
    CHECK_THAT(r.resistance, WithinRel(7 * rho / (s * 20), 1e-9));
    // Current conservation: what leaves one electrode enters the other.
    CHECK_THAT(-r.electrode_current[1], WithinRel(r.electrode_current[0], 1e-9));
  }
}

TEST_CASE("two materials in series: half-bonds split at the contact plane") {
  // Two stacked blocks, rho1 below z = 4 s and rho2 above, with a bond
  // across the interface made of two half-bonds: R per column =
  // 3 rho1/s + (rho1 + rho2)/(2 s) + 3 rho2/s.
  const double s = 1e-4, rho1 = 1e-6, rho2 = 5e-6;
  Domain d = block(3, 3, 8, s, rho1);
  Material other = d.materials[0];
  other.resistivity = rho2;
  d.materials.push_back(other);
  for (std::size_t i = 0; i < d.count(); ++i) d.material[i] = d.z[i] > 4 * s ? 1 : 0;
  const ElectricalNetwork net = build_network(d, terreros);
  const auto r = solve_electric(d, net, between_faces(d, Face::zmin, Face::zmax), with_solver("cg"));
  const double column = 3 * rho1 / s + 0.5 * (rho1 + rho2) / s + 3 * rho2 / s;
  CHECK_THAT(r.resistance, WithinRel(column / 9, 1e-10));
}

TEST_CASE("an EMF in an open chain raises the potential by its value, with no current") {
  const Domain d = block(6, 1, 1);
  const ElectricalNetwork net = build_network(d, terreros);
  ElectricalConditions bc;
  bc.potentials.push_back({"ground", face_elements(d, Face::xmin).elements, 0.0});
  bc.emfs.push_back({{2}, 0.25});
  const auto r = solve_electric(d, net, bc, with_solver("cg"));
  const index_t i = d.bonds.first[2], j = d.bonds.second[2];
  CHECK(r.potential[j] - r.potential[i] == Approx(0.25).epsilon(1e-10));
  for (double w : r.current) CHECK(std::abs(w) < 1e-9 * 0.25 * net.conductance[0]);
}

TEST_CASE("an imposed current gives V = I R against the grounded face") {
  const double s = 1e-4, rho = 1e-6;
  const Domain d = block(4, 4, 6, s, rho);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto two = solve_electric(d, net, between_faces(d, Face::zmin, Face::zmax), with_solver("cg"));
  // Injecting I spread equally over the top face is not the same as an
  // equipotential top; on this block the columns are identical, so it is.
  ElectricalConditions bc;
  bc.potentials.push_back({"ground", face_elements(d, Face::zmax).elements, 0.0});
  bc.currents.push_back({"in", face_elements(d, Face::zmin).elements, 2.0});
  const auto r = solve_electric(d, net, bc, with_solver("cg"));
  CHECK_THAT(r.injected_potential[0], WithinRel(2.0 * two.resistance, 1e-9));
  CHECK_THAT(-r.electrode_current[0], WithinRel(2.0, 1e-9));  // all of it reaches the ground
}

TEST_CASE("random packing: CG agrees with the direct solvers and is independent of the thread count") {
  const ShareEveryLoop share;  // short loops too run on both threads
  const Domain d = test::packed_cylinder(603);  // not a multiple of the operator's chunk of 8 rows
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const auto lu = solve_electric(d, net, bc, with_solver("lu"));
  omp_set_num_threads(1);
  const auto cg1 = solve_electric(d, net, bc, with_solver("cg"));
  omp_set_num_threads(2);
  const auto cg2 = solve_electric(d, net, bc, with_solver("cg"));
  // Bit for bit (memcmp: dropped rattlers hold NaN, which == never matches).
  REQUIRE(cg1.potential.size() == cg2.potential.size());
  CHECK(std::memcmp(cg1.potential.data(), cg2.potential.data(), cg1.potential.size() * sizeof(double)) == 0);
  CHECK(cg1.report.iterations == cg2.report.iterations);
  check_against_lu(d, cg1, lu);
  // Kirchhoff's current law at every free element: bond currents sum to zero.
  std::vector<char> fixed(d.count(), 0);
  for (const auto& c : bc.potentials)
    for (index_t i : c.elements) fixed[i] = 1;
  const double scale = std::abs(cg1.electrode_current[0]);
  for (std::size_t i = 0; i < d.count(); ++i) {
    if (fixed[i] || !std::isfinite(cg1.potential[i])) continue;
    double sum = 0;
    for (std::int64_t k = d.bonds.offset[i]; k < d.bonds.offset[i + 1]; ++k) {
      const index_t b = d.bonds.bond[k];
      sum += d.bonds.first[b] == static_cast<index_t>(i) ? cg1.current[b] : -cg1.current[b];
    }
    CHECK(std::abs(sum) < 1e-8 * scale);
  }
  // Joule heat equals V I (Tellegen): sum of w^2 / c over bonds.
  double heat = 0;
  for (std::size_t b = 0; b < d.bond_count(); ++b) heat += cg1.current[b] * cg1.current[b] / net.conductance[b];
  CHECK_THAT(heat, WithinRel(1.0 * cg1.electrode_current[0], 1e-8));
  // A warm start from the solution converges at once.
  ElectricSettings warm = with_solver("cg");
  const auto again = solve_electric(d, net, bc, warm, &cg1.potential);
  CHECK(again.report.iterations <= 1);
  // The matrix-free operator (SELL-C-sigma: rows sorted by degree within
  // windows of 128 and padded in chunks of 8) against K assembled from the
  // CSR adjacency by Eigen: the same products to round-off, zero on fixed
  // rows (603 rows: the last window and the last chunk are partial).
  std::vector<char> free(d.count(), 1);
  for (index_t i : bc.potentials[0].elements) free[i] = 0;
  const NetworkLaplacian K(d.bonds, net.conductance, free);
  std::vector<std::int64_t> compact;
  const Eigen::SparseMatrix<double> A = K.assemble(compact);
  std::vector<double> x(d.count()), y;
  Eigen::VectorXd xc(A.rows());
  for (std::size_t i = 0; i < d.count(); ++i) {
    x[i] = free[i] ? std::sin(0.37 * static_cast<double>(i)) : 0.0;
    if (free[i]) xc[compact[i]] = x[i];
  }
  K.apply(x, y);
  const Eigen::VectorXd yc = A * xc;
  const double norm = yc.cwiseAbs().maxCoeff();
  for (std::size_t i = 0; i < d.count(); ++i) {
    if (free[i]) CHECK(std::abs(y[i] - yc[compact[i]]) <= 1e-13 * norm);
    else CHECK(y[i] == 0.0);
  }
  // Sorting the rows moves where a row is stored, not the order of its
  // sum: each is the CSR row loop's, bit for bit (so solves are unchanged).
  for (std::size_t i = 0; i < d.count(); ++i) {
    if (!free[i]) continue;
    double row = K.diagonal()[i] * x[i];
    for (std::int64_t k = d.bonds.offset[i]; k < d.bonds.offset[i + 1]; ++k) {
      const index_t j = d.bonds.neighbor[k];
      row -= (free[j] ? net.conductance[d.bonds.bond[k]] : 0.0) * x[j];
    }
    CHECK(y[i] == row);
  }
}

TEST_CASE("multigrid-preconditioned CG: the direct solution, in a number of iterations that does not grow with the element count") {
  // On the packing: the same potentials as lu, to the tolerance.
  const Domain d = test::packed_cylinder(603);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const auto lu = solve_electric(d, net, bc, with_solver("lu"));
  const auto amg = solve_electric(d, net, bc, with_solver("amg-cg"));
  CHECK(amg.report.solver == "amg-cg");
  CHECK(amg.report.residual <= 1e-12);
  CHECK(amg.report.setup_seconds > 0);
  check_against_lu(d, amg, lu);
  // Cubic bars 8 x 8 x 32 and 16 x 16 x 64 (h halved): Jacobi-CG needs about
  // twice the iterations (it scales as h^-1), multigrid about as many.
  auto iterations = [](int k, const char* solver) {
    const Domain bar = block(k, k, 4 * k);
    const auto r = solve_electric(bar, build_network(bar, terreros), between_faces(bar, Face::zmin, Face::zmax),
                                  with_solver(solver, 1e-10));
    return r.report.iterations;
  };
  const int jacobi_coarse = iterations(8, "cg"), jacobi_fine = iterations(16, "cg");
  const int amg_coarse = iterations(8, "amg-cg"), amg_fine = iterations(16, "amg-cg");
  INFO("Jacobi " << jacobi_coarse << " -> " << jacobi_fine << ", multigrid " << amg_coarse << " -> " << amg_fine);
  CHECK(jacobi_fine > 1.6 * jacobi_coarse);
  CHECK(amg_fine <= 1.3 * amg_coarse + 1);
  CHECK(4 * amg_fine < jacobi_fine);
}

TEST_CASE("SSOR-preconditioned CG (Eisenstat's trick): the direct solution in fewer iterations, the same bits for any thread count") {
  const ShareEveryLoop share;  // short loops too run on both threads
  const Domain d = test::packed_cylinder(603);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const auto lu = solve_electric(d, net, bc, with_solver("lu"));
  const auto ssor = solve_electric(d, net, bc, with_solver("ssor-cg"));
  const auto jacobi = solve_electric(d, net, bc, with_solver("cg"));
  CHECK(ssor.report.solver == "ssor-cg");
  CHECK(ssor.report.converged);
  CHECK(ssor.report.residual <= 1e-12);
  check_against_lu(d, ssor, lu);
  CHECK(ssor.kirchhoff_residual < 1e-9);
  INFO("iterations: Jacobi " << jacobi.report.iterations << ", SSOR " << ssor.report.iterations);
  CHECK(ssor.report.iterations < 0.6 * jacobi.report.iterations);
  // A warm start from the solution converges at once.
  CHECK(solve_electric(d, net, bc, with_solver("ssor-cg"), &ssor.potential).report.iterations <= 1);

  // The transformed operator against its definition, with parts of 64 rows
  // (10 parts and their separator, so the couplings across it are exercised):
  // A^ v = (D~ + L)^-1 K (D~ + U)^-1 v, and the two products undo the sweeps.
  const std::vector<char> free = free_elements(d, bc, lu);
  const NetworkLaplacian K(d.bonds, net.conductance, free);
  // The transformed system's vectors are in sweep order (v, y, reference
  // and back here), the others in K's (t and kt).
  const SsorSystem A(K, 1.3, 64);
  std::vector<double> v(d.count()), y, t, kt, reference, back;
  for (std::size_t at = 0; at < d.count(); ++at)
    v[at] = free[A.sweep_row(at)] ? std::sin(0.37 * static_cast<double>(at)) : 0.0;
  A.apply(v, y);
  A.backward_sweep(v, t);
  K.apply(t, kt);
  A.forward_sweep(kt, reference);
  double scale = 0;
  for (double r : reference) scale = std::max(scale, std::abs(r));
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(y[i] - reference[i]) <= 1e-12 * scale);
  A.original_residual().apply(reference, back);  // (D~ + L) (D~ + L)^-1 K t = K t
  A.upper_product(t, y);                          // (D~ + U) (D~ + U)^-1 v = v
  for (std::size_t at = 0; at < d.count(); ++at) {
    const double kt_at = kt[A.sweep_row(at)];
    CHECK(std::abs(back[at] - kt_at) <= 1e-12 * std::abs(kt_at) + 1e-300);
    CHECK(std::abs(y[at] - v[at]) <= 1e-12);
  }

  // Four rows at a time in 256-bit vectors (where the CPU has AVX2) and
  // lane by lane: the same operations in the same order, so the same bits
  // of A^ v and of both sweeps. Rows swept together must not be coupled:
  // lane by lane, a row would read the new value of the one before it, in
  // a vector the old one.
  INFO("256-bit sweeps on this CPU: " << A.wide());
  const SsorSystem plain(K, 1.3, 64, nullptr, SsorSystem::Sweeps::row_by_row);
  CHECK_FALSE(plain.wide());
  CHECK(plain.chunks() == A.chunks());
  CHECK(plain.chunks() < d.count() / 2);  // most rows share their chunk
  std::vector<double> y_plain, t_plain, f_wide, f_plain;
  A.apply(v, y);
  plain.apply(v, y_plain);
  A.backward_sweep(v, t);
  plain.backward_sweep(v, t_plain);
  A.forward_sweep(v, f_wide);
  plain.forward_sweep(v, f_plain);
  CHECK(std::memcmp(y_plain.data(), y.data(), y.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(t_plain.data(), t.data(), t.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(f_plain.data(), f_wide.data(), f_wide.size() * sizeof(double)) == 0);

  // A manufactured solution, parts of 64 rows, 1 and 2 threads: x_true
  // back to the tolerance times K's condition number, the same bits.
  std::vector<double> truth(d.count(), 0.0), rhs;
  for (std::size_t i = 0; i < d.count(); ++i) truth[i] = free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
  K.apply(truth, rhs);
  SolverSettings settings;
  settings.tolerance = 1e-13;
  std::vector<double> x1(d.count(), 0.0), x2(d.count(), 0.0);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const SolveReport r1 = ssor_cg(K, rhs, x1, settings, 64);
  omp_set_num_threads(2);
  const SolveReport r2 = ssor_cg(K, rhs, x2, settings, 64);
  omp_set_num_threads(threads);
  CHECK(r1.converged);
  CHECK(r1.residual <= 1e-13);
  CHECK(r1.iterations == r2.iterations);
  CHECK(std::memcmp(x1.data(), x2.data(), x1.size() * sizeof(double)) == 0);
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(x1[i] - truth[i]) <= 1e-8);

  // Relaxation outside (0, 2), where SSOR diverges, is refused by name.
  settings.relaxation = 2.0;  // the bound itself
  CHECK_THROWS_WITH(ssor_cg(K, rhs, x1, settings), Catch::Contains("relaxation = 2 is outside") && Catch::Contains("(0, 2)"));
}

TEST_CASE("ssor-cg's parts and their separator: SSOR's matrix in that order, row for row the same bits") {
  const Domain d = test::packed_cylinder(603);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const std::vector<char> free = free_elements(d, bc, solve_electric(d, net, bc, with_solver("lu")));
  const NetworkLaplacian K(d.bonds, net.conductance, free);
  const std::vector<std::int32_t> slabs = field_sweep_levels(d, bc, Communicator::self());
  const std::size_t n = d.count();
  std::vector<double> w(n);  // in element order
  for (std::size_t i = 0; i < n; ++i) w[i] = free[i] ? std::sin(0.37 * static_cast<double>(i)) + 0.1 : 0.0;
  // Swept in element order, in slabs, and in element order inside parts cut across the slabs.
  using Levels = const std::vector<std::int32_t>*;
  for (const auto& [levels, cut_levels] : {std::pair<Levels, Levels>{nullptr, nullptr}, {&slabs, nullptr}, {nullptr, &slabs}}) {
    INFO("levels: " << (levels ? "slabs across the field" : "none (element order)") << ", cut along "
                    << (cut_levels ? "the slabs" : "them"));
    const SsorSystem parts(K, 1.3, 64, levels, SsorSystem::Sweeps::wide, SsorSystem::Reuse::once, cut_levels);
    REQUIRE(parts.separated());
    CHECK(parts.blocks() == SsorSystem::parts_for(n, 64) + 1);
    std::vector<std::size_t> block_of(n);
    std::vector<std::int32_t> position(n);  // each element's sweep position
    for (std::size_t b = 0; b < parts.blocks(); ++b)
      for (std::size_t at = parts.block_start(b); at < parts.block_start(b + 1); ++at)
        block_of[parts.sweep_row(at)] = b, position[parts.sweep_row(at)] = static_cast<std::int32_t>(at);
    // No bond that conducts joins two parts (ten parts of ~60 rows here,
    // so the separator holds nearly half the rows).
    const std::size_t separator = parts.blocks() - 1;
    std::size_t across = 0, separator_rows = 0;
    for (std::size_t i = 0; i < n; ++i) {
      separator_rows += block_of[i] == separator;
      for (std::int64_t e = d.bonds.offset[i]; e < d.bonds.offset[i + 1]; ++e) {
        const auto j = static_cast<std::size_t>(d.bonds.neighbor[e]);
        if (!free[i] || !free[j] || net.conductance[d.bonds.bond[e]] == 0.0) continue;
        across += block_of[i] != block_of[j] && block_of[i] != separator && block_of[j] != separator;
      }
    }
    CHECK(across == 0);
    CHECK(separator_rows > 0);
    CHECK(separator_rows < n / 2);
    // With levels, no level is cut: each part's levels lie above the part's before.
    if (levels || cut_levels)
      for (std::size_t b = 0; b + 1 < separator; ++b) {
        std::int32_t highest = std::numeric_limits<std::int32_t>::min(), lowest_next = std::numeric_limits<std::int32_t>::max();
        for (std::size_t i = 0; i < n; ++i) {
          if (block_of[i] == b) highest = std::max(highest, slabs[i]);
          if (block_of[i] == b + 1) lowest_next = std::min(lowest_next, slabs[i]);
        }
        CHECK(highest < lowest_next);
      }
    // The same matrix as one block swept in that order (its levels the
    // sweep positions): the parts side by side and the separator after
    // them forward, before them back, give each row's sums the same
    // couplings in the same order, so the same bits.
    const SsorSystem one(K, 1.3, SsorSystem::default_block_rows, &position);
    REQUIRE(one.blocks() == 1);
    auto in_sweep_order = [&](const SsorSystem& A) {
      std::vector<double> v(n);
      for (std::size_t at = 0; at < n; ++at) v[at] = w[A.sweep_row(at)];
      return v;
    };
    auto to_elements = [&](const SsorSystem& A, const std::vector<double>& swept) {
      std::vector<double> by_element(n);
      for (std::size_t at = 0; at < n; ++at) by_element[A.sweep_row(at)] = swept[at];
      return by_element;
    };
    std::vector<double> y_parts, y_one, t_parts, t_one, f_parts, f_one;
    parts.apply(in_sweep_order(parts), y_parts);
    one.apply(in_sweep_order(one), y_one);
    parts.backward_sweep(in_sweep_order(parts), t_parts);  // t in K's order
    one.backward_sweep(in_sweep_order(one), t_one);
    parts.forward_sweep(w, f_parts);  // b^ in sweep order
    one.forward_sweep(w, f_one);
    const std::vector<double> a = to_elements(parts, y_parts), b = to_elements(one, y_one);
    const std::vector<double> fa = to_elements(parts, f_parts), fb = to_elements(one, f_one);
    CHECK(std::memcmp(a.data(), b.data(), n * sizeof(double)) == 0);
    CHECK(std::memcmp(t_parts.data(), t_one.data(), n * sizeof(double)) == 0);
    CHECK(std::memcmp(fa.data(), fb.data(), n * sizeof(double)) == 0);
    // Refilled for new conductances (none cut), the parts give the bits of
    // parts built anew; with a bond cut the separator may differ, and the
    // refill declines.
    std::vector<double> conductance = net.conductance;
    for (std::size_t e = 0; e < conductance.size(); ++e) conductance[e] *= 1.0 + 0.3 * std::sin(0.7 * static_cast<double>(e));
    const NetworkLaplacian K2(d.bonds, conductance, free);
    SsorSystem kept(K, 1.3, 64, levels, SsorSystem::Sweeps::wide, SsorSystem::Reuse::refillable, cut_levels);
    REQUIRE(kept.refill(K2, 1.3, 64, levels, cut_levels));
    const SsorSystem anew(K2, 1.3, 64, levels, SsorSystem::Sweeps::wide, SsorSystem::Reuse::once, cut_levels);
    std::vector<double> y_kept, y_anew;
    kept.apply(in_sweep_order(anew), y_kept);
    anew.apply(in_sweep_order(anew), y_anew);
    CHECK(std::memcmp(y_kept.data(), y_anew.data(), n * sizeof(double)) == 0);
    std::size_t cut = 0;
    while (!(free[d.bonds.first[cut]] && free[d.bonds.second[cut]])) ++cut;
    conductance[cut] = 0.0;
    CHECK_FALSE(kept.refill(NetworkLaplacian(d.bonds, conductance, free), 1.3, 64, levels, cut_levels));
  }
}

namespace {
// K on the free elements of a packing (603 elements unless said), between its end faces.
struct PackedLaplacian {
  explicit PackedLaplacian(std::size_t count = 603) : d(test::packed_cylinder(count)) {}
  Domain d;
  ElectricalNetwork net = build_network(d, terreros);
  ElectricalConditions bc = between_faces(d, Face::zmin, Face::zmax);
  std::vector<char> free = free_elements(d, bc, solve_electric(d, net, bc, with_solver("lu")));
  NetworkLaplacian K{d.bonds, net.conductance, free};
};

// Forwards the products only, so that conjugate_gradient makes its passes
// over the direction itself.
class ProductsOnly final : public LinearOperator {
 public:
  explicit ProductsOnly(const LinearOperator& a) : a_(a) {}
  std::size_t size() const override { return a_.size(); }
  void apply(const std::vector<double>& x, std::vector<double>& y) const override { a_.apply(x, y); }

 private:
  const LinearOperator& a_;
};
}  // namespace

TEST_CASE("ssor-cg folds the CG's passes over its direction into the sweeps: the same bits as making them apart") {
  const PackedLaplacian packed;
  const Domain& d = packed.d;
  const std::vector<char>& free = packed.free;
  const NetworkLaplacian& K = packed.K;
  std::vector<double> truth(d.count(), 0.0), rhs;
  for (std::size_t i = 0; i < d.count(); ++i) truth[i] = free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
  K.apply(truth, rhs);
  const std::size_t sum_block = reduction_block(d.count());  // 256 rows here
  // One block, parts of one reduction block each (three, and their
  // separator), and parts of a quarter of one: the parts and the separator
  // end anywhere, so reduction blocks are cut by one edge or by several.
  for (const std::size_t block_rows : {SsorSystem::default_block_rows, sum_block, sum_block / 4}) {
    INFO("sweep blocks of " << block_rows << " rows");
    const SsorSystem A(K, 1.3, block_rows);
    CHECK(A.blocks() == (block_rows == SsorSystem::default_block_rows ? 1 : SsorSystem::parts_for(d.count(), block_rows) + 1));
    REQUIRE(A.fuses_direction(sum_block));
    const JacobiPreconditioner scaling(A.scaled_diagonal());
    std::vector<double> b_hat;
    A.forward_sweep(rhs, b_hat);
    CgSettings cg;
    cg.tolerance = 1e-12;
    cg.residual_map = &A.original_residual();
    for (const int limit : {0, 5}) {  // to the tolerance, and stopped by the iteration limit
      INFO("iteration limit " << limit);
      cg.max_iterations = limit;
      std::vector<double> fused(d.count(), 0.0), apart(d.count(), 0.0);
      const SolveReport f = conjugate_gradient(A, b_hat, fused, scaling, cg);
      const SolveReport a = conjugate_gradient(ProductsOnly(A), b_hat, apart, scaling, cg);
      CHECK(f.converged == (limit == 0));
      CHECK(f.converged == a.converged);
      CHECK(f.iterations == a.iterations);
      CHECK(f.residual == a.residual);
      CHECK(std::memcmp(fused.data(), apart.data(), fused.size() * sizeof(double)) == 0);
    }
    // The whole solve, 1 and 2 threads (the threads share the parts).
    SolverSettings settings;
    settings.tolerance = 1e-12;
    std::vector<double> x1(d.count(), 0.0), x2(d.count(), 0.0);
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const SolveReport r1 = ssor_cg(K, rhs, x1, settings, block_rows);
    omp_set_num_threads(2);
    const SolveReport r2 = ssor_cg(K, rhs, x2, settings, block_rows);
    omp_set_num_threads(threads);
    CHECK(r1.converged);
    CHECK(r1.iterations == r2.iterations);
    CHECK(std::memcmp(x1.data(), x2.data(), x1.size() * sizeof(double)) == 0);
    for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(x1[i] - truth[i]) <= 1e-7);
  }
  CHECK_FALSE(K.fuses_direction(sum_block));
}

TEST_CASE("ssor-cg's sweep_parts setting: the registry's solve cuts at most that many parts, reports them, and gives their bits") {
  const PackedLaplacian packed;
  const Domain& d = packed.d;
  const NetworkLaplacian& K = packed.K;
  std::vector<double> truth(d.count(), 0.0), rhs;
  for (std::size_t i = 0; i < d.count(); ++i) truth[i] = packed.free[i] ? 1.0 + std::sin(0.07 * static_cast<double>(i)) : 0.0;
  K.apply(truth, rhs);
  for (const std::size_t parts : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{7}}) {
    INFO(parts << " parts asked (0: automatic, one at this size)");
    SolverSettings settings;
    settings.name = "ssor-cg";
    settings.tolerance = 1e-12;
    settings.sweep_parts = parts;
    std::vector<double> by_setting(d.count(), 0.0), by_rows(d.count(), 0.0);
    const SolveReport s = solve_network(K, rhs, by_setting, settings);
    // The same cut by its rows per part, worked out here: ceil(n / parts).
    const std::size_t rows = parts == 0 ? SsorSystem::default_block_rows : (d.count() + parts - 1) / parts;
    const SolveReport r = ssor_cg(K, rhs, by_rows, settings, rows);
    CHECK(s.converged);
    CHECK(s.sweep_parts == std::max<std::size_t>(parts, 1));
    CHECK(r.sweep_parts == s.sweep_parts);
    CHECK(s.iterations == r.iterations);
    CHECK(std::memcmp(by_setting.data(), by_rows.data(), by_rows.size() * sizeof(double)) == 0);
    for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(by_setting[i] - truth[i]) <= 1e-7);
  }
  // From 2^15 rows the automatic count is two; sweep_parts = 1 keeps one.
  // A 34 x 34 x 34 simple-cubic block (39 304 rows), its x faces imposed.
  LatticeParameters p;
  const double h = 1e-4;
  p.shape = std::make_shared<Box>(Vec3::Zero(), Vec3(34 * h, 34 * h, 34 * h));
  p.spacing = h;
  p.material.resistivity = 1e-6;
  const Domain lattice = make_lattice(p);
  REQUIRE(lattice.count() >= SsorSystem::fewest_rows_cut);
  std::vector<char> free(lattice.count(), 1);
  for (Face f : {Face::xmin, Face::xmax})
    for (index_t i : face_elements(lattice, f).elements) free[i] = 0;
  const ElectricalNetwork net = build_network(lattice, terreros);
  const NetworkLaplacian L(lattice.bonds, net.conductance, free);
  std::vector<double> exact(lattice.count(), 0.0), b;
  for (std::size_t i = 0; i < lattice.count(); ++i) exact[i] = free[i] ? std::cos(0.01 * static_cast<double>(i)) : 0.0;
  L.apply(exact, b);
  for (const std::size_t parts : {std::size_t{0}, std::size_t{1}}) {
    INFO(parts << " parts asked (0: automatic)");
    SolverSettings settings;
    settings.name = "ssor-cg";
    settings.tolerance = 1e-12;
    settings.sweep_parts = parts;
    std::vector<double> x(lattice.count(), 0.0);
    const SolveReport r = solve_network(L, b, x, settings);
    CHECK(r.converged);
    CHECK(r.sweep_parts == (parts == 0 ? 2 : 1));
    double error = 0.0;
    for (std::size_t i = 0; i < lattice.count(); ++i) error = std::max(error, std::abs(x[i] - exact[i]));
    CHECK(error <= 1e-7);
  }
}

namespace {
// Whether levels never decrease along coordinate x.
bool levels_follow(const std::vector<std::int32_t>& levels, const std::vector<double>& x) {
  std::vector<std::size_t> by_x(x.size());
  std::iota(by_x.begin(), by_x.end(), std::size_t{0});
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  for (std::size_t k = 1; k < by_x.size(); ++k)
    if (levels[by_x[k]] < levels[by_x[k - 1]]) return false;
  return true;
}
}  // namespace

TEST_CASE("the field's sweep levels are slabs across the axis joining the electrodes, else the longest one") {
  const Domain d = block(12, 5, 4);  // 1.2 x 0.5 x 0.4 mm
  const Communicator& one = Communicator::self();
  CHECK(levels_follow(field_sweep_levels(d, between_faces(d, Face::zmin, Face::zmax), one), d.z));
  CHECK(levels_follow(field_sweep_levels(d, between_faces(d, Face::ymax, Face::ymin), one), d.y));
  CHECK(levels_follow(field_sweep_levels(d, between_faces(d, Face::xmin, Face::xmax), one), d.x));
  // One potential (a ground and an imposed current): the longest extent, x.
  ElectricalConditions grounded = between_faces(d, Face::zmin, Face::zmax);
  grounded.potentials.pop_back();
  const std::vector<std::int32_t> longest = field_sweep_levels(d, grounded, one);
  CHECK(levels_follow(longest, d.x));
  CHECK_FALSE(levels_follow(longest, d.z));
  // Slabs of half the smallest radius: the lattice's planes 4 levels apart.
  const std::vector<std::int32_t> z = field_sweep_levels(d, between_faces(d, Face::zmin, Face::zmax), one);
  CHECK(*std::max_element(z.begin(), z.end()) - *std::min_element(z.begin(), z.end()) >= 4 * 3 - 1);
}

TEST_CASE("ssor-cg sweeps a packing in slabs across the field: the system of the domain renumbered in that order, in fewer iterations") {
  const PackedLaplacian p(2000);  // 603 elements take 36 iterations against 37: too few to tell
  const std::size_t n = p.d.count();
  const std::vector<std::int32_t> levels = field_sweep_levels(p.d, p.bc, Communicator::self());
  SolverSettings slabs, curve;
  slabs.tolerance = curve.tolerance = 1e-12;
  slabs.sweep_levels = &levels;
  // The slabs split the couplings more evenly than the Morton curve, so
  // they are chosen.
  const SsorSetup chosen = ssor_setup(p.K, slabs);
  REQUIRE(chosen.levels == &levels);
  const SsorSystem A(p.K, chosen.relaxation, SsorSystem::default_block_rows, &levels);
  std::vector<std::int64_t> order(n);
  for (std::size_t at = 0; at < n; ++at) order[at] = static_cast<std::int64_t>(A.sweep_row(at));
  // Every coupling keeps its side in the order by (level, element): rows
  // are swept by depth, which moves only rows not coupled to each other.
  std::vector<std::size_t> position(n);
  for (std::size_t at = 0; at < n; ++at) position[order[at]] = at;
  std::size_t sides_kept = 0, couplings = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::int64_t k = p.d.bonds.offset[i]; k < p.d.bonds.offset[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(p.d.bonds.neighbor[k]);
      if (!p.free[i] || !p.free[j]) continue;
      const bool before = levels[j] < levels[i] || (levels[j] == levels[i] && j < i);
      ++couplings;
      sides_kept += before == (position[j] < position[i]);
    }
  CHECK(sides_kept == couplings);

  // The same system in element order on the domain renumbered in sweep
  // order: A^ v to round-off (each row sums its couplings in another
  // order), and the same solve.
  Domain renumbered = p.d;
  permute_elements(renumbered, order);
  const ElectricalNetwork net = build_network(renumbered, terreros);
  std::vector<char> free(n);
  for (std::size_t k = 0; k < n; ++k) free[k] = p.free[order[k]];
  const NetworkLaplacian K(renumbered.bonds, net.conductance, free);
  const SsorSystem B(K, chosen.relaxation);
  CHECK(B.chunks() == A.chunks());
  bool kept = true;  // its rows are already in sweep order
  for (std::size_t at = 0; at < n; ++at) kept &= B.sweep_row(at) == at;
  CHECK(kept);
  std::vector<double> v(n), ya, yb;
  for (std::size_t k = 0; k < n; ++k) v[k] = free[k] ? std::sin(0.37 * static_cast<double>(k)) : 0.0;
  A.apply(v, ya);
  B.apply(v, yb);
  double scale = 0.0;
  for (double y : yb) scale = std::max(scale, std::abs(y));
  for (std::size_t k = 0; k < n; ++k) CHECK(std::abs(ya[k] - yb[k]) <= 1e-13 * scale);
  std::vector<double> truth(n, 0.0), rhs, rhs_renumbered(n);
  for (std::size_t i = 0; i < n; ++i) truth[i] = p.free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
  p.K.apply(truth, rhs);
  for (std::size_t k = 0; k < n; ++k) rhs_renumbered[k] = rhs[order[k]];
  std::vector<double> xa(n, 0.0), xb(n, 0.0), xc(n, 0.0);
  const SolveReport ra = ssor_cg(A, p.K, rhs, xa, slabs);
  const SolveReport rb = ssor_cg(B, K, rhs_renumbered, xb, curve);
  CHECK(ra.converged);
  CHECK(std::abs(ra.iterations - rb.iterations) <= 1);
  for (std::size_t k = 0; k < n; ++k) CHECK(std::abs(xa[order[k]] - xb[k]) <= 1e-10);
  for (std::size_t i = 0; i < n; ++i) CHECK(std::abs(xa[i] - truth[i]) <= 1e-8);
  // ssor_cg on K builds that system from the settings' levels: the same
  // bits (its call once handed the levels to another parameter, and swept
  // along the curve).
  std::vector<double> xd(n, 0.0);
  const SolveReport rd = ssor_cg(p.K, rhs, xd, slabs);
  CHECK(rd.iterations == ra.iterations);
  CHECK(std::memcmp(xd.data(), xa.data(), n * sizeof(double)) == 0);

  // Fewer iterations than along the curve: 45 against 49 (3000 elements:
  // 49 against 55; 5000: 41 against 49).
  const SolveReport rc = ssor_cg(p.K, rhs, xc, curve);
  INFO("slabs " << ra.iterations << ", curve " << rc.iterations << " iterations");
  CHECK(ra.iterations < 0.95 * rc.iterations);
  CHECK(rc.relaxation == relaxation_for(p.K, curve));

  // Blocks of 64 rows on 1 and 2 threads: the same bits; and levels
  // spread far wider than the rows (sorted, not counted) give the same
  // order, so the same bits again.
  std::vector<std::int32_t> wide(levels);
  for (std::int32_t& l : wide) l *= 100000;
  SolverSettings wide_slabs = slabs;
  wide_slabs.sweep_levels = &wide;
  std::vector<double> x1(n, 0.0), x2(n, 0.0), x3(n, 0.0);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const SolveReport r1 = ssor_cg(p.K, rhs, x1, slabs, 64);
  omp_set_num_threads(2);
  const SolveReport r2 = ssor_cg(p.K, rhs, x2, slabs, 64);
  const SolveReport r3 = ssor_cg(p.K, rhs, x3, wide_slabs, 64);
  omp_set_num_threads(threads);
  CHECK(r1.converged);
  CHECK(r1.iterations == r2.iterations);
  CHECK(r3.iterations == r2.iterations);
  CHECK(std::memcmp(x1.data(), x2.data(), n * sizeof(double)) == 0);
  CHECK(std::memcmp(x3.data(), x2.data(), n * sizeof(double)) == 0);
  for (std::size_t i = 0; i < n; ++i) CHECK(std::abs(x1[i] - truth[i]) <= 1e-8);
}

TEST_CASE("ssor-cg's split kept between solves: made again in place, the same bits as built anew") {
  const Domain d = test::packed_cylinder(603);
  const ElectricalConditions bc = between_faces(d, Face::zmin, Face::zmax);
  const ElectricSettings fresh = with_solver("ssor-cg", 1e-10);
  SolverKept kept;
  ElectricSettings keeping = fresh;
  keeping.solver.kept = &kept;
  // Each solve kept against the same solve set up afresh: potentials and
  // currents bit for bit, and the same iterations.
  auto same_as_fresh = [&](const ElectricalNetwork& net, const ElectricalConditions& conditions) {
    const ElectricSolution a = solve_electric(d, net, conditions, keeping);
    const ElectricSolution b = solve_electric(d, net, conditions, fresh);
    REQUIRE(a.report.converged);
    CHECK(a.report.iterations == b.report.iterations);
    CHECK(std::memcmp(a.potential.data(), b.potential.data(), d.count() * sizeof(double)) == 0);
    CHECK(std::memcmp(a.current.data(), b.current.data(), d.bond_count() * sizeof(double)) == 0);
  };
  ElectricalNetwork net = build_network(d, terreros);
  same_as_fresh(net, bc);
  CHECK((kept.built == 1 && kept.reused == 0));
  // New conductances, none cut (resistivities changed by up to 30 %): the split is reused.
  for (std::size_t b = 0; b < net.conductance.size(); ++b) net.conductance[b] *= 1.0 + 0.3 * std::sin(0.7 * b);
  same_as_fresh(net, bc);
  CHECK((kept.built == 1 && kept.reused == 1));
  // A bond cut between two free elements: the couplings change, a new split.
  std::size_t cut = 0;
  const std::vector<char> free = free_elements(d, bc, solve_electric(d, net, bc, fresh));
  while (!(free[d.bonds.first[cut]] && free[d.bonds.second[cut]])) ++cut;
  const double was = net.conductance[cut];
  net.conductance[cut] = 0.0;
  same_as_fresh(net, bc);
  CHECK((kept.built == 2 && kept.reused == 1));
  // The bond conducting again: a new split too.
  net.conductance[cut] = was;
  same_as_fresh(net, bc);
  CHECK((kept.built == 3 && kept.reused == 1));
  // Other electrodes (another set of free elements): a new split again.
  same_as_fresh(net, between_faces(d, Face::xmin, Face::xmax));
  CHECK((kept.built == 4 && kept.reused == 1));
  // A system not built for it declines.
  const NetworkLaplacian K(d.bonds, net.conductance, free);
  SsorSystem once(K, 1.3);
  CHECK_FALSE(once.refill(K, 1.3));
}

TEST_CASE("deflated-ssor-cg: the direct solution in fewer iterations, the same bits for any thread count") {
  const ShareEveryLoop share;
  const PackedLaplacian p(2000);
  const auto lu = solve_electric(p.d, p.net, p.bc, with_solver("lu"));
  const auto ssor = solve_electric(p.d, p.net, p.bc, with_solver("ssor-cg"));
  // On cubes of the domain (solve_electric's), and on aggregates grown
  // from the graph (no coordinates): the answer of lu, in fewer iterations.
  ElectricSettings on_cubes = with_solver("deflated-ssor-cg");
  on_cubes.solver.aggregate_rows = 32;
  const auto cubes = solve_electric(p.d, p.net, p.bc, on_cubes);
  CHECK(cubes.report.solver == "deflated-ssor-cg");
  CHECK(cubes.report.aggregates > 20);
  CHECK(cubes.report.residual <= 1e-12);
  check_against_lu(p.d, cubes, lu);
  CHECK(cubes.kirchhoff_residual < 1e-9);
  INFO("iterations: ssor-cg " << ssor.report.iterations << ", deflated on cubes " << cubes.report.iterations);
  CHECK(cubes.report.iterations < 0.8 * ssor.report.iterations);

  std::vector<double> rhs;
  const std::vector<double> truth = [&] {
    std::vector<double> t(p.d.count(), 0.0);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = p.free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
    return t;
  }();
  p.K.apply(truth, rhs);
  SolverSettings settings;
  settings.name = "deflated-ssor-cg";
  settings.tolerance = 1e-13;
  settings.aggregate_rows = 32;
  std::vector<double> grown(p.d.count(), 0.0);
  const SolveReport from_graph = solve_network(p.K, rhs, grown, settings);
  CHECK(from_graph.converged);
  CHECK(from_graph.aggregates > 20);
  for (std::size_t i = 0; i < p.d.count(); ++i) CHECK(std::abs(grown[i] - truth[i]) <= 1e-8);

  // A solution near a large constant, which the coarse solve takes almost
  // whole (temperatures near 293 K in an implicit heat step): from zero
  // and from the constant, back to the tolerance. (Solved on b itself, the
  // projection's round-off, of b's order, stalled the CG at 1e-6.)
  for (const double start : {0.0, 1000.0}) {
    std::vector<double> near(p.d.count(), 0.0), b_near, x_near(p.d.count(), 0.0);
    for (std::size_t i = 0; i < near.size(); ++i)
      if (p.free[i]) near[i] = 1000.0 + 1e-3 * std::cos(0.11 * static_cast<double>(i)), x_near[i] = start;
    p.K.apply(near, b_near);
    settings.tolerance = 1e-12;
    const SolveReport r = solve_network(p.K, b_near, x_near, settings);
    INFO("start " << start << ": " << r.iterations << " iterations, residual " << r.residual);
    CHECK(r.converged);
    CHECK(r.residual <= 1e-12);
    // the variation about the constant, 1e-3, to 1e-4 (seen: 1.1e-9)
    for (std::size_t i = 0; i < p.d.count(); ++i) CHECK(std::abs(x_near[i] - near[i]) <= 1e-7);
  }
  settings.tolerance = 1e-13;

  // The deflated operator against its definition, blocks of 64 rows:
  // A^ v = (D~ + L)^-1 P K (D~ + U)^-1 v, P = I - K Z E^-1 Z^T, here with
  // E^-1 Z^T taken from the aggregates' own sums; and the same bits on 1
  // and 2 threads for the manufactured solution, back to 1e-8.
  const std::vector<std::int32_t> cells = coarse_cells(p.d, 32);
  SsorSystem A(p.K, 1.3, 64);
  A.deflate(p.K, 32, &cells);
  REQUIRE(A.deflation());
  std::vector<double> v(p.d.count()), y, t, kt, kz, reference;
  for (std::size_t at = 0; at < v.size(); ++at)
    v[at] = p.free[A.sweep_row(at)] ? std::sin(0.37 * static_cast<double>(at)) : 0.0;
  A.apply(v, y);
  A.backward_sweep(v, t);
  p.K.apply(t, kt);
  // P K t: K t less K Z c, c the coarse solution E c = Z^T K t, which makes Z^T P K t = 0.
  std::vector<double> swept_kt(v.size()), coarse, kzc(v.size());
  for (std::size_t at = 0; at < v.size(); ++at) swept_kt[at] = kt[A.sweep_row(at)];
  A.deflation()->coarse_of(swept_kt.data(), coarse);
  A.deflation()->product(coarse, kzc.data());
  std::vector<double> pkt(v.size());
  for (std::size_t at = 0; at < v.size(); ++at) pkt[A.sweep_row(at)] = swept_kt[at] - kzc[at];
  std::map<std::int32_t, double> per_cell;  // Z^T P K t, cell by cell: zero to round-off
  double size = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (p.free[i]) per_cell[cells[i]] += pkt[i], size = std::max(size, std::abs(kt[i]));
  for (const auto& [cell, sum] : per_cell) CHECK(std::abs(sum) <= 1e-11 * size);
  A.forward_sweep(pkt, reference);
  double scale = 0;
  for (double r : reference) scale = std::max(scale, std::abs(r));
  for (std::size_t at = 0; at < v.size(); ++at) CHECK(std::abs(y[at] - reference[at]) <= 1e-11 * scale);

  std::vector<double> x1(p.d.count(), 0.0), x2(p.d.count(), 0.0);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const SolveReport r1 = ssor_cg(A, p.K, rhs, x1, settings);
  omp_set_num_threads(2);
  const SolveReport r2 = ssor_cg(A, p.K, rhs, x2, settings);
  omp_set_num_threads(threads);
  CHECK(r1.converged);
  CHECK(r1.iterations == r2.iterations);
  CHECK(std::memcmp(x1.data(), x2.data(), x1.size() * sizeof(double)) == 0);
  for (std::size_t i = 0; i < p.d.count(); ++i) CHECK(std::abs(x1[i] - truth[i]) <= 1e-8);
}

TEST_CASE("coarse cells: a lattice's planes on the cubes' faces, the same cubes in any numbering") {
  // Cubes of edge 2 r_mean rows^(1/3): 8 rows on a simple-cubic lattice of
  // spacing s = 2 r make cubes of edge 2 s, whose faces run through every
  // other plane of centres. Each cube then holds 2 x 2 x 2 elements.
  const Domain block = test::cubic_block(8, 6, 4);
  std::map<std::int32_t, int> held;
  for (std::int32_t c : coarse_cells(block, 8)) ++held[c];
  CHECK(held.size() == 4u * 3u * 2u);
  for (const auto& [cell, count] : held) CHECK(count == 8);

  // A packing renumbered at random: the same elements share a cube (the
  // mean radius is summed exactly, so no order moves a face by a bit).
  Domain d = test::packed_cylinder(2000);
  std::vector<std::int64_t> order(d.count());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
  Domain shuffled = d;
  permute_elements(shuffled, order);
  for (const std::size_t rows : {8u, 32u, 256u}) {
    INFO(rows << " rows per cube");
    const std::vector<std::int32_t> cells = coarse_cells(d, rows), moved = coarse_cells(shuffled, rows);
    std::map<std::int32_t, std::int32_t> as;  // a cube of d's as numbered in the shuffled domain
    bool same = true;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const auto [at, made] = as.try_emplace(cells[static_cast<std::size_t>(order[k])], moved[k]);
      same = same && at->second == moved[k];
    }
    CHECK(same);
    CHECK(as.size() == std::set<std::int32_t>(moved.begin(), moved.end()).size());
  }
}

TEST_CASE("ssor-cg keeps a lattice in its curve order: slabs orient every coupling alike, so SSOR is the same") {
  // Along the Morton curve as in slabs, every bond of a simple-cubic
  // lattice runs from its lower to its higher coordinate: L and U hold the
  // same couplings, so M is the same matrix, the split's imbalance is the
  // same bits and the slabs are not taken.
  const Domain d = block(8, 7, 16);
  const ElectricalNetwork net = build_network(d, terreros);
  const ElectricalConditions bc = between_faces(d, Face::zmin, Face::zmax);
  const std::vector<char> free = free_elements(d, bc, solve_electric(d, net, bc, with_solver("lu")));
  const NetworkLaplacian K(d.bonds, net.conductance, free);
  const std::vector<std::int32_t> levels = field_sweep_levels(d, bc, Communicator::self());
  SolverSettings slabs;
  slabs.tolerance = 1e-12;
  slabs.sweep_levels = &levels;
  const SsorSetup chosen = ssor_setup(K, slabs);
  CHECK(chosen.levels == nullptr);
  const SsorSystem curve(K, chosen.relaxation);
  const SsorSystem forced(K, chosen.relaxation, SsorSystem::default_block_rows, &levels);
  std::vector<double> truth(d.count(), 0.0), rhs, x_curve(d.count(), 0.0), x_forced(d.count(), 0.0);
  for (std::size_t i = 0; i < d.count(); ++i) truth[i] = free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
  K.apply(truth, rhs);
  const SolveReport a = ssor_cg(curve, K, rhs, x_curve, slabs), b = ssor_cg(forced, K, rhs, x_forced, slabs);
  CHECK(a.converged);
  CHECK(a.iterations == b.iterations);
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(x_curve[i] - x_forced[i]) <= 1e-10);
}

TEST_CASE("SSOR's automatic relaxation factor is near the best one, on a shifted lattice and on random conductances") {
  // The 95 511-element simple-cubic lattice of the paper's cylinder, faces
  // zmin and zmax imposed. The rule before the shift and imbalance terms
  // (2 / (1 + 8 n^(-1/3)) = 1.70 here) takes 19 iterations against the
  // best 13 with the shift, and 205 against 160 with the random conductances.
  LatticeParameters p;
  p.shape = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  p.spacing = 5e-3 / 93;
  p.material.resistivity = 0.73e-6;
  const Domain d = make_lattice(p);
  const std::size_t n = d.count();
  std::vector<char> free(n, 1);
  for (Face f : {Face::zmin, Face::zmax})
    for (index_t i : face_elements(d, f).elements) free[i] = 0;
  std::vector<double> truth(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) truth[i] = free[i] ? 1.0 + std::cos(0.11 * static_cast<double>(i)) : 0.0;
  // Iterations to 1e-10 at each omega of 1.0, 1.1 ... 1.9 and at the
  // automatic one (0): within 5 % (and one iteration) of the best.
  auto check_near_best = [&](const NetworkLaplacian& K) {
    std::vector<double> rhs;
    K.apply(truth, rhs);
    auto iterations = [&](double omega) {
      SolverSettings s;
      s.tolerance = 1e-10;
      s.relaxation = omega;
      std::vector<double> x(n, 0.0);
      const SolveReport r = ssor_cg(K, rhs, x, s);
      CHECK(r.converged);
      CHECK(r.relaxation == (omega > 0 ? omega : relaxation_for(K, SolverSettings{})));  // the omega it used
      return r.iterations;
    };
    int best = std::numeric_limits<int>::max();
    for (int k = 0; k <= 9; ++k) best = std::min(best, iterations(1.0 + 0.1 * k));
    const int automatic = iterations(0.0);
    INFO("automatic omega " << relaxation_for(K, SolverSettings{}) << ": " << automatic << " iterations, best " << best);
    CHECK(automatic <= 1.05 * best + 1);
  };
  ElectricalNetwork net = build_network(d, terreros);
  {  // A diagonal shift of a tenth of each diagonal (an implicit heat step's C / dt).
    const NetworkLaplacian plain(d.bonds, net.conductance, free);
    std::vector<double> shift(n);
    for (std::size_t i = 0; i < n; ++i) shift[i] = 0.1 * plain.diagonal()[i];
    check_near_best(NetworkLaplacian(d.bonds, net.conductance, free, shift));
  }
  {  // Conductances spread over two decades (log-uniform), a fixed seed.
    std::mt19937 random(7);
    std::uniform_real_distribution<double> exponent(0.0, std::log(100.0));
    for (double& c : net.conductance) c *= std::exp(exponent(random));
    check_near_best(NetworkLaplacian(d.bonds, net.conductance, free));
  }
}

TEST_CASE("a solver set up once solves again as a fresh one would, bit for bit") {
  // solve_electric's Kirchhoff refinement rounds re-solve on the same K at a
  // tighter tolerance, reusing what the solver set up (Jacobi's diagonal,
  // the SSOR split, the multigrid hierarchy): the second solve must be the
  // one a solver set up afresh gives from the same start.
  const Domain d = test::packed_cylinder(603);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const auto lu = solve_electric(d, net, bc, with_solver("lu"));
  const std::vector<char> free = free_elements(d, bc, lu);
  const NetworkLaplacian K(d.bonds, net.conductance, free);
  std::vector<double> rhs(d.count(), 0.0);
  for (std::size_t i = 0; i < d.count(); ++i) rhs[i] = free[i] ? std::cos(0.23 * static_cast<double>(i)) : 0.0;
  for (const char* name : {"cg", "ssor-cg", "amg-cg"}) {
    INFO(name);
    SolverSettings loose, tight;
    loose.name = tight.name = name;
    loose.tolerance = 1e-4;
    tight.tolerance = 1e-12;
    NetworkSolver kept(K, name);
    std::vector<double> x(d.count(), 0.0);
    const SolveReport first = kept.solve(rhs, x, loose);
    REQUIRE(first.converged);
    std::vector<double> fresh_x = x;
    const SolveReport again = kept.solve(rhs, x, tight);
    const SolveReport fresh = solve_network(K, rhs, fresh_x, tight);
    CHECK(again.converged);
    CHECK(again.residual <= 1e-12);
    CHECK(again.iterations == fresh.iterations);
    CHECK(std::memcmp(x.data(), fresh_x.data(), x.size() * sizeof(double)) == 0);
  }
  NetworkSolver cg(K, "cg");
  SolverSettings other;
  other.name = "ssor-cg";
  std::vector<double> x(d.count(), 0.0);
  CHECK_THROWS(cg.solve(rhs, x, other));
  CHECK_THROWS_WITH(NetworkSolver(K, "jacobi"), Catch::Contains("unknown solver 'jacobi'"));
}

TEST_CASE("an iterative solve reports b - K x of the x it returns: a far warm start restarts, a tolerance past round-off stops at its floor") {
  // The CGs stop on a residual updated by recurrence. From potentials 10^6
  // times the answer's it drifts from b - K x, and met 1e-12 where b - K x
  // was 3.5e-7 before this check (electric/residual_check.h); NetworkSolver
  // recomputes b - K x and starts again from x. The residuals are checked against Eigen's
  // product with the assembled K, an independent sum: the two differ only
  // by round-off, which the floor bounds.
  const PackedLaplacian packed;
  const Domain& d = packed.d;
  const std::vector<char>& free = packed.free;
  const NetworkLaplacian& K = packed.K;
  std::vector<double> rhs(d.count(), 0.0);
  for (std::size_t i = 0; i < d.count(); ++i) rhs[i] = free[i] ? std::cos(0.23 * static_cast<double>(i)) : 0.0;
  std::vector<std::int64_t> compact;
  const Eigen::SparseMatrix<double> A = K.assemble(compact);
  auto eigen_residual = [&](const std::vector<double>& x) {
    Eigen::VectorXd b(A.rows()), u(A.rows());
    for (std::size_t i = 0; i < compact.size(); ++i)
      if (compact[i] >= 0) b[compact[i]] = rhs[i], u[compact[i]] = x[i];
    return (b - A * u).norm() / b.norm();
  };
  for (const char* name : {"cg", "ssor-cg", "amg-cg"}) {
    INFO(name);
    SolverSettings s;
    s.name = name;
    s.tolerance = 1e-12;
    // From zero the recurrence holds: no restart, and the residual is b - K x.
    std::vector<double> x(d.count(), 0.0);
    SolveReport r = solve_network(K, rhs, x, s);
    CHECK(r.converged);
    CHECK(r.restarts == 0);
    CHECK(r.residual <= 1e-12);
    CHECK(r.residual_floor > 0.0);
    CHECK(r.residual_floor < 1e-13);
    CHECK(std::abs(eigen_residual(x) - r.residual) <= r.residual_floor);
    // From 10^6 times the answer's scale: restarted, and b - K x meets 1e-12.
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> uniform(-1e6, 1e6);
    for (std::size_t i = 0; i < d.count(); ++i) x[i] = free[i] ? uniform(random) : 0.0;
    r = solve_network(K, rhs, x, s);
    CHECK(r.converged);
    CHECK(r.restarts >= 1);
    CHECK(r.residual <= 1e-12);
    CHECK(eigen_residual(x) <= 1e-12);
    // A tolerance no double can meet: converged at round-off's floor, which
    // is reported, and the residual is the real one, not the recurrence's
    // (1e-19 and below before this check).
    s.tolerance = 1e-20;
    std::fill(x.begin(), x.end(), 0.0);
    r = solve_network(K, rhs, x, s);
    CHECK(r.converged);
    CHECK(r.residual > 1e-20);
    CHECK(r.residual <= r.residual_floor);
    CHECK(r.residual_floor < 1e-13);
    CHECK(std::abs(eigen_residual(x) - r.residual) <= r.residual_floor);
  }
}

TEST_CASE("floating components are detected, dropped by default or refused") {
  // Two blocks side by side with a gap: only the first touches the electrodes.
  LatticeParameters p;
  p.spacing = 1e-4;
  p.material.resistivity = 1e-6;
  auto left = std::make_shared<Box>(Vec3(0, 0, 0), Vec3(4e-4, 4e-4, 8e-4));
  auto right = std::make_shared<Box>(Vec3(6e-4, 0, 2e-4), Vec3(10e-4, 4e-4, 6e-4));
  p.shape = std::make_shared<Union>(std::vector<ShapePtr>{left, right});
  const Domain d = make_lattice(p);
  CHECK(connected_components(d.bonds, d.count()).count == 2);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const auto r = solve_electric(d, net, bc, with_solver("cg"));
  CHECK(r.floating_components == 1);
  CHECK(r.floating_elements == 4 * 4 * 4);
  CHECK(std::isnan(r.potential[r.floating_ids[0]]));
  CHECK_THAT(r.resistance, WithinRel(7 * 1e-6 / (1e-4 * 16), 1e-9));
  ElectricSettings strict = with_solver("cg");
  strict.floating = FloatingPolicy::error;
  CHECK_THROWS_WITH(solve_electric(d, net, bc, strict), Catch::Contains("1 connected component(s) with 64 element(s)"));
}

TEST_CASE("bad electrical input is refused with a message") {
  const Domain d = block(3, 3, 3);
  const ElectricalNetwork net = build_network(d, terreros);
  ElectricalConditions none;
  CHECK_THROWS_WITH(solve_electric(d, net, none, with_solver("cg")), Catch::Contains("no imposed potential"));
  auto clash = between_faces(d, Face::zmin, Face::zmax);
  clash.potentials.push_back({"c", face_elements(d, Face::xmin).elements, 0.5});
  CHECK_THROWS_WITH(solve_electric(d, net, clash, with_solver("cg")), Catch::Contains("two imposed potentials"));
  CHECK_THROWS_WITH(solve_electric(d, net, between_faces(d, Face::zmin, Face::zmax), with_solver("qr")),
                    Catch::Contains("unknown solver 'qr'"));
  ElectricSettings short_cg = with_solver("cg");
  short_cg.solver.max_iterations = 1;
  const Domain big = block(6, 6, 6);
  const ElectricalNetwork big_net = build_network(big, terreros);
  CHECK_THROWS_WITH(solve_electric(big, big_net, between_faces(big, Face::zmin, Face::zmax), short_cg),
                    Catch::Contains("no convergence in 1 iterations"));
  Domain no_rho = d;
  no_rho.materials[0].resistivity = Material::unset;
  CHECK_THROWS_WITH(build_network(no_rho, terreros), Catch::Contains("has no resistivity"));
}

namespace {
using test::packed_cylinder;

double resistance(const Domain& d, const ElectricalConditions& bc, const char* solver = "cg") {
  return solve_electric(d, build_network(d, terreros), bc, with_solver(solver, 1e-13)).resistance;
}
}  // namespace

TEST_CASE("two spheres: one resistor rho l / S with S = alpha(1) r^2 = 4 r^2") {
  Domain d;
  d.materials.resize(1);
  d.materials[0].resistivity = 3e-6;
  const double r = 1e-4;
  d.add_element(Vec3(0, 0, 0), r, 0);
  d.add_element(Vec3(2 * r, 0, 0), r, 0);
  d.container_bounds = {Vec3(-r, -r, -r), Vec3(3 * r, r, r)};
  detect_bonds(d);
  REQUIRE(d.bond_count() == 1);
  ElectricalConditions bc;
  bc.potentials.push_back({"a", {0}, 1.0});
  bc.potentials.push_back({"b", {1}, 0.0});
  CHECK_THAT(resistance(d, bc), WithinRel(3e-6 * 2 * r / (4 * r * r), 1e-14));
}

TEST_CASE("on a random packing: CG matches cholesky and lu, Kirchhoff holds, R is invariant and scales") {
  const Domain d = packed_cylinder(500);
  const auto bc = between_faces(d, Face::zmin, Face::zmax);
  const ElectricalNetwork net = build_network(d, terreros);
  const auto cg = solve_electric(d, net, bc, with_solver("cg", 1e-13));
  CHECK(cg.kirchhoff_residual < 1e-9);
  for (const char* solver : {"cholesky", "lu"}) {
    INFO(solver);
    const auto direct = solve_electric(d, net, bc, with_solver(solver));
    double worst = 0;
    for (std::size_t i = 0; i < d.count(); ++i)
      if (std::isfinite(cg.potential[i])) worst = std::max(worst, std::abs(cg.potential[i] - direct.potential[i]));
    CHECK(worst < 1e-8);  // relative to the 1 V applied
    CHECK(direct.kirchhoff_residual < 1e-9);
  }

  SECTION("renumbering the elements changes nothing") {
    Domain e = d;
    std::vector<std::int64_t> order(e.count());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::int64_t>((k * 7919) % order.size());
    permute_elements(e, order);
    CHECK_THAT(resistance(e, between_faces(e, Face::zmin, Face::zmax)), WithinRel(cg.resistance, 1e-10));
  }
  SECTION("rotating the domain changes nothing (same electrode elements)") {
    Domain e = d;
    const Eigen::Matrix3d rotation =
        (Eigen::AngleAxisd(0.7, Vec3::UnitX()) * Eigen::AngleAxisd(-1.3, Vec3(1, 2, 3).normalized())).toRotationMatrix();
    for (std::size_t i = 0; i < e.count(); ++i) {
      const Vec3 p = rotation * e.position(i);
      e.x[i] = p.x(), e.y[i] = p.y(), e.z[i] = p.z();
    }
    for (std::size_t b = 0; b < e.bond_count(); ++b)
      e.bonds.length[b] = (e.position(e.bonds.first[b]) - e.position(e.bonds.second[b])).norm();
    CHECK_THAT(resistance(e, bc), WithinRel(cg.resistance, 1e-10));
  }
  SECTION("R scales as rho_e and as 1 / size") {
    Domain e = d;
    e.materials[0].resistivity *= 7.0;
    CHECK_THAT(resistance(e, bc), WithinRel(7.0 * cg.resistance, 1e-10));
    Domain big = d;
    for (std::size_t i = 0; i < big.count(); ++i) {
      big.x[i] *= 1000, big.y[i] *= 1000, big.z[i] *= 1000, big.radius[i] *= 1000;
    }
    for (double& l : big.bonds.length) l *= 1000;
    CHECK_THAT(resistance(big, bc), WithinRel(cg.resistance / 1000, 1e-10));
  }
  SECTION("imposing the electrode's per-element currents reproduces the potentials") {
    // The potential run tells how much current each top element injects;
    // imposing those currents (one condition per element) with the bottom
    // grounded must give back 1 V on every top element.
    ElectricalConditions by_current;
    by_current.potentials.push_back(bc.potentials[1]);
    for (index_t i : bc.potentials[0].elements) {
      double out = 0;
      for (std::int64_t k = d.bonds.offset[i]; k < d.bonds.offset[i + 1]; ++k) {
        const index_t b = d.bonds.bond[k];
        out += d.bonds.first[b] == i ? cg.current[b] : -cg.current[b];
      }
      // (std::string("e").append: gcc 12 warns -Wrestrict, falsely, on "e" + std::string)
      by_current.currents.push_back({std::string("e").append(std::to_string(i)), {i}, out});
    }
    const auto r = solve_electric(d, net, by_current, with_solver("cg", 1e-13));
    for (std::size_t k = 0; k < bc.potentials[0].elements.size(); ++k) {
      const index_t i = bc.potentials[0].elements[k];
      // Top elements bonded only among themselves carry no current, and
      // without their imposed potential they float: NaN, by design.
      if (std::isnan(r.potential[i])) CHECK(std::abs(by_current.currents[k].value) < 1e-15);
      else CHECK(std::abs(r.potential[i] - 1.0) < 1e-8);
    }
    CHECK_THAT(-r.electrode_current[0], WithinRel(cg.electrode_current[0], 1e-9));
  }
}

#pragma once
// Solvers for K u = rhs on the free elements, chosen by name (one row each
// in the registry of solvers.cpp):
//   "cg"        matrix-free Jacobi-preconditioned CG on the bond graph
//   "amg-cg"    the same CG preconditioned by one algebraic-multigrid V-cycle
//               (hypre BoomerAMG on the assembled K): far fewer iterations,
//               a setup to pay; pays off on one thread from ~10^5 elements
//   "ssor-cg"   the same CG preconditioned by SSOR through Eisenstat's trick
//               (ssor_cg.h): 3.3 to 4.8 times fewer iterations than "cg",
//               each about one product with K, a setup of two passes over
//               the bonds; the default (default_solver, below)
//   "deflated-ssor-cg"  ssor-cg with the smoothest errors deflated by a
//               coarse solve on aggregates of rows (deflation.h): fewer
//               iterations the larger the network; one rank
//   "cholesky"  Eigen SimplicialLLT on the assembled K
//   "ldlt"      Eigen SimplicialLDLT
//   "lu"        Eigen SparseLU
//   "eigen-cg"  Eigen ConjugateGradient (diagonal preconditioner) on the assembled K
// The last four assemble K from the same graph, for checking and for the
// timing comparison of the paper's Table 1.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "electric/conjugate_gradient.h"
#include "electric/network_laplacian.h"

namespace ohm {

// The solver a scene or a SolverSettings uses unless told: "ssor-cg", the
// fastest on one thread at every size measured (5000 to 10^6 elements;
// benchmarks/README.md, Table 1) and on two ranks, its iterates the same
// bits for any thread count. "cg" gives the one-rank bits on any number of
// ranks as well; ssor-cg's blocks follow the ranks, so there it agrees with
// one rank to the tolerance.
inline constexpr const char* default_solver = "ssor-cg";

class SsorSystem;
// Set-up kept by a caller between its solves of networks on one graph whose
// conductances change (a scene's re-solves in its time loop): ssor-cg's
// split, made again in place (SsorSystem::refill, the same bits as a new
// one) wherever only the values changed, else built anew; on one rank (on
// several it is built anew at every solve, as without). What it costs: the
// split's memory held between solves, 4 bytes more per stored coupling.
struct SolverKept {
  SolverKept();
  ~SolverKept();
  std::unique_ptr<SsorSystem> ssor;
  int built = 0, reused = 0;  // splits built, and made again in place
};

struct SolverSettings {
  std::string name = default_solver;
  double tolerance = 1e-10;  // relative residual, iterative solvers
  int max_iterations = 0;    // 0: solver default
  double relaxation = 0.0;   // omega of "ssor-cg", in (0, 2); 0: automatic, read from K (ssor_cg.h)
  // "deflated-ssor-cg": rows per aggregate, 0: Deflation::rows_for; and
  // the cells that make the aggregates, one per element of K's graph
  // (coarse_cells, deflation.h), or null: aggregates grown from the graph.
  std::size_t aggregate_rows = 0;
  const std::vector<std::int32_t>* coarse_cells = nullptr;
  // "ssor-cg": the order of its sweeps, one level per element of K's graph
  // (sweep_order.h); each block's rows are swept by increasing level, ties
  // in element order. Null: in element order.
  const std::vector<std::int32_t>* sweep_levels = nullptr;
  // "ssor-cg" and "deflated-ssor-cg": how many parts each rank's sweeps are
  // cut into (at most; their separator apart), so that threads share them
  // (ssor_cg.h); 0: chosen from the rank's rows (SsorSystem::parts_for).
  // One part suits a rank of one thread: parts cost iterations.
  std::size_t sweep_parts = 0;
  // The ranks that share the solve (the operator is built over them); null:
  // this process alone. "cg", "ssor-cg" and "amg-cg" run on several ranks.
  const Communicator* communicator = nullptr;
  const Communicator& ranks() const { return communicator ? *communicator : Communicator::self(); }
  // Set-up kept between solves (above), or null: each solve sets up its own.
  SolverKept* kept = nullptr;
};

// x: warm start on entry (iterative solvers), solution on exit; entries of
// elements that are not free are left at zero. rhs and x are whole vectors
// (every element) on every rank; a distributed K solves on each rank's slice
// and gathers the solution, so every rank ends with all of x. Throws InputError for an
// unknown solver name (listing the known ones). After every solver
// report.residual is b - K x recomputed from x, with its round-off floor;
// a cg, ssor-cg or amg-cg solve whose own (recurrence) residual met the
// tolerance while b - K x did not starts again from x
// (electric/residual_check.h).
SolveReport solve_network(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                          const SolverSettings& settings);

// What a solver sets up on K before its iterations (Jacobi's inverse
// diagonal, the multigrid hierarchy, the SSOR split), built by the first
// solve on K and kept for the next ones on the same K: solve_electric's
// Kirchhoff refinement rounds re-solve at a tighter tolerance, in the
// coupled loop about once per solve, and pay for the set-up only once.
class NetworkSolver {
 public:
  NetworkSolver(const NetworkLaplacian& K, std::string name);  // throws for an unknown name
  ~NetworkSolver();
  NetworkSolver(const NetworkSolver&) = delete;
  NetworkSolver& operator=(const NetworkSolver&) = delete;
  // As solve_network; settings.name must be this solver's.
  SolveReport solve(const std::vector<double>& rhs, std::vector<double>& x, const SolverSettings& settings);
  const std::string& name() const { return name_; }
  struct Prepared;  // solvers.cpp

 private:
  const NetworkLaplacian& K_;
  std::string name_;
  std::unique_ptr<Prepared> prepared_;
};

// An iterative solve on this rank's rows: with one rank on rhs and x
// themselves, on several on this rank's slices of them, with the CG
// settings bound to K's ranks, and x's slices gathered to every rank after
// (on a rank's share of the domain: rhs and x one entry per element of the
// share, and after the solve the ghosts of x from their owners).
// `solve` gets (rhs, x, CG settings) and returns its report.
using RowSolve = std::function<SolveReport(const std::vector<double>&, std::vector<double>&, const CgSettings&)>;
SolveReport solve_on_this_rank(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                               const SolverSettings& settings, const RowSolve& solve);

// Throws InputError unless solver `name` can run on these ranks ("cg",
// "ssor-cg" and "amg-cg" run on several; the others assemble K on one).
void check_runs_on(const std::string& name, const Communicator& ranks);
// Iterative solvers stop at a tolerance (and can be tightened); direct ones do not.
bool is_iterative(const std::string& name);
// Whether the solver sweeps rows in the order of SolverSettings::sweep_levels ("ssor-cg").
bool uses_sweep_levels(const std::string& name);
// Whether the solver deflates on SolverSettings::coarse_cells ("deflated-ssor-cg").
bool uses_coarse_cells(const std::string& name);

// Throws InputError naming the known solvers if `name` is not one of them.
void check_solver_name(const std::string& name);

}  // namespace ohm

#include "electric/solvers.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "core/error.h"
#include "electric/amg_preconditioner.h"
#include "electric/residual_check.h"
#include "electric/ssor_cg.h"

namespace ohm {

SolverKept::SolverKept() = default;
SolverKept::~SolverKept() = default;

// What the solvers set up on K, kept between the solves of one NetworkSolver.
struct NetworkSolver::Prepared {
  std::optional<JacobiPreconditioner> jacobi;
  std::unique_ptr<AmgPreconditioner> amg;
  std::unique_ptr<SsorSystem> own_ssor;
  SsorSystem* ssor = nullptr;  // own_ssor's, or the caller's kept one
  double requested_relaxation = 0.0;  // the setting ssor was built for (0: automatic)
  const std::vector<std::int32_t>* requested_levels = nullptr;  // and its sweep levels
  std::size_t requested_parts = 0;                               // and parts (0: automatic)
};

namespace {
using Clock = std::chrono::steady_clock;
using Prepared = NetworkSolver::Prepared;

JacobiPreconditioner jacobi(const NetworkLaplacian& K) {
  std::vector<double> inverse_diagonal(K.size(), 0.0);
  for (std::size_t r = 0; r < K.size(); ++r)
    if (K.free()[K.row_element(r)] && K.diagonal()[r] > 0) inverse_diagonal[r] = 1.0 / K.diagonal()[r];
  return JacobiPreconditioner(std::move(inverse_diagonal));
}

// Our CG with preconditioner M on K.
SolveReport our_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                   const Preconditioner& M, const SolverSettings& s) {
  return solve_on_this_rank(K, rhs, x, s, [&](const std::vector<double>& b, std::vector<double>& y, const CgSettings& cg) {
    return conjugate_gradient(K, b, y, M, cg);
  });
}

SolveReport matrix_free_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                           const SolverSettings& s, Prepared& p) {
  if (!p.jacobi) p.jacobi.emplace(jacobi(K));
  return our_cg(K, rhs, x, *p.jacobi, s);
}

SolveReport multigrid_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                         const SolverSettings& s, Prepared& p) {
  const bool first = !p.amg;
  if (first) p.amg = std::make_unique<AmgPreconditioner>(K);
  SolveReport report = our_cg(K, rhs, x, *p.amg, s);
  report.solver = "amg-cg";
  report.setup_seconds = first ? p.amg->setup_seconds() : 0.0;
  report.seconds += report.setup_seconds;
  return report;
}

// ssor-cg, deflated by aggregates of `aggregate_rows` rows (0: not).
SolveReport ssor_family(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                        const SolverSettings& s, Prepared& p, std::size_t aggregate_rows) {
  const auto start = Clock::now();
  // K is this solver's for good, so the automatic omega (a pass over K) is
  // read once, with the split; a new setting builds the split again.
  if (!p.ssor || p.requested_relaxation != s.relaxation || p.requested_levels != s.sweep_levels ||
      p.requested_parts != s.sweep_parts || p.ssor->deflation_rows() != aggregate_rows) {
    const SsorSetup chosen = ssor_setup(K, s);
    const std::size_t rows = SsorSystem::rows_per_part(K.size(), s.sweep_parts);
    if (s.kept && !K.halo()) {  // the caller's, made again in place where only the values changed
      std::unique_ptr<SsorSystem>& kept = s.kept->ssor;
      if (kept && kept->refill(K, chosen.relaxation, rows, chosen.levels, chosen.cut_levels)) {
        ++s.kept->reused;
      } else {
        kept.reset();  // its memory back before the new one takes its own
        kept = std::make_unique<SsorSystem>(K, chosen.relaxation, rows, chosen.levels, SsorSystem::Sweeps::wide,
                                            SsorSystem::Reuse::refillable, chosen.cut_levels);
        ++s.kept->built;
      }
      p.ssor = kept.get();
    } else {
      p.own_ssor = std::make_unique<SsorSystem>(K, chosen.relaxation, rows, chosen.levels, SsorSystem::Sweeps::wide,
                                                SsorSystem::Reuse::once, chosen.cut_levels);
      p.ssor = p.own_ssor.get();
    }
    // (a refilled split was deflated again if it had been, with its own rows)
    if (p.ssor->deflation_rows() != aggregate_rows) p.ssor->deflate(K, aggregate_rows, s.coarse_cells);
    p.requested_relaxation = s.relaxation;
    p.requested_levels = s.sweep_levels;
    p.requested_parts = s.sweep_parts;
  }
  const double setup = std::chrono::duration<double>(Clock::now() - start).count();
  SolveReport report = ssor_cg(*p.ssor, K, rhs, x, s);
  report.setup_seconds += setup;
  report.seconds += setup;
  return report;
}

SolveReport ssor_preconditioned_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                                   const SolverSettings& s, Prepared& p) {
  return ssor_family(K, rhs, x, s, p, 0);
}

SolveReport deflated_ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                             const SolverSettings& s, Prepared& p) {
  return ssor_family(K, rhs, x, s, p, Deflation::rows_for(K.size(), s.aggregate_rows));
}

// Assemble, solve with an Eigen solver and scatter back.
template <class EigenSolver>
SolveReport with_eigen(const char* name, const NetworkLaplacian& K, const std::vector<double>& rhs,
                       std::vector<double>& x, EigenSolver& solver) {
  const auto start = Clock::now();
  SolveReport report;
  report.solver = name;
  std::vector<std::int64_t> compact;
  const Eigen::SparseMatrix<double> A = K.assemble(compact);
  Eigen::VectorXd b(A.rows());
  for (std::size_t i = 0; i < compact.size(); ++i)
    if (compact[i] >= 0) b[compact[i]] = rhs[i];
  solver.compute(A);
  Eigen::VectorXd u;
  if (solver.info() == Eigen::Success) u = solver.solve(b);
  if (solver.info() != Eigen::Success) {
    report.failure = std::string(name) + ": factorisation or solve failed (Eigen info " +
                     std::to_string(static_cast<int>(solver.info())) + ")";
  } else {
    report.converged = true;
  }
  x.assign(K.size(), 0.0);
  if (report.converged)
    for (std::size_t i = 0; i < compact.size(); ++i)
      if (compact[i] >= 0) x[i] = u[compact[i]];
  report.residual = NAN;  // measured by NetworkSolver::solve, as for every solver
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

SolveReport cholesky(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                     const SolverSettings&, Prepared&) {
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> solver;
  return with_eigen("cholesky", K, rhs, x, solver);
}

SolveReport ldlt(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                 const SolverSettings&, Prepared&) {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  return with_eigen("ldlt", K, rhs, x, solver);
}

SolveReport lu(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
               const SolverSettings&, Prepared&) {
  Eigen::SparseLU<Eigen::SparseMatrix<double>> solver;
  return with_eigen("lu", K, rhs, x, solver);
}

SolveReport eigen_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                     const SolverSettings& s, Prepared&) {
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> solver;
  solver.setTolerance(s.tolerance);
  if (s.max_iterations > 0) solver.setMaxIterations(s.max_iterations);
  SolveReport r = with_eigen("eigen-cg", K, rhs, x, solver);
  r.iterations = static_cast<int>(solver.iterations());
  if (!r.converged) r.failure = "eigen-cg: no convergence in " + std::to_string(solver.iterations()) + " iterations";
  return r;
}

using SolveFunction = SolveReport (*)(const NetworkLaplacian&, const std::vector<double>&, std::vector<double>&,
                                      const SolverSettings&, Prepared&);
struct SolverEntry {
  const char* name;
  SolveFunction solve;
  bool iterative;    // stops at a tolerance
  bool distributed;  // runs on several ranks
  bool recurrence;   // stops on a residual updated by recurrence: restarted where x fails (residual_check.h)
  bool leveled;      // sweeps the rows in the order of SolverSettings::sweep_levels
  bool celled = false;  // deflates on SolverSettings::coarse_cells
};
const SolverEntry registry[] = {
    {"cg", matrix_free_cg, true, true, true, false},
    {"amg-cg", multigrid_cg, true, true, true, false},
    {"ssor-cg", ssor_preconditioned_cg, true, true, true, true},
    {"deflated-ssor-cg", deflated_ssor_cg, true, true, true, true, true},
    {"cholesky", cholesky, false, false, false, false},
    {"ldlt", ldlt, false, false, false, false},
    {"lu", lu, false, false, false, false},
    {"eigen-cg", eigen_cg, true, false, false, false},  // Eigen's own stopping test
};

const SolverEntry* find_solver(const std::string& name) {
  for (const auto& e : registry)
    if (name == e.name) return &e;
  return nullptr;
}
}  // namespace

SolveReport solve_on_this_rank(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                               const SolverSettings& s, const RowSolve& solve) {
  CgSettings cg{s.tolerance, s.max_iterations};
  if (!K.distributed()) return solve(rhs, x, cg);
  cg.communicator = &K.communicator();
  cg.partition = &K.partition();
  const auto first = static_cast<std::ptrdiff_t>(K.row_element(0)), count = static_cast<std::ptrdiff_t>(K.size());
  const std::vector<double> rhs_here(rhs.begin() + first, rhs.begin() + first + count);
  std::vector<double> x_here(x.begin() + first, x.begin() + first + count);
  const SolveReport report = solve(rhs_here, x_here, cg);
  if (K.on_share()) {  // the rows back in place, the ghosts from their owners
    std::copy(x_here.begin(), x_here.end(), x.begin() + first);
    K.halo()->begin_exchange(x);
    K.halo()->finish_exchange(x);
  } else {
    K.communicator().allgather(x_here.data(), K.partition(), x.data());
  }
  return report;
}

void check_runs_on(const std::string& name, const Communicator& ranks) {
  const SolverEntry* e = find_solver(name);
  if (ranks.distributed() && e && !e->distributed)
    throw InputError("solver '" + name + "' runs on one rank only; with " + std::to_string(ranks.size()) +
                     " ranks use \"cg\", \"ssor-cg\", \"deflated-ssor-cg\" or \"amg-cg\"");
}

bool is_iterative(const std::string& name) {
  const SolverEntry* e = find_solver(name);
  return e && e->iterative;
}

bool uses_sweep_levels(const std::string& name) {
  const SolverEntry* e = find_solver(name);
  return e && e->leveled;
}

bool uses_coarse_cells(const std::string& name) {
  const SolverEntry* e = find_solver(name);
  return e && e->celled;
}

void check_solver_name(const std::string& name) {
  if (find_solver(name)) return;
  std::string known;
  for (const auto& e : registry) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw InputError("unknown solver '" + name + "' (solvers: " + known + ")");
}

NetworkSolver::NetworkSolver(const NetworkLaplacian& K, std::string name)
    : K_(K), name_(std::move(name)), prepared_(std::make_unique<Prepared>()) {
  check_solver_name(name_);
  check_runs_on(name_, K.communicator());
}

NetworkSolver::~NetworkSolver() = default;

SolveReport NetworkSolver::solve(const std::vector<double>& rhs, std::vector<double>& x, const SolverSettings& settings) {
  if (settings.name != name_)
    throw std::logic_error("NetworkSolver '" + name_ + "' asked to solve as '" + settings.name + "'");
  x.resize(K_.free().size(), 0.0);
  const SolverEntry& solver = *find_solver(name_);
  SolveReport report = solver.solve(K_, rhs, x, settings, *prepared_);
  // Every solver's residual is b - K x, measured here on the x it returns.
  // Our CGs' own is a recurrence, whose steps lose accuracy once it has
  // fallen by ~1e16 from where it started (a warm start far from the
  // answer): it can then meet the tolerance while b - K x does not. There,
  // above round-off's floor, the solve starts again from x (its residual
  // recomputed: a warm start), at most max_restarts times.
  constexpr int max_restarts = 2;
  while (report.converged) {
    const auto start = Clock::now();
    const ResidualCheck check = check_residual(K_, rhs, x);
    report.seconds += std::chrono::duration<double>(Clock::now() - start).count();
    report.residual = check.residual;
    report.residual_floor = check.floor;
    if (!solver.recurrence || check.residual <= settings.tolerance || check.residual <= check.floor) break;
    if (report.restarts == max_restarts) {
      report.converged = false;
      report.failure = "the residual of x, ||b - K x|| / ||b|| = " + number_text(check.residual) +
                       ", stays above the tolerance and round-off's floor (" + number_text(check.floor) +
                       ") although the CG's own residual met the tolerance, after " + std::to_string(max_restarts) +
                       " restarts from x";
      break;
    }
    const SolveReport again = solver.solve(K_, rhs, x, settings, *prepared_);
    ++report.restarts;
    report.iterations += again.iterations;
    report.seconds += again.seconds;
    report.setup_seconds += again.setup_seconds;
    report.converged = again.converged;
    report.failure = again.failure;
    report.residual = again.residual;
    report.residual_floor = 0.0;
  }
  return report;
}

SolveReport solve_network(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                          const SolverSettings& settings) {
  NetworkSolver solver(K, settings.name);
  return solver.solve(rhs, x, settings);
}

}  // namespace ohm

#pragma once
// Preconditioned conjugate gradient on a LinearOperator (Hestenes & Stiefel;
// Saad, Iterative Methods, alg. 9.1) with any symmetric positive definite
// preconditioner (electric/preconditioner.h); a diagonal one is folded into
// the vector updates, and those into the product where the operator offers
// it (LinearOperator::fuses_direction). From x = 0 the first residual is b,
// without a product.
// Stops when ||b - A x|| <= tolerance ||b|| (relative residual; see
// CgSettings::residual_map for a transformed system). Dot products
// are summed in fixed blocks, so iterates are the same for any thread count.
// A breakdown (p^T A p <= 0: the operator is not positive definite) or the
// iteration limit is reported as such, never as a result.
#include <string>
#include <vector>

#include "electric/linear_operator.h"
#include "electric/preconditioner.h"
#include "parallel/communicator.h"

namespace ohm {

struct SolveReport {
  std::string solver;
  bool converged = false;
  int iterations = 0;
  // Final relative residual ||b - A x|| / ||b||: the CG's own (updated by
  // recurrence) from conjugate_gradient; b - K x recomputed from x by
  // solve_network and NetworkSolver (electric/residual_check.h), for every
  // solver, where it exceeds the tolerance only up to round-off's floor.
  double residual = 0.0;
  double residual_floor = 0.0;  // that floor (NetworkSolver; 0 if the solve failed)
  int restarts = 0;             // restarts from x because the recurrence had drifted (NetworkSolver)
  double seconds = 0.0;        // the whole solve, setup included
  double setup_seconds = 0.0;  // of which preconditioner setup or factorisation
  std::string failure;    // why it did not converge, empty otherwise
  double relaxation = 0.0;  // ssor-cg: the relaxation factor it used (0 for the other solvers)
  std::size_t aggregates = 0;  // deflated-ssor-cg: the coarse unknowns (deflation.h)
  std::size_t sweep_parts = 0;  // ssor-cg: the parts this rank's sweeps were cut into (ssor_cg.h)
};

struct CgSettings {
  double tolerance = 1e-10;
  int max_iterations = 0;  // 0: 10 * size + 100
  // Distributed: vectors are this rank's slice of a range partitioned by
  // `partition`, and dot products are summed over the ranks reproducibly
  // (parallel/communicator.h). Null: one rank.
  const Communicator* communicator = nullptr;
  const Partition* partition = nullptr;
  // A CG on a transformed system (ssor_cg.h) stops on the residual of the
  // original one, S r (S = residual_map), relative to S b: its norm is taken
  // whenever ||r|| passes a threshold, which starts at the tolerance and is
  // tightened by the ratio seen until S r passes too. Null: on r itself.
  const LinearOperator* residual_map = nullptr;
  // With a residual map: the norm S r is taken relative to, where S b is
  // not the original right-hand side (a deflated system, whose S b is P b:
  // deflation.h); 0: ||S b||.
  double reference_norm = 0.0;
};

// Whether v is all zeros (a cold start, whose first residual needs no product).
bool all_zero(const std::vector<double>& v);

// x holds the starting guess (warm start) on entry and the iterate on exit.
SolveReport conjugate_gradient(const LinearOperator& A, const std::vector<double>& b, std::vector<double>& x,
                               const Preconditioner& M, const CgSettings& settings);

}  // namespace ohm

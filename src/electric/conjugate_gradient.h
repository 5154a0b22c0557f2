#pragma once
// Preconditioned conjugate gradient on a LinearOperator (Hestenes & Stiefel;
// Saad, Iterative Methods, alg. 9.1) with a diagonal (Jacobi) preconditioner.
// Stops when ||b - A x|| <= tolerance ||b|| (relative residual). Dot products
// are summed in fixed blocks, so iterates are the same for any thread count.
// A breakdown (p^T A p <= 0: the operator is not positive definite) or the
// iteration limit is reported as such, never as a result.
#include <string>
#include <vector>

#include "electric/linear_operator.h"

namespace ohm {

struct SolveReport {
  std::string solver;
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // final relative residual ||b - A x|| / ||b||
  double seconds = 0.0;
  std::string failure;    // why it did not converge, empty otherwise
};

struct CgSettings {
  double tolerance = 1e-10;
  int max_iterations = 0;  // 0: 10 * size + 100
};

// x holds the starting guess (warm start) on entry and the iterate on exit.
// inverse_diagonal[i] = 1 / A_ii, or 0 for rows outside the system.
SolveReport conjugate_gradient(const LinearOperator& A, const std::vector<double>& b, std::vector<double>& x,
                               const std::vector<double>& inverse_diagonal, const CgSettings& settings);

}  // namespace ohm

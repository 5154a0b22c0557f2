#pragma once
// The residual of a computed solution, b - K x, recomputed from x.
//
// Our CGs (cg, ssor-cg, amg-cg) update their residual by a recurrence,
// r <- r - alpha K p, and stop when it is small. In floating point that
// recurrence drifts from b - K x by about the round-off of every update
// (A. Greenbaum, SIAM J. Matrix Anal. Appl. 18, 1997): where the iterates
// were much larger than the solution, the recurrence can reach the
// tolerance while b - K x has not (from random potentials 10^6 times the
// 1 V applied to 5000 packed elements: 1e-10 met, b - K x 2e-9;
// benchmarks/README.md, "The residual of the returned potentials"). So
// NetworkSolver (solvers.h) checks the x it returns with this, restarts
// from x where the recurrence was wrong, and reports the residual measured
// here.
//
// Below some level a computed residual is round-off, not information: row
// i of b - K x sums k_i + 2 terms (b_i, the diagonal's, and k_i couplings),
// so its computed value errs by up to gamma_(k_i+2) (|b_i| + (|K| |x|)_i),
// gamma_m = m u / (1 - m u), u = 2^-53 (N. J. Higham, Accuracy and
// Stability of Numerical Algorithms, 2nd ed., sec. 3.1). The floor is the
// norm of that bound over the free rows, relative to ||b||: a tolerance
// below it (1.9e-14 on that packing) asks double precision for digits it
// does not hold, and a solve that reaches it has converged.
#include <vector>

#include "electric/network_laplacian.h"

namespace ohm {

struct ResidualCheck {
  double residual = 0.0;  // ||b - K x|| / ||b|| over the free rows (||b - K x|| if b = 0)
  double floor = 0.0;     // round-off's bound on that number, relative as it is
};

// rhs and x as solve_network takes them (whole vectors, or a share's), x
// gathered (every element this rank's rows reach). One pass over the bonds;
// collective over K's ranks, the same bits on every rank and for any
// thread count.
ResidualCheck check_residual(const NetworkLaplacian& K, const std::vector<double>& rhs, const std::vector<double>& x);

}  // namespace ohm

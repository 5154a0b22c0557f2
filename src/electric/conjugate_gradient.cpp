#include "electric/conjugate_gradient.h"

#include "core/block_sums.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace ohm {

namespace {
double dot(BlockSums& sums, const std::vector<double>& xv, const std::vector<double>& yv) {
  const double* x = xv.data();
  const double* y = yv.data();
  return sums.sum([=](std::size_t i) { return x[i] * y[i]; });
}
}  // namespace

SolveReport conjugate_gradient(const LinearOperator& A, const std::vector<double>& b, std::vector<double>& x,
                               const std::vector<double>& inverse_diagonal, const CgSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = A.size();
  SolveReport report;
  report.solver = "cg";
  const int max_iterations = settings.max_iterations > 0 ? settings.max_iterations : static_cast<int>(10 * n + 100);
  x.resize(n, 0.0);
  std::vector<double> r(n), p(n), q(n);
  BlockSums sums(n);
  A.apply(x, q);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) r[i] = b[i] - q[i];
  const double b_norm = std::sqrt(dot(sums, b, b));
  auto finish = [&](double r_norm) {
    report.residual = b_norm > 0 ? r_norm / b_norm : r_norm;
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  };
  if (b_norm == 0.0) {
    std::fill(x.begin(), x.end(), 0.0);
    report.converged = true;
    return finish(0.0);
  }
  double r_norm = std::sqrt(dot(sums, r, r));
  if (r_norm <= settings.tolerance * b_norm) {
    report.converged = true;
    return finish(r_norm);
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) p[i] = inverse_diagonal[i] * r[i];
  double rz = dot(sums, r, p);
  for (int k = 1; k <= max_iterations; ++k) {
    A.apply(p, q);
    const double pq = dot(sums, p, q);
    if (!(pq > 0.0)) {
      report.iterations = k;
      report.failure = "breakdown: p^T K p = " + std::to_string(pq) + " (the system is not positive definite)";
      return finish(r_norm);
    }
    const double alpha = rz / pq;
    // One pass: x += alpha p, r -= alpha q, and the sums r.r and r.z
    // (z = D^-1 r, not stored).
    double *xs = x.data(), *rs = r.data(), *sa = sums.a.data(), *sb = sums.b.data();
    const double *ps = p.data(), *qs = q.data(), *ds = inverse_diagonal.data();
#pragma omp parallel for schedule(static)
    for (std::size_t c = 0; c < sums.blocks(); ++c) {
      double rr = 0.0, rzs = 0.0;
      for (std::size_t i = sums.begin(c); i < sums.end(c); ++i) {
        xs[i] += alpha * ps[i];
        const double ri = rs[i] - alpha * qs[i];
        rs[i] = ri;
        rr += ri * ri;
        rzs += ri * ri * ds[i];
      }
      sa[c] = rr;
      sb[c] = rzs;
    }
    r_norm = std::sqrt(BlockSums::total(sums.a));
    report.iterations = k;
    if (r_norm <= settings.tolerance * b_norm) {
      report.converged = true;
      return finish(r_norm);
    }
    const double rz_next = BlockSums::total(sums.b);
    const double beta = rz_next / rz;
    rz = rz_next;
    double* pw = p.data();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) pw[i] = ds[i] * rs[i] + beta * pw[i];
  }
  report.failure = "no convergence in " + std::to_string(max_iterations) + " iterations";
  return finish(r_norm);
}

}  // namespace ohm

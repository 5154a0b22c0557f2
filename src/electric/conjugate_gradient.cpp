#include "electric/conjugate_gradient.h"

#include <chrono>
#include <cmath>

#include "dem/deterministic_sum.h"

namespace ohm {

namespace {
double dot(const std::vector<double>& a, const std::vector<double>& b) {
  return deterministic_sum(a.size(), [&](std::size_t i) { return a[i] * b[i]; });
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
  std::vector<double> r(n), z(n), p(n), q(n);
  A.apply(x, q);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) r[i] = b[i] - q[i];
  const double b_norm = std::sqrt(dot(b, b));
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
  double r_norm = std::sqrt(dot(r, r));
  if (r_norm <= settings.tolerance * b_norm) {
    report.converged = true;
    return finish(r_norm);
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) p[i] = z[i] = inverse_diagonal[i] * r[i];
  double rz = dot(r, z);
  for (int k = 1; k <= max_iterations; ++k) {
    A.apply(p, q);
    const double pq = dot(p, q);
    if (!(pq > 0.0)) {
      report.iterations = k;
      report.failure = "breakdown: p^T K p = " + std::to_string(pq) + " (the system is not positive definite)";
      return finish(r_norm);
    }
    const double alpha = rz / pq;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
    }
    r_norm = std::sqrt(dot(r, r));
    report.iterations = k;
    if (r_norm <= settings.tolerance * b_norm) {
      report.converged = true;
      return finish(r_norm);
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) z[i] = inverse_diagonal[i] * r[i];
    const double rz_next = dot(r, z);
    const double beta = rz_next / rz;
    rz = rz_next;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
  }
  report.failure = "no convergence in " + std::to_string(max_iterations) + " iterations";
  return finish(r_norm);
}

}  // namespace ohm

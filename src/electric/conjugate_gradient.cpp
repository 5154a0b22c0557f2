#include "electric/conjugate_gradient.h"

#include "core/block_sums.h"
#include "core/error.h"
#include "core/parallel_for.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ohm {

namespace {
// Sums of block partials: in order on one rank, gathered and in order on
// several (the same bits either way).
class Reductions {
 public:
  Reductions(std::size_t n, const CgSettings& s)
      : communicator_(s.communicator && s.communicator->distributed() ? s.communicator : nullptr),
        partition_(s.partition),
        sums(n, partition_ && communicator_ ? partition_->block : reduction_block(n)) {}
  double dot(const std::vector<double>& xv, const std::vector<double>& yv) {
    const double* x = xv.data();
    const double* y = yv.data();
    sums.sum([=](std::size_t i) { return x[i] * y[i]; });
    return total(sums.a);
  }
  double total(const std::vector<double>& partials) {
    if (!communicator_) return BlockSums::total(partials);
    double t = 0.0;
    communicator_->ordered_sums(partials.data(), *partition_, 1, &t);
    return t;
  }
  // Both series at once (one message).
  void totals(double& ta, double& tb) {
    if (!communicator_) {
      ta = BlockSums::total(sums.a);
      tb = BlockSums::total(sums.b);
      return;
    }
    both_.assign(sums.a.begin(), sums.a.end());
    both_.insert(both_.end(), sums.b.begin(), sums.b.end());
    double t[2];
    communicator_->ordered_sums(both_.data(), *partition_, 2, t);
    ta = t[0];
    tb = t[1];
  }

 private:
  const Communicator* communicator_;
  const Partition* partition_;
  std::vector<double> both_;

 public:
  BlockSums sums;  // declared after the two above, which size it
};
}  // namespace

bool all_zero(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double e) { return e == 0.0; });
}

SolveReport conjugate_gradient(const LinearOperator& A, const std::vector<double>& b, std::vector<double>& x,
                               const Preconditioner& M, const CgSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = A.size();
  SolveReport report;
  report.solver = "cg";
  const std::size_t global_n = settings.partition ? settings.partition->start.back() : n;
  const int max_iterations =
      settings.max_iterations > 0 ? settings.max_iterations : static_cast<int>(10 * global_n + 100);
  x.resize(n, 0.0);
  // z = M r is kept only for a preconditioner that is not diagonal.
  const std::vector<double>* diagonal = M.diagonal();
  std::vector<double> r(n), p(n), q(n), z;
  if (settings.communicator && settings.communicator->distributed() && !settings.partition)
    throw std::logic_error("conjugate_gradient: a distributed solve needs the partition");
  Reductions reduce(n, settings);
  BlockSums& sums = reduce.sums;
  // From x = 0 (a cold start) r = b without a product: the same bits, one
  // product fewer. On several ranks the product exchanges ghosts, so every
  // rank makes it.
  const bool distributed = settings.communicator && settings.communicator->distributed();
  if (!distributed && all_zero(x)) {
    std::copy_n(b.begin(), n, r.begin());
  } else {
    A.apply(x, q);
    parallel_for(n, [&](std::size_t i) { r[i] = b[i] - q[i]; });
  }
  const double b_norm = std::sqrt(reduce.dot(b, b));
  // The stopping test: ||r|| <= threshold, and with a residual map also
  // ||S r|| <= tolerance ||S b||, the threshold tightened when it is not.
  const LinearOperator* map = settings.residual_map;
  std::vector<double> mapped;
  double mapped_b_norm = b_norm, relative = 0.0;
  double threshold = settings.tolerance * b_norm;
  if (map) {
    map->apply(b, mapped);
    mapped_b_norm = std::sqrt(reduce.dot(mapped, mapped));
    // Relative to another norm (a deflated system's b): ||r|| is expected
    // to pass its mark when ||S r|| passes the tolerance's, in proportion.
    if (settings.reference_norm > 0) {
      if (mapped_b_norm > 0) threshold *= settings.reference_norm / mapped_b_norm;
      mapped_b_norm = settings.reference_norm;
    }
  }
  auto converged = [&](double r_norm) {
    relative = b_norm > 0 ? r_norm / b_norm : r_norm;
    if (r_norm > threshold) return false;
    if (!map) return true;
    map->apply(r, mapped);
    const double s_norm = std::sqrt(reduce.dot(mapped, mapped));
    relative = mapped_b_norm > 0 ? s_norm / mapped_b_norm : s_norm;
    if (relative <= settings.tolerance) return true;
    threshold = r_norm * std::max(0.01, 0.5 * settings.tolerance / relative);
    return false;
  };
  auto finish = [&]() {
    if (map && !report.converged && b_norm > 0) {  // a failure reports the original residual too
      map->apply(r, mapped);
      relative = std::sqrt(reduce.dot(mapped, mapped)) / mapped_b_norm;
    }
    report.residual = relative;
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  };
  if (b_norm == 0.0) {
    std::fill(x.begin(), x.end(), 0.0);
    report.converged = true;
    return finish();
  }
  double r_norm = std::sqrt(reduce.dot(r, r));
  if (converged(r_norm)) {
    report.converged = true;
    return finish();
  }
  M.apply(r, p);
  double rz = reduce.dot(r, p);
  // With a diagonal M, an operator that can fold the passes over p into its
  // product (linear_operator.h) makes them: x += alpha p and the next p
  // in the product's first pass, p . q in its last. The same bits.
  const bool jacobi = diagonal != nullptr;
  const bool fused = jacobi && A.fuses_direction(sums.block());
  DirectionPasses passes;
  passes.x = x.data();
  passes.r = r.data();
  passes.d = jacobi ? diagonal->data() : nullptr;
  passes.sum_block = sums.block();
  passes.partials = sums.a.data();
  double alpha = 0.0;
  auto take_last_step = [&]() {  // x += alpha p, which the next product would have made
    if (!fused) return;
    double* xs = x.data();
    const double* ps = p.data();
    parallel_for(n, [&](std::size_t i) { xs[i] += alpha * ps[i]; });
  };
  for (int k = 1; k <= max_iterations; ++k) {
    double pq;
    if (fused) {
      passes.pending = k > 1;  // the first direction is M r, made above
      A.apply_with_direction(passes, p, q);
      pq = reduce.total(sums.a);
    } else {
      A.apply(p, q);
      pq = reduce.dot(p, q);
    }
    if (!(pq > 0.0)) {
      report.iterations = k;
      report.failure = "breakdown: p^T K p = " + number_text(pq) + " (the system is not positive definite)";
      return finish();
    }
    alpha = rz / pq;
    // One pass: x += alpha p (unless the next product makes it), r -= alpha
    // q, and the sums r.r and, for a diagonal M, r.z (z = M r, not stored).
    double *xs = x.data(), *rs = r.data(), *sa = sums.a.data(), *sb = sums.b.data();
    const double *ps = p.data(), *qs = q.data(), *ds = diagonal ? diagonal->data() : nullptr;
    // Which path, from the preconditioner, not from ds: a rank that owns no
    // rows has an empty diagonal (data() may be null) and must still take
    // the same collective reductions as the others.
    parallel_for(sums.blocks(), n, [&](std::size_t c) {
      double rr = 0.0, rzs = 0.0;
      for (std::size_t i = sums.begin(c); i < sums.end(c); ++i) {
        if (!fused) xs[i] += alpha * ps[i];
        const double ri = rs[i] - alpha * qs[i];
        rs[i] = ri;
        rr += ri * ri;
        if (jacobi) rzs += ri * ri * ds[i];
      }
      sa[c] = rr;
      sb[c] = rzs;
    });
    double rr = 0.0, rz_next = 0.0;
    if (jacobi) reduce.totals(rr, rz_next);
    else rr = reduce.total(sums.a);
    r_norm = std::sqrt(rr);
    report.iterations = k;
    if (converged(r_norm)) {
      take_last_step();
      report.converged = true;
      return finish();
    }
    double* pw = p.data();
    if (jacobi) {
      const double beta = rz_next / rz;
      rz = rz_next;
      if (fused) passes.alpha = alpha, passes.beta = beta;
      else parallel_for(n, [&](std::size_t i) { pw[i] = ds[i] * rs[i] + beta * pw[i]; });
    } else {
      M.apply(r, z);
      rz_next = reduce.dot(r, z);
      const double beta = rz_next / rz;
      rz = rz_next;
      const double* zs = z.data();
      parallel_for(n, [&](std::size_t i) { pw[i] = zs[i] + beta * pw[i]; });
    }
  }
  take_last_step();
  report.failure = "no convergence in " + std::to_string(max_iterations) + " iterations";
  return finish();
}

}  // namespace ohm

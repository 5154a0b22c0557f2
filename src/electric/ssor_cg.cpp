#include "electric/ssor_cg.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/error.h"

namespace ohm {

SsorSystem::SsorSystem(const NetworkLaplacian& K, double omega, std::size_t block_rows)
    : n_(K.size()), block_rows_(std::max<std::size_t>(1, block_rows)) {
  if (!(omega > 0.0 && omega < 2.0))
    throw InputError("ssor-cg: relaxation = " + std::to_string(omega) + " is outside (0, 2), where SSOR converges");
  if (K.distributed()) throw std::logic_error("SsorSystem: one rank only");
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  // Which kind the coupling k of row i (in the block of rows [first, last))
  // is: 0 lower, 1 upper, 2 between blocks, 3 not a coupling of the system.
  // Without branches: j < i is a coin toss, and mispredicting it made this
  // set-up as slow as five iterations.
  auto kind = [&](std::size_t i, std::int64_t k, std::size_t first, std::size_t last) {
    const auto j = static_cast<std::size_t>(g.neighbor[k]);
    const bool coupled = free[i] & free[j] & (c[g.bond[k]] != 0.0);
    const int inside = j > i ? 1 : 0;
    const int part = (j < first) | (j >= last) ? 2 : inside;
    return coupled ? part : 3;
  };
  auto first_row = [&](std::size_t block) { return block * block_rows_; };
  auto last_row = [&](std::size_t block) { return std::min(n_, (block + 1) * block_rows_); };
  counts_.assign(n_, RowCounts{});
  for (std::size_t block = 0; block < blocks(); ++block) {
    const std::size_t first = first_row(block), last = last_row(block);
#pragma omp parallel for schedule(static)
    for (std::size_t i = first; i < last; ++i) {
      std::uint64_t packed = 0;  // four 16-bit counters, one per kind
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) packed += std::uint64_t{1} << (16 * kind(i, k, first, last));
      counts_[i] = {static_cast<std::uint16_t>(packed), static_cast<std::uint16_t>(packed >> 16),
                    static_cast<std::uint16_t>(packed >> 32)};
    }
  }
  // Each block's first entry of each kind (a running sum over the rows).
  Couplings* parts[3] = {&lower_, &upper_, &between_};
  for (Couplings* part : parts) part->block_start.assign(blocks() + 1, 0);
  std::int64_t total[3] = {0, 0, 0};
  for (std::size_t block = 0; block < blocks(); ++block) {
    for (int p = 0; p < 3; ++p) parts[p]->block_start[block] = total[p];
    for (std::size_t i = first_row(block); i < last_row(block); ++i) {
      total[0] += counts_[i].lower;
      total[1] += counts_[i].upper;
      total[2] += counts_[i].between;
    }
  }
  for (int p = 0; p < 3; ++p) {
    parts[p]->block_start[blocks()] = total[p];
    parts[p]->column.resize(static_cast<std::size_t>(total[p]));
    parts[p]->conductance.resize(static_cast<std::size_t>(total[p]));
  }
  scaled_diagonal_.assign(n_, 0.0);
  inverse_scaled_.assign(n_, 0.0);
  diagonal_shift_.assign(n_, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t block = 0; block < blocks(); ++block) {
    std::int64_t next[3] = {lower_.block_start[block], upper_.block_start[block], between_.block_start[block]};
    const std::size_t first = first_row(block), last = last_row(block);
    for (std::size_t i = first; i < last; ++i) {
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k)  // CSR order inside each kind
        if (const int p = kind(i, k, first, last); p < 3) {
          parts[p]->column[next[p]] = g.neighbor[k];
          parts[p]->conductance[next[p]++] = c[g.bond[k]];
        }
      const double d = K.diagonal()[i];
      if (free[i] && d > 0.0) {
        scaled_diagonal_[i] = d / omega;
        inverse_scaled_[i] = omega / d;
        diagonal_shift_[i] = d - 2.0 * scaled_diagonal_[i];
      }
    }
  }
  t_.assign(n_, 0.0);
  y_.assign(n_, 0.0);
}

// The sweeps take raw pointers first, so that the compiler keeps them in
// registers inside the loops (through `this` it reloads them at every
// coupling: 1.6 times slower). Each walks its block's rows in order (the
// backward sweep in reverse) with a running entry index per kind.
struct SsorSystem::Rows {
  struct Part {
    const index_t* column;
    const double* conductance;
    const std::int64_t* block_start;
  };
  Part lower, upper, between;
  const RowCounts* counts;
  const double *scaled, *inverse, *shift;
  std::size_t n, block_rows;
  std::size_t first(std::size_t block) const { return block * block_rows; }
  std::size_t last(std::size_t block) const { return std::min(n, (block + 1) * block_rows); }
};

SsorSystem::Rows SsorSystem::rows() const {
  auto part = [](const Couplings& c) {
    return Rows::Part{c.column.data(), c.conductance.data(), c.block_start.data()};
  };
  return {part(lower_),      part(upper_),          part(between_),          counts_.data(),
          scaled_diagonal_.data(), inverse_scaled_.data(), diagonal_shift_.data(), n_, block_rows_};
}

void SsorSystem::forward_sweep(const std::vector<double>& b, std::vector<double>& b_hat) const {
  b_hat.resize(n_);
  const Rows k = rows();
  const double* in = b.data();
  double* y = b_hat.data();
#pragma omp parallel for schedule(static)
  for (std::size_t block = 0; block < blocks(); ++block) {
    std::int64_t e = k.lower.block_start[block];
    for (std::size_t i = k.first(block); i < k.last(block); ++i) {
      double s = in[i];
      for (const std::int64_t end = e + k.counts[i].lower; e < end; ++e) s += k.lower.conductance[e] * y[k.lower.column[e]];
      y[i] = s * k.inverse[i];
    }
  }
}

void SsorSystem::backward_sweep(const std::vector<double>& x_hat, std::vector<double>& x) const {
  x.resize(n_);
  const Rows k = rows();
  const double* in = x_hat.data();
  double* t = x.data();
#pragma omp parallel for schedule(static)
  for (std::size_t block = 0; block < blocks(); ++block) {
    std::int64_t e = k.upper.block_start[block + 1];
    for (std::size_t i = k.last(block); i-- > k.first(block);) {
      double s = in[i];
      for (const std::int64_t begin = e - k.counts[i].upper; e > begin;) {
        --e;
        s += k.upper.conductance[e] * t[k.upper.column[e]];
      }
      t[i] = s * k.inverse[i];
    }
  }
}

void SsorSystem::triangle_product(bool lower, const std::vector<double>& x, std::vector<double>& out) const {
  out.resize(n_);
  const Rows k = rows();
  const Rows::Part& part = lower ? k.lower : k.upper;
  const std::uint16_t RowCounts::*count = lower ? &RowCounts::lower : &RowCounts::upper;
  const double* in = x.data();
  double* o = out.data();
#pragma omp parallel for schedule(static)
  for (std::size_t block = 0; block < blocks(); ++block) {
    std::int64_t e = part.block_start[block];
    for (std::size_t i = k.first(block); i < k.last(block); ++i) {
      double s = k.scaled[i] * in[i];
      for (const std::int64_t end = e + k.counts[i].*count; e < end; ++e) s -= part.conductance[e] * in[part.column[e]];
      o[i] = s;
    }
  }
}

void SsorSystem::upper_product(const std::vector<double>& x, std::vector<double>& x_hat) const {
  triangle_product(false, x, x_hat);
}

void SsorSystem::LowerProduct::apply(const std::vector<double>& r_hat, std::vector<double>& r) const {
  s_.triangle_product(true, r_hat, r);
}

void SsorSystem::apply(const std::vector<double>& v, std::vector<double>& out) const {
  out.resize(n_);
  // t = (D~ + U)^-1 v, block by block.
  backward_sweep(v, t_);
  // y = (D~ + L)^-1 (v + (D - 2 D~) t + E t), and A^ v = y + t. E reaches
  // other blocks' t, all known after the first sweep.
  const Rows k = rows();
  const double* in = v.data();
  const double* t = t_.data();
  double* y = y_.data();
  double* o = out.data();
#pragma omp parallel for schedule(static)
  for (std::size_t block = 0; block < blocks(); ++block) {
    std::int64_t e = k.lower.block_start[block], f = k.between.block_start[block];
    for (std::size_t i = k.first(block); i < k.last(block); ++i) {
      double s = in[i] + k.shift[i] * t[i];
      for (const std::int64_t end = f + k.counts[i].between; f < end; ++f)
        s -= k.between.conductance[f] * t[k.between.column[f]];
      for (const std::int64_t end = e + k.counts[i].lower; e < end; ++e) s += k.lower.conductance[e] * y[k.lower.column[e]];
      const double yi = s * k.inverse[i];
      y[i] = yi;
      o[i] = yi + t[i];
    }
  }
}

double automatic_relaxation(std::size_t unknowns) {
  return 2.0 / (1.0 + 8.0 / std::cbrt(static_cast<double>(std::max<std::size_t>(unknowns, 1))));
}

SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings) {
  return ssor_cg(K, rhs, x, settings, SsorSystem::default_block_rows);
}

SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings, std::size_t block_rows) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  double omega = settings.relaxation;
  if (omega == 0.0) omega = automatic_relaxation(static_cast<std::size_t>(std::count(K.free().begin(), K.free().end(), 1)));
  const SsorSystem A(K, omega, block_rows);
  // One block: the sweeps run on one thread, and the CG's vector passes on
  // more would only move the vectors between cores (5000 elements: 2.5 ms
  // on one thread, 3.4 ms on two), so the whole solve takes one thread.
  // The iterates are the same bits either way.
  struct ThreadLimit {
    int before = omp_get_max_threads();
    explicit ThreadLimit(bool one) { if (one) omp_set_num_threads(1); }
    ~ThreadLimit() { omp_set_num_threads(before); }
  } limit(A.block_count() == 1);
  const JacobiPreconditioner scaling(A.scaled_diagonal());
  const double setup = std::chrono::duration<double>(Clock::now() - start).count();
  x.resize(K.size(), 0.0);
  std::vector<double> b_hat, x_hat;
  A.forward_sweep(rhs, b_hat);
  A.upper_product(x, x_hat);
  CgSettings cg{settings.tolerance, settings.max_iterations};
  cg.residual_map = &A.original_residual();
  SolveReport report = conjugate_gradient(A, b_hat, x_hat, scaling, cg);
  A.backward_sweep(x_hat, x);
  report.solver = "ssor-cg";
  report.setup_seconds = setup;
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace ohm

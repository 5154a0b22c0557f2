#pragma once
// Reductions whose result does not depend on the thread count, nor on the
// rank count: the range is cut into fixed blocks (reduction_block(n) of
// parallel/partition.h: 256 or more, at most ~1024 blocks), each block summed
// by one thread, and the block sums added in order. Ranks own whole blocks
// and gather every block's partial before adding (parallel/communicator.h),
// so the sum is the one-rank sum bit for bit. The partial-sum buffers are kept between calls,
// so a loop that reduces every step or iteration allocates nothing.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/parallel_for.h"
#include "parallel/partition.h"

namespace ohm {

class BlockSums {
 public:
  explicit BlockSums(std::size_t n = 0) { resize(n); }
  // n local entries cut into blocks of `block` (a rank's share of a range).
  BlockSums(std::size_t n, std::size_t block) { resize(n, block); }
  void resize(std::size_t n) { resize(n, reduction_block(n)); }
  void resize(std::size_t n, std::size_t block) {
    n_ = n;
    block_ = block;
    blocks_ = (n + block - 1) / block;
    a.assign(blocks_, 0.0);
    b.assign(blocks_, 0.0);
  }
  std::size_t size() const { return n_; }
  std::size_t blocks() const { return blocks_; }
  std::size_t block() const { return block_; }
  std::size_t begin(std::size_t c) const { return c * block_; }
  std::size_t end(std::size_t c) const { return std::min(n_, (c + 1) * block_); }

  // sum over i in [0, size) of term(i).
  template <class Term>
  double sum(Term&& term) {
    double* partial = a.data();
    parallel_for(blocks_, n_, [&](std::size_t c) {
      double s = 0.0;
      for (std::size_t i = begin(c); i < end(c); ++i) s += term(i);
      partial[c] = s;
    });
    return total(a);
  }

  // Per-block partials for loops that reduce two things in one pass: write
  // a[c] and b[c] for block c, then take total(a), total(b).
  std::vector<double> a, b;
  static double total(const std::vector<double>& partial) {
    double s = 0.0;
    for (double x : partial) s += x;
    return s;
  }

 private:
  std::size_t n_ = 0, block_ = 1, blocks_ = 0;
};

}  // namespace ohm

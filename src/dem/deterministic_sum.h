#pragma once
// Sums over elements whose result does not depend on the thread count:
// fixed blocks summed in parallel, then the block sums in order.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace ohm {

template <class Term>
double deterministic_sum(std::size_t n, Term&& term) {
  constexpr std::size_t block = 4096;
  const std::size_t blocks = (n + block - 1) / block;
  std::vector<double> partial(blocks, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < blocks; ++b) {
    double s = 0.0;
    for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i) s += term(i);
    partial[b] = s;
  }
  double total = 0.0;
  for (double s : partial) total += s;
  return total;
}

}  // namespace ohm

#pragma once
// Sums of per-row terms over the free rows of K on this rank, the same bits
// on any thread and rank count: the rows are cut into K's reduction blocks
// (K.partition().block), each block summed in row order by one thread, and
// the block sums added in block order over the ranks
// (Communicator::ordered_sums), as the CG's dot products are. For the
// passes that read K's rows once for a few totals (the automatic SSOR
// relaxation, the residual check).
#include <algorithm>
#include <array>
#include <vector>

#include "core/parallel_for.h"
#include "electric/network_laplacian.h"

namespace ohm {

// term(r, i, sums): add local row r's (graph element i's) share to
// sums[0 .. series); called for free rows only.
template <int series, class Term>
std::array<double, series> free_row_sums(const NetworkLaplacian& K, Term&& term) {
  const std::vector<char>& free = K.free();
  const std::size_t rows = K.size(), block = K.partition().block, blocks = (rows + block - 1) / block;
  std::vector<double> partials(series * blocks);
  parallel_for(blocks, rows, [&](std::size_t b) {
    std::array<double, series> sums{};
    for (std::size_t r = b * block; r < std::min(rows, (b + 1) * block); ++r) {
      const std::size_t i = K.row_element(r);
      if (free[i] == 1) term(r, i, sums);
    }
    for (int q = 0; q < series; ++q) partials[q * blocks + b] = sums[q];
  });
  std::array<double, series> total{};
  K.communicator().ordered_sums(partials.data(), K.partition(), series, total.data());
  return total;
}

}  // namespace ohm

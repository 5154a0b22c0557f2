#pragma once
// The bond graph, stored once and shared by every physics: bonds as pairs
// (first < second, sorted), and a compressed adjacency (CSR) giving, for each
// element, its neighbours and the bond that links them, in increasing
// neighbour order. Element and bond indices are 32-bit in memory (a rank holds
// fewer than 2^31 of each) and 64-bit in files.
#include <cstdint>
#include <vector>

namespace ohm {

using index_t = std::int32_t;

struct BondGraph {
  // Bond b links elements first[b] < second[b]; length[b] = |x_i - x_j|, m.
  std::vector<index_t> first, second;
  std::vector<double> length;

  // CSR adjacency: element i's bonds are entries offset[i] .. offset[i+1]-1.
  std::vector<std::int64_t> offset;
  std::vector<index_t> neighbor, bond;

  std::size_t bond_count() const { return first.size(); }
  std::size_t element_count() const { return offset.empty() ? 0 : offset.size() - 1; }
  index_t degree(index_t i) const { return static_cast<index_t>(offset[i + 1] - offset[i]); }

  // Rebuilds the adjacency from first/second (which must be sorted by
  // (first, second) with first < second and no duplicates: checked).
  void build_adjacency(std::size_t element_count);
};

}  // namespace ohm

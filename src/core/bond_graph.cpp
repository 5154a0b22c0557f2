#include "core/bond_graph.h"

#include "core/error.h"

namespace ohm {

void BondGraph::build_adjacency(std::size_t element_count) {
  const std::size_t m = first.size();
  if (second.size() != m || length.size() != m)
    throw InputError("bond graph: pair and length arrays differ in size");
  for (std::size_t b = 0; b < m; ++b) {
    if (first[b] < 0 || first[b] >= second[b] || static_cast<std::size_t>(second[b]) >= element_count)
      throw InputError("bond graph: bond " + std::to_string(b) + " has invalid elements (" +
                       std::to_string(first[b]) + ", " + std::to_string(second[b]) + ")");
    if (b > 0 && (first[b - 1] > first[b] || (first[b - 1] == first[b] && second[b - 1] >= second[b])))
      throw InputError("bond graph: bonds are not sorted or repeat a pair at bond " + std::to_string(b));
  }
  offset.assign(element_count + 1, 0);
  for (std::size_t b = 0; b < m; ++b) {
    ++offset[first[b] + 1];
    ++offset[second[b] + 1];
  }
  for (std::size_t i = 0; i < element_count; ++i) offset[i + 1] += offset[i];
  neighbor.resize(2 * m);
  bond.resize(2 * m);
  // Filling in bond order gives each element its lower neighbours (where it
  // is `second`) before its higher ones, both ascending: sorted rows.
  std::vector<std::int64_t> cursor(offset.begin(), offset.end() - 1);
  for (std::size_t b = 0; b < m; ++b) {
    const index_t i = first[b], j = second[b];
    neighbor[cursor[i]] = j;
    bond[cursor[i]++] = static_cast<index_t>(b);
    neighbor[cursor[j]] = i;
    bond[cursor[j]++] = static_cast<index_t>(b);
  }
}

}  // namespace ohm

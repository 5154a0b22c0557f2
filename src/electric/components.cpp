#include "electric/components.h"

#include <numeric>

namespace ohm {

Components connected_components(const BondGraph& g, std::size_t n, const std::vector<double>* conductance) {
  std::vector<index_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](index_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];  // path halving
    return i;
  };
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    if (conductance && (*conductance)[b] == 0.0) continue;
    const index_t a = root(g.first[b]), c = root(g.second[b]);
    if (a != c) parent[std::max(a, c)] = std::min(a, c);  // smaller index is the root
  }
  Components out;
  out.id.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const index_t r = root(static_cast<index_t>(i));
    if (out.id[r] < 0) out.id[r] = static_cast<index_t>(out.count++);
    out.id[i] = out.id[r];
  }
  return out;
}

}  // namespace ohm

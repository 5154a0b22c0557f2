#pragma once
// Verlet neighbour list: for each element, every other element whose centre
// lay within (r_i + r_j) + skin when the list was built, in both directions
// (i lists j and j lists i), so each element sums its own forces with no
// atomics and in a fixed order: results do not depend on the thread count.
// The list stays valid while no two elements can have closed the skin:
// 2 max|displacement| + radius growth < skin. Built from a cell list: O(N).
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

class NeighborList {
 public:
  void build(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
             const std::vector<double>& radius, double skin);
  // True when the elements moved or grew too much since build().
  bool stale(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
             const std::vector<double>& radius) const;

  // The positions the list was built at (build() from them rebuilds it).
  void build_positions(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z) const {
    x = x0_, y = y0_, z = z0_;
  }

  std::vector<std::int64_t> offset;  // CSR, size N + 1
  std::vector<index_t> neighbor;

 private:
  double skin_ = 0;
  std::vector<double> x0_, y0_, z0_, r0_;
};

}  // namespace ohm

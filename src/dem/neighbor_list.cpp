#include "dem/neighbor_list.h"

#include <algorithm>
#include <cmath>

#include "dem/cell_list.h"
#include "dem/csr_rows.h"

namespace ohm {

void NeighborList::build(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<double>& z, const std::vector<double>& radius, double skin) {
  const std::size_t n = x.size();
  skin_ = skin;
  x0_ = x;
  y0_ = y;
  z0_ = z;
  r0_ = radius;
  offset.assign(n + 1, 0);
  neighbor.clear();
  if (n == 0) return;
  const double r_max = *std::max_element(radius.begin(), radius.end());
  const CellList cells(x, y, z, 2.0 * r_max + skin);
  auto partners = [&](std::size_t i, std::vector<index_t>& out) {
    out.clear();
    cells.for_each_candidate(x[i], y[i], z[i], [&](index_t j) {
      if (static_cast<std::size_t>(j) == i) return;
      const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
      const double reach = radius[i] + radius[j] + skin;
      if (dx * dx + dy * dy + dz * dz < reach * reach) out.push_back(j);
    });
    std::sort(out.begin(), out.end());
  };
  build_rows(n, partners, offset, neighbor);
}

bool NeighborList::stale(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<double>& z, const std::vector<double>& radius) const {
  if (x.size() != x0_.size()) return true;
  double max_move2 = 0.0, max_growth = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_move2, max_growth)
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - x0_[i], dy = y[i] - y0_[i], dz = z[i] - z0_[i];
    max_move2 = std::max(max_move2, dx * dx + dy * dy + dz * dz);
    max_growth = std::max(max_growth, radius[i] - r0_[i]);
  }
  return 2.0 * std::sqrt(max_move2) + 2.0 * max_growth >= skin_;
}

}  // namespace ohm

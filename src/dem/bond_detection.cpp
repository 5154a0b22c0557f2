#include "dem/bond_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "dem/cell_list.h"
#include "dem/csr_rows.h"

namespace ohm {

void detect_bonds(Domain& d) {
  d.check_consistent();
  const std::size_t n = d.count();
  BondGraph& g = d.bonds;
  g = BondGraph{};
  if (n == 0) {
    g.build_adjacency(0);
    return;
  }
  if (!(d.bond_tolerance >= 0.0) || !std::isfinite(d.bond_tolerance))
    throw InputError("bond_tolerance must be zero or positive, got " + std::to_string(d.bond_tolerance));
  const double factor = 1.0 + d.bond_tolerance;
  const double r_max = *std::max_element(d.radius.begin(), d.radius.end());
  const CellList cells(d.x, d.y, d.z, 2.0 * r_max * factor);

  // Partners j > i of element i, ascending.
  auto partners = [&](std::size_t i, std::vector<index_t>& out) {
    out.clear();
    cells.for_each_candidate(d.x[i], d.y[i], d.z[i], [&](index_t j) {
      if (static_cast<std::size_t>(j) <= i) return;
      const double dx = d.x[j] - d.x[i], dy = d.y[j] - d.y[i], dz = d.z[j] - d.z[i];
      const double reach = (d.radius[i] + d.radius[j]) * factor;
      if (dx * dx + dy * dy + dz * dz <= reach * reach) out.push_back(j);
    });
    std::sort(out.begin(), out.end());
  };

  std::vector<std::int64_t> start;
  std::vector<index_t> partner;
  build_rows(n, partners, start, partner);
  const std::int64_t m = start[n];
  if (m > std::numeric_limits<index_t>::max()) throw InputError("more than 2^31 bonds on one rank");
  g.first.resize(m);
  g.second.resize(m);
  g.length.resize(m);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i)
    for (std::int64_t b = start[i]; b < start[i + 1]; ++b) {
      const index_t j = partner[b];
      g.first[b] = static_cast<index_t>(i);
      g.second[b] = j;
      g.length[b] = std::sqrt((d.x[j] - d.x[i]) * (d.x[j] - d.x[i]) + (d.y[j] - d.y[i]) * (d.y[j] - d.y[i]) +
                              (d.z[j] - d.z[i]) * (d.z[j] - d.z[i]));
    }
  g.build_adjacency(n);
}

}  // namespace ohm

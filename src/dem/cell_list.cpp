#include "dem/cell_list.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/parallel_for.h"

namespace ohm {

CellList::CellList(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& z, double cutoff) {
  const std::size_t n = x.size();
  if (!(cutoff > 0.0) || !std::isfinite(cutoff))
    throw InputError("cell list: interaction distance must be positive and finite");
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  if (n > 0) {
    const std::vector<double>* c[3] = {&x, &y, &z};
    for (int a = 0; a < 3; ++a) {
      const auto [mn, mx] = std::minmax_element(c[a]->begin(), c[a]->end());
      lo[a] = *mn;
      hi[a] = *mx;
    }
  }
  // Cells no smaller than the cutoff, and no more than ~2 per element, so a
  // sparse domain (two far-apart clusters) cannot blow the grid up.
  cell_size_ = cutoff;
  const double max_cells = 2.0 * static_cast<double>(std::max<std::size_t>(n, 1)) + 27.0;
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / cell_size_) + 1.0;
    if (cells <= max_cells) break;
    cell_size_ *= std::cbrt(cells / max_cells) * 1.01;
  }
  for (int a = 0; a < 3; ++a) {
    origin_[a] = lo[a];
    dims_[a] = static_cast<long>(std::floor((hi[a] - lo[a]) / cell_size_)) + 1;
  }
  const long cell_count = dims_[0] * dims_[1] * dims_[2];
  std::vector<long> cell(n);
  parallel_for(n, [&](std::size_t i) {
    const auto c = cell_of(x[i], y[i], z[i]);
    cell[i] = (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
  });
  start_.assign(cell_count + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start_[cell[i] + 1];
  for (long c = 0; c < cell_count; ++c) start_[c + 1] += start_[c];
  sorted_.resize(n);
  std::vector<std::int64_t> cursor(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[cursor[cell[i]]++] = static_cast<index_t>(i);
}

std::array<long, 3> CellList::cell_of(double px, double py, double pz) const {
  const double p[3] = {px, py, pz};
  std::array<long, 3> c{};
  for (int a = 0; a < 3; ++a)
    c[a] = std::clamp(static_cast<long>(std::floor((p[a] - origin_[a]) / cell_size_)), 0L, dims_[a] - 1);
  return c;
}

}  // namespace ohm

#include "core/space_filling_curve.h"

#include <algorithm>
#include <numeric>

namespace ohm {

namespace {
// Spreads the low 21 bits of v so that bit k lands at bit 3k.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::uint64_t morton_code(std::uint32_t ix, std::uint32_t iy, std::uint32_t iz) {
  return spread_bits(ix) | spread_bits(iy) << 1 | spread_bits(iz) << 2;
}

std::vector<std::int64_t> morton_order(const std::vector<double>& x, const std::vector<double>& y,
                                       const std::vector<double>& z) {
  const std::size_t n = x.size();
  std::vector<std::int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  const auto [xmin, xmax] = std::minmax_element(x.begin(), x.end());
  const auto [ymin, ymax] = std::minmax_element(y.begin(), y.end());
  const auto [zmin, zmax] = std::minmax_element(z.begin(), z.end());
  const double span = std::max({*xmax - *xmin, *ymax - *ymin, *zmax - *zmin, 1e-300});
  const double scale = ((1u << 21) - 1) / span;  // one cube, so the curve is not stretched
  std::vector<std::uint64_t> code(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    code[i] = morton_code(static_cast<std::uint32_t>((x[i] - *xmin) * scale),
                          static_cast<std::uint32_t>((y[i] - *ymin) * scale),
                          static_cast<std::uint32_t>((z[i] - *zmin) * scale));
  std::sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) {
    if (code[a] != code[b]) return code[a] < code[b];
    if (x[a] != x[b]) return x[a] < x[b];
    if (y[a] != y[b]) return y[a] < y[b];
    return z[a] < z[b];
  });
  return order;
}

}  // namespace ohm

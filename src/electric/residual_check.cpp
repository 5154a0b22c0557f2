#include "electric/residual_check.h"

#include <cmath>
#include <limits>

#include "core/parallel_for.h"

namespace ohm {

ResidualCheck check_residual(const NetworkLaplacian& K, const std::vector<double>& rhs, const std::vector<double>& x) {
  // One pass over this rank's free rows, straight from the bond graph (x
  // holds every element the rows reach: the whole vector, or a share's with
  // its ghosts), in fixed blocks summed in order over the ranks, as the CG's
  // dot products are.
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  const std::size_t rows = K.size(), block = K.partition().block, blocks = (rows + block - 1) / block;
  constexpr int series = 3;  // ||b - K x||^2, ||b||^2, the floor's square
  constexpr double u = std::numeric_limits<double>::epsilon() / 2;
  std::vector<double> partials(series * blocks);
  parallel_for(blocks, rows, [&](std::size_t b) {
    double rr = 0.0, bb = 0.0, ff = 0.0;
    for (std::size_t r = b * block; r < std::min(rows, (b + 1) * block); ++r) {
      const std::size_t i = K.row_element(r);
      if (free[i] != 1) continue;
      // b_i - K_ii x_i + sum_j c_ij x_j, and |b_i| + K_ii |x_i| + sum_j c_ij |x_j|
      double e = rhs[i] - K.diagonal()[r] * x[i], size = std::abs(rhs[i]) + K.diagonal()[r] * std::abs(x[i]);
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(g.neighbor[k]);
        const double coupling[2] = {0.0, c[g.bond[k]]};  // 0 to an imposed neighbour, without a branch
        const double to_unknown = coupling[free[j] == 1];
        e += to_unknown * x[j];
        size += to_unknown * std::abs(x[j]);
      }
      const double terms = static_cast<double>(g.offset[i + 1] - g.offset[i] + 2);
      const double bound = terms * u / (1 - terms * u) * size;
      rr += e * e;
      bb += rhs[i] * rhs[i];
      ff += bound * bound;
    }
    const double sums[series] = {rr, bb, ff};
    for (int q = 0; q < series; ++q) partials[q * blocks + b] = sums[q];
  });
  double total[series];
  K.communicator().ordered_sums(partials.data(), K.partition(), series, total);
  const double b_norm = std::sqrt(total[1]);
  const double scale = b_norm > 0 ? 1.0 / b_norm : 1.0;
  return {std::sqrt(total[0]) * scale, std::sqrt(total[2]) * scale};
}

}  // namespace ohm

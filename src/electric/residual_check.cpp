#include "electric/residual_check.h"

#include <cmath>
#include <limits>

#include "electric/free_row_sums.h"

namespace ohm {

ResidualCheck check_residual(const NetworkLaplacian& K, const std::vector<double>& rhs, const std::vector<double>& x) {
  // Straight from the bond graph: x holds every element the rows reach (the
  // whole vector, or a share's with its ghosts).
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  constexpr double u = std::numeric_limits<double>::epsilon() / 2;
  // ||b - K x||^2, ||b||^2, the floor's square
  const auto total = free_row_sums<3>(K, [&](std::size_t r, std::size_t i, std::array<double, 3>& sums) {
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
    sums[0] += e * e;
    sums[1] += rhs[i] * rhs[i];
    sums[2] += bound * bound;
  });
  const double b_norm = std::sqrt(total[1]);
  const double scale = b_norm > 0 ? 1.0 / b_norm : 1.0;
  return {std::sqrt(total[0]) * scale, std::sqrt(total[2]) * scale};
}

}  // namespace ohm

#include "electric/preconditioner.h"

namespace ohm {

void JacobiPreconditioner::apply(const std::vector<double>& r, std::vector<double>& z) const {
  const std::size_t n = r.size();
  z.resize(n);
  const double* d = inverse_diagonal_.data();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) z[i] = d[i] * r[i];
}

}  // namespace ohm

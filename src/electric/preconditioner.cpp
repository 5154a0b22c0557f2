#include "electric/preconditioner.h"

#include "core/parallel_for.h"

namespace ohm {

void JacobiPreconditioner::apply(const std::vector<double>& r, std::vector<double>& z) const {
  const std::size_t n = r.size();
  z.resize(n);
  const double* d = inverse_diagonal_.data();
  parallel_for(n, [&](std::size_t i) { z[i] = d[i] * r[i]; });
}

}  // namespace ohm

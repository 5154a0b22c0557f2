#include "electric/network_laplacian.h"

namespace ohm {

NetworkLaplacian::NetworkLaplacian(const BondGraph& g, const std::vector<double>& conductance, std::vector<char> free)
    : graph_(g), conductance_(conductance), free_(std::move(free)) {
  const std::size_t n = free_.size();
  diagonal_.assign(n, 0.0);
  coupling_.assign(graph_.neighbor.size(), 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    if (!free_[i]) continue;
    double d = 0.0;
    for (std::int64_t k = graph_.offset[i]; k < graph_.offset[i + 1]; ++k) {
      const double c = conductance_[graph_.bond[k]];
      d += c;
      if (free_[graph_.neighbor[k]]) coupling_[k] = c;
    }
    diagonal_[i] = d;
  }
}

void NetworkLaplacian::apply(const std::vector<double>& x, std::vector<double>& y) const {
  const long n = static_cast<long>(free_.size());
  y.resize(free_.size());
  // Raw pointers, so the compiler keeps them in registers inside the loop.
  const std::int64_t* offset = graph_.offset.data();
  const index_t* neighbor = graph_.neighbor.data();
  const double* coupling = coupling_.data();
  const double* diagonal = diagonal_.data();
  const double* in = x.data();
  double* out = y.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    // Rows of elements that are not free have a zero diagonal and zero
    // couplings, so y is zero there whatever x holds.
    double s = diagonal[i] * in[i];
    for (std::int64_t k = offset[i]; k < offset[i + 1]; ++k) s -= coupling[k] * in[neighbor[k]];
    out[i] = s;
  }
}

Eigen::SparseMatrix<double> NetworkLaplacian::assemble(std::vector<std::int64_t>& compact) const {
  const std::size_t n = free_.size();
  compact.assign(n, -1);
  std::int64_t rows = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (free_[i]) compact[i] = rows++;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(rows) + graph_.neighbor.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!free_[i]) continue;
    entries.emplace_back(compact[i], compact[i], diagonal_[i]);
    for (std::int64_t k = graph_.offset[i]; k < graph_.offset[i + 1]; ++k) {
      const index_t j = graph_.neighbor[k];
      if (free_[j]) entries.emplace_back(compact[i], compact[j], -conductance_[graph_.bond[k]]);
    }
  }
  Eigen::SparseMatrix<double> K(rows, rows);
  K.setFromTriplets(entries.begin(), entries.end());
  return K;
}

}  // namespace ohm

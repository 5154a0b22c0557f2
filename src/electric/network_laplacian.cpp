#include "electric/network_laplacian.h"

#include <algorithm>

namespace ohm {

NetworkLaplacian::NetworkLaplacian(const BondGraph& g, const std::vector<double>& conductance, std::vector<char> free,
                                   const std::vector<double>& shift)
    : graph_(g), conductance_(conductance), free_(std::move(free)) {
  const std::size_t n = free_.size();
  const std::size_t chunks = (n + C - 1) / C;
  diagonal_.assign(n, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    if (!free_[i]) continue;
    double d = shift.empty() ? 0.0 : shift[i];
    for (std::int64_t k = graph_.offset[i]; k < graph_.offset[i + 1]; ++k) d += conductance_[graph_.bond[k]];
    diagonal_[i] = d;
  }
  // Chunk widths (its longest row), then their running sum.
  chunk_start_.assign(chunks + 1, 0);
  for (std::size_t c = 0; c < chunks; ++c) {
    std::int64_t width = 0;
    for (std::size_t i = c * C; i < std::min(n, c * C + C); ++i)
      width = std::max(width, graph_.offset[i + 1] - graph_.offset[i]);
    chunk_start_[c + 1] = chunk_start_[c] + width * static_cast<std::int64_t>(C);
  }
  column_.resize(static_cast<std::size_t>(chunk_start_[chunks]));
  value_.resize(column_.size());
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::int64_t width = (chunk_start_[c + 1] - chunk_start_[c]) / static_cast<std::int64_t>(C);
    for (std::size_t r = 0; r < C; ++r) {
      const std::size_t i = c * C + r;
      for (std::int64_t s = 0; s < width; ++s) {
        const std::size_t e = static_cast<std::size_t>(chunk_start_[c] + s * static_cast<std::int64_t>(C)) + r;
        const std::int64_t k = i < n ? graph_.offset[i] + s : 0;
        if (i < n && k < graph_.offset[i + 1]) {
          const index_t j = graph_.neighbor[k];
          column_[e] = j;
          value_[e] = free_[i] && free_[j] ? conductance_[graph_.bond[k]] : 0.0;
        } else {
          column_[e] = static_cast<index_t>(i < n ? i : c * C);
          value_[e] = 0.0;
        }
      }
    }
  }
}

void NetworkLaplacian::apply(const std::vector<double>& x, std::vector<double>& y) const {
  const std::size_t n = free_.size();
  const long chunks = static_cast<long>(chunk_start_.size()) - 1;
  y.resize(n);
  // Raw pointers, so the compiler keeps them in registers inside the loop.
  const std::int64_t* start = chunk_start_.data();
  const index_t* column = column_.data();
  const double* value = value_.data();
  const double* diagonal = diagonal_.data();
  const double* in = x.data();
  double* out = y.data();
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    // Rows of elements that are not free have a zero diagonal and zero
    // couplings, so y is zero there whatever x holds.
    const std::size_t row0 = static_cast<std::size_t>(c) * C, rows = std::min(C, n - row0);
    double s[C];
    for (std::size_t r = 0; r < C; ++r) s[r] = r < rows ? diagonal[row0 + r] * in[row0 + r] : 0.0;
    for (std::int64_t e = start[c]; e < start[c + 1]; e += static_cast<std::int64_t>(C))
      for (std::size_t r = 0; r < C; ++r) s[r] -= value[e + r] * in[column[e + r]];
    for (std::size_t r = 0; r < rows; ++r) out[row0 + r] = s[r];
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

#pragma once
// Builds a compressed row list in two parallel passes (count, then fill) so
// that the result is identical for any thread count: row i holds what
// partners(i, out) writes to `out`, in that order.
#include <cstdint>
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

template <class Partners>
void build_rows(std::size_t n, Partners&& partners, std::vector<std::int64_t>& offset,
                std::vector<index_t>& entries) {
  offset.assign(n + 1, 0);
#pragma omp parallel
  {
    std::vector<index_t> buffer;
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      partners(i, buffer);
      offset[i + 1] = static_cast<std::int64_t>(buffer.size());
    }
  }
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  entries.resize(static_cast<std::size_t>(offset[n]));
#pragma omp parallel
  {
    std::vector<index_t> buffer;
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      partners(i, buffer);
      std::copy(buffer.begin(), buffer.end(), entries.begin() + offset[i]);
    }
  }
}

}  // namespace ohm

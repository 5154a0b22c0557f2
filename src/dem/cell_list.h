#pragma once
// Uniform-grid cell list: elements binned by position into cubic cells of
// side >= the largest interaction distance, so that every partner of an
// element lies in its own cell or one of the 26 around it. Building it is
// O(N) (counting sort); memory is bounded by a few cells per element.
#include <array>
#include <cstdint>
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

class CellList {
 public:
  // cutoff: largest centre distance at which two elements can interact, m.
  CellList(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
           double cutoff);

  // Calls visit(j) for every element j in the 27 cells around point p
  // (a superset of the elements within `cutoff` of p).
  template <class Visit>
  void for_each_candidate(double px, double py, double pz, Visit&& visit) const {
    const std::array<long, 3> c = cell_of(px, py, pz);
    for (long k = std::max(0L, c[2] - 1); k <= std::min(dims_[2] - 1, c[2] + 1); ++k)
      for (long j = std::max(0L, c[1] - 1); j <= std::min(dims_[1] - 1, c[1] + 1); ++j)
        for (long i = std::max(0L, c[0] - 1); i <= std::min(dims_[0] - 1, c[0] + 1); ++i) {
          const long cell = (k * dims_[1] + j) * dims_[0] + i;
          for (std::int64_t e = start_[cell]; e < start_[cell + 1]; ++e) visit(sorted_[e]);
        }
  }

  double cell_size() const { return cell_size_; }
  std::array<long, 3> dims() const { return dims_; }

 private:
  std::array<long, 3> cell_of(double px, double py, double pz) const;

  double origin_[3] = {0, 0, 0};
  double cell_size_ = 0;
  std::array<long, 3> dims_{1, 1, 1};
  std::vector<std::int64_t> start_;  // CSR over cells
  std::vector<index_t> sorted_;      // element indices grouped by cell, ascending inside a cell
};

}  // namespace ohm

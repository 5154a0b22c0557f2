#pragma once
// K = A^T C A, the weighted graph Laplacian of the network, restricted to
// the free elements (imposed potentials eliminated, floating elements
// dropped), applied straight from the bond graph's CSR adjacency without
// assembling K:
//   (K x)_i = sum_{bonds b of i} c_b (x_i - x_j)   for free i, j free,
// with the fixed neighbours' known potentials moved to the right-hand side.
// The couplings are laid out once in sliced ELLPACK (SELL-C, Kreutzer et
// al., SIAM J. Sci. Comput. 36, 2014): rows in chunks of C = 8, each chunk
// padded to its longest row and stored column by column, so the hot loop
// walks C independent rows in lock step with no per-row loop exit (the
// degree of a packed element varies from 1 to 14, and a per-row CSR loop
// mispredicts its exit at nearly every row). K's values are never summed
// into a sparse matrix. Vectors keep the full element length; entries of
// elements that are not free stay zero. Each row is summed by one thread in
// CSR order: no atomics, and the same result for any thread count.
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "core/bond_graph.h"
#include "electric/linear_operator.h"

namespace ohm {

class NetworkLaplacian final : public LinearOperator {
 public:
  // shift: added to the diagonal of the free rows (C / dt for an implicit
  // heat step), or empty.
  NetworkLaplacian(const BondGraph& g, const std::vector<double>& conductance, std::vector<char> free,
                   const std::vector<double>& shift = {});
  std::size_t size() const override { return free_.size(); }
  void apply(const std::vector<double>& x, std::vector<double>& y) const override;

  const std::vector<char>& free() const { return free_; }
  // Row sums of all conductances at each free element, plus the shift (K's diagonal).
  const std::vector<double>& diagonal() const { return diagonal_; }
  // K's free-free block as a sparse matrix, rows and columns numbered by
  // `compact` (compact[i] = row of free element i, -1 otherwise): for the
  // direct solvers and Eigen's CG.
  Eigen::SparseMatrix<double> assemble(std::vector<std::int64_t>& compact) const;

 private:
  const BondGraph& graph_;
  const std::vector<double>& conductance_;
  std::vector<char> free_;
  std::vector<double> diagonal_;
  // SELL-C layout. Chunk c holds rows [C c, C c + C); its entries start at
  // chunk_start_[c], entry (slot s, row r) at chunk_start_[c] + C s + r.
  // column_ is the neighbour, value_ the bond conductance, zero where the
  // neighbour is not free; padding points at the row itself with value 0.
  static constexpr std::size_t C = 8;
  std::vector<std::int64_t> chunk_start_;
  std::vector<index_t> column_;
  std::vector<double> value_;
};

}  // namespace ohm

#pragma once
// K = A^T C A, the weighted graph Laplacian of the network, restricted to
// the free elements (imposed potentials eliminated, floating elements
// dropped), applied straight from the bond graph's CSR adjacency without
// assembling K:
//   (K x)_i = sum_{bonds b of i} c_b (x_i - x_j)   for free i, j free,
// with the fixed neighbours' known potentials moved to the right-hand side.
// The couplings are laid out once in sliced ELLPACK (SELL-C-sigma, Kreutzer
// et al., SIAM J. Sci. Comput. 36, 2014): rows in chunks of C = 8, each
// chunk padded to its longest row and stored column by column, so the hot
// loop walks C independent rows in lock step with no per-row loop exit (the
// degree of a packed element varies from 1 to 14, and a per-row CSR loop
// mispredicts its exit at nearly every row). Rows are first sorted by
// degree within windows of sigma = 128 consecutive rows, so that a chunk
// holds rows of nearly one length: on the 5000-element packing, chunks of
// 8 consecutive rows stored 1.37 entries per coupling, sorted ones 1.04
// (benchmarks/README.md, "SELL-C-sigma"). A window is 16 chunks of nearby
// elements along the curve, so the gathers stay as local as before. K's
// values are never summed into a sparse matrix. Vectors keep the full
// element length; entries of elements that are not free stay zero. Each row
// is summed by one thread in CSR order, wherever the sort stored it: no
// atomics, the same bits as without the sort, and the same result for any
// thread count.
//
// On several ranks (a distributed communicator) each rank builds only the
// rows it owns (parallel/partition.h), its columns numbered locally: owned
// elements, then ghosts (parallel/halo.h). Vectors are then this rank's
// slice, size() rows long; apply() exchanges the halo, computing the chunks
// that touch no ghost while the messages travel. Every row is summed in the
// same order as on one rank, so the product is the same bit for bit.
//
// On a rank's share of the domain (parallel/subdomain.h) the graph, the
// conductances and the free mask are the share's, in its numbering; the rows
// are its owned elements and vectors are again their slice. Its owned rows
// hold every bond in the whole domain's order, so the product is the same
// bits as the whole domain's; the multigrid's compact numbering is counted
// over the ranks and the ghosts' numbers come from their owners.
#include <Eigen/SparseCore>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/bond_graph.h"
#include "electric/linear_operator.h"
#include "parallel/communicator.h"
#include "parallel/halo.h"
#include "parallel/subdomain.h"

namespace ohm {

class NetworkLaplacian final : public LinearOperator {
 public:
  // shift: added to the diagonal of the free rows (C / dt for an implicit
  // heat step), or empty.
  // communicator: the ranks sharing the rows (one rank by default).
  NetworkLaplacian(const BondGraph& g, const std::vector<double>& conductance, std::vector<char> free,
                   const std::vector<double>& shift = {}, const Communicator& communicator = Communicator::self());
  // On this rank's share: conductance and free (and shift, if any) per bond
  // and element of the share.
  NetworkLaplacian(const Subdomain& share, const std::vector<double>& conductance, std::vector<char> free,
                   const std::vector<double>& shift, const Communicator& communicator);
  std::size_t size() const override { return rows_; }
  void apply(const std::vector<double>& x, std::vector<double>& y) const override;

  // The graph and bond conductances K is built from (another layout of the
  // same couplings: ssor_cg.h).
  const BondGraph& graph() const { return graph_; }
  const std::vector<double>& conductance() const { return conductance_; }
  // Free mask of the graph's elements (all of them; on a share, the share's).
  const std::vector<char>& free() const { return free_; }
  // Local row r is global element first_row() + r, and element
  // row_element(r) of graph() (the same, except on a share).
  std::size_t first_row() const { return first_row_; }
  std::size_t row_element(std::size_t r) const { return graph_first_ + r; }
  bool on_share() const { return share_ != nullptr; }
  const Subdomain* share() const { return share_; }
  // Row sums of all conductances at each free element of this rank's rows,
  // plus the shift (K's diagonal).
  const std::vector<double>& diagonal() const { return diagonal_; }
  // The shift per element of the graph (empty: none), which the diagonal
  // holds with the couplings (a coarse matrix built from the couplings
  // adds it apart, where the two nearly cancel: electric/deflation.h).
  const std::vector<double>& shift() const { return shift_; }
  // Entries the product's layout stores, padding included (builds it).
  std::size_t stored_entries() const;
  bool distributed() const { return halo_ != nullptr; }
  const Communicator& communicator() const { return communicator_; }
  const Partition& partition() const { return partition_; }
  const Halo* halo() const { return halo_.get(); }
  // K's free-free block as a sparse matrix, rows and columns numbered by
  // `compact` (compact[i] = row of free element i, -1 otherwise): for the
  // direct solvers and Eigen's CG. One rank only.
  Eigen::SparseMatrix<double> assemble(std::vector<std::int64_t>& compact) const;

  // This rank's rows of the same free-free block, as CSR in the global
  // compact numbering (free elements numbered in element order, so a rank's
  // rows are the contiguous range [first, first + rows)): what a distributed
  // multigrid setup needs.
  struct CompactRows {
    std::int64_t first = 0, total = 0;         // first row here, rows on all ranks
    std::vector<std::int64_t> compact;          // compact row of each element of graph(), -1 if not free
    std::vector<std::int64_t> offset, column;   // CSR of the rows here
    std::vector<double> value;
  };
  CompactRows compact_rows() const;

 private:
  void apply_chunks(const double* in, double* out, const std::vector<long>* chunks) const;
  void build_layout() const;
  void require_layout() const { std::call_once(layout_built_, [this] { build_layout(); }); }
  void build_diagonal(const std::vector<double>& shift);
  std::vector<double> shift_;

  const BondGraph& graph_;
  const std::vector<double>& conductance_;
  std::vector<char> free_;
  const Communicator& communicator_;
  Partition partition_;
  std::size_t first_row_ = 0, rows_ = 0;
  const Subdomain* share_ = nullptr;
  // Graph element of row 0, and its slot in the vector the product reads
  // (extended_ on several ranks): first_row_ and 0 for the whole domain,
  // the share's first owned element for both on a share.
  std::size_t graph_first_ = 0, row_slot_ = 0;
  std::unique_ptr<Halo> halo_;
  // The layout below is built on the first apply() (build_layout).
  mutable std::once_flag layout_built_;
  mutable std::vector<long> inner_chunks_, halo_chunks_;  // distributed: chunks without / with ghost columns
  mutable std::vector<double> extended_;           // distributed: owned values, then ghosts (a share: in its numbering)
  std::vector<double> diagonal_;
  // SELL-C-sigma layout. Within each window of sigma rows the rows are
  // sorted by their number of couplings, longest first (stable), and cut
  // into chunks of C: chunk c holds the rows chunk_row_[C c .. C c + C)
  // (local rows; a last chunk may hold fewer). Its entries start at
  // chunk_start_[c], entry (slot s, place r) at chunk_start_[c] + C s + r.
  // column_ is the neighbour (its local slot), value_ the bond conductance, zero where the
  // neighbour is not free; padding points at the row itself with value 0.
  static constexpr std::size_t C = 8, sigma = 128;
  // A chunk's width is its first row's degree: the longest only if every
  // chunk lies inside one sorted window.
  static_assert(sigma % C == 0, "a window must hold whole chunks");
  mutable std::vector<index_t> chunk_row_;
  mutable std::vector<std::int64_t> chunk_start_;
  mutable std::vector<index_t> column_;
  mutable std::vector<double> value_;
};

}  // namespace ohm

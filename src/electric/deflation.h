#pragma once
// Deflation of K's smoothest errors, for "deflated-ssor-cg" (ssor_cg.h).
//
// SSOR removes the error that varies from row to row, not the error that
// varies slowly across the domain: that is what the iterations of ssor-cg
// spend themselves on, more of them the more elements there are. Deflation
// takes it out by a small direct solve. With Z the indicator columns of
// aggregates (groups of neighbouring rows, each error that is constant on
// every aggregate lies in Z's range) and the coarse matrix E = Z^T K Z,
// the CG solves the deflated system
//   P K x^ = P b,   P = I - K Z E^-1 Z^T,
// and the answer is x = x^ + Z E^-1 Z^T (b - K x^) (DEF1 in J. M. Tang,
// R. Nabben, C. Vuik, Y. A. Erlangga, J. Sci. Comput. 39 (2009) 340-370;
// after R. A. Nicolaides, SIAM J. Numer. Anal. 24 (1987) 355-365). P K is
// symmetric and positive semi-definite, Z its null space; its residual
// P (b - K x^) is the residual b - K x of the answer, so the tolerance
// holds for the original system. E is summed from positive terms only
// (K Z's entry in a row's own aggregate: its shift and its couplings that
// leave the aggregate), so that it keeps its digits where K is nearly
// singular (an implicit heat step of large dt). Through Eisenstat's trick (ssor_cg.h) a
// product with P K costs one product with K Z, one with its transpose and
// one solve with E more than ssor-cg's: the rows of K Z are K's rows summed
// per aggregate, one to a few entries each.
//
// The aggregates are the cells of a grid over the domain where the caller
// has coordinates (coarse_cells, below: cubes of about `rows` elements;
// solve_electric and the heat conduction give them), the rows of one cell
// one aggregate. Without
// cells they are grown from the graph: the first row without one (in K's
// order) starts an aggregate, which takes the rows its couplings reach
// breadth-first until it has `rows` rows. Cubes deflate better
// (benchmarks/README.md, "Deflation"). The same rows, couplings and cells
// give the same aggregates, and every sum runs in a fixed order, so the
// result is the same bits for any thread count.
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/bond_graph.h"
#include "core/domain.h"
#include "electric/network_laplacian.h"

namespace ohm {

class Deflation {
 public:
  // Rows per aggregate unless told: 256, or elements / 1024 on domains of
  // more than 2^18 elements, so that the coarse system stays near a
  // thousand unknowns (its factorisation grows faster than the domain:
  // 16 550 aggregates of 64 rows on the 10^6 lattice took 0.95 s to set
  // up, 4480 of 256 0.48 s). Measured on the packings and lattices of the
  // paper's cylinder (benchmarks/README.md, "Deflation").
  static constexpr std::size_t default_rows = 256;
  static std::size_t rows_for(std::size_t elements, std::size_t asked = 0) {
    return asked ? asked : std::max(default_rows, elements / 1024);
  }

  // K on one rank or several, on the whole domain or on the ranks' shares
  // of it (there cells are needed: coarse_cells of the share); row_at[a]:
  // K's local row at position a (the sweep order), which numbers every
  // vector below. Rows outside the system (not free, or with no diagonal)
  // belong to no aggregate. cells: one per element of K's graph
  // (coarse_cells), or null.
  //
  // On several ranks the aggregates are numbered as on one rank (a cell by
  // its first row, the least over the ranks), each rank keeps its own
  // rows' part of Z and K Z, and E's entries and Z^T v are the ranks'
  // parts summed in rank order (a gather), so every rank holds the same E
  // and the same coarse solutions. The sums are taken in another order
  // than on one rank, so the answer agrees with one rank's to the
  // tolerance, as ssor-cg's does; on the shares it is the bits of the
  // whole domain's rows on the same ranks.
  Deflation(const NetworkLaplacian& K, const std::vector<index_t>& row_at, std::size_t rows = default_rows,
            const std::vector<std::int32_t>* cells = nullptr);

  std::size_t aggregates() const { return member_start_.size() - 1; }
  // Entries of K Z (each is stored twice: by position and by aggregate).
  std::size_t entries() const { return column_position_.size(); }

  // (On several ranks every rank calls these two together: they sum over the ranks.)
  // y = E^-1 (K Z)^T v: the coarse solution of the part of K v that P removes.
  void coarse_of_product(const double* v, std::vector<double>& y) const;
  // y = E^-1 Z^T v.
  void coarse_of(const double* v, std::vector<double>& y) const;
  // out[a] = (K Z y)_a.
  void product(const std::vector<double>& y, double* out) const;
  // x += Z y.
  void add_prolonged(const std::vector<double>& y, double* x) const;

 private:
  // y = E^-1 y, y first summed over the ranks (each rank's part).
  void solve_coarse(std::vector<double>& y) const;

  const Communicator& ranks_;
  // Several ranks: the aggregates this rank's sums reach, and every rank's
  // list in rank order (how the gathered parts line up).
  std::vector<std::int64_t> reached_, reached_by_all_;

  // The aggregates' positions (their rows in increasing order).
  std::vector<std::int64_t> member_start_;
  std::vector<index_t> member_;
  std::vector<index_t> aggregate_of_;  // per position, -1 outside the system
  // K Z by aggregate (column_start_, column_position_, column_value_).
  std::vector<std::int64_t> column_start_;
  std::vector<index_t> column_position_;
  std::vector<double> column_value_;
  // K Z by position for the product: each row's first two entries side by
  // side, then the rows with more (their positions and further entries, as
  // CSR). A loop over each row's own count mispredicted its exit at nearly
  // every row, and rows grouped by their count were written out of order.
  std::vector<index_t> paired_aggregate_, more_position_, more_aggregate_;
  std::vector<double> paired_value_, more_value_;
  std::vector<std::int64_t> more_start_;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> coarse_;  // E = Z^T K Z
};

// One cell per element of d: cubes of edge 2 r (rows)^(1/3), r the mean
// radius (about `rows` elements each in a dense packing or a lattice; rows
// 0: Deflation::rows_for the element count), numbered as the elements
// meet them. The mean is summed exactly (in fixed point), so the cubes
// are the same whatever the elements' numbering.
std::vector<std::int32_t> coarse_cells(const Domain& d, std::size_t rows);
// The same cells on a rank's share of the domain (parallel/subdomain.h),
// one per element it holds, ghosts included, numbered as on the whole
// domain: the grid's corner, extent and mean radius are taken over all
// the ranks, exactly (largest values and integer sums), so the edge is the
// whole domain's to the bit. Every rank calls it together.
std::vector<std::int32_t> coarse_cells(const Subdomain& share, std::size_t rows, const Communicator& ranks);

}  // namespace ohm

#include "electric/network_laplacian.h"

#include <algorithm>
#include <bit>
#include <stdexcept>

#include "core/error.h"
#include "core/parallel_for.h"

namespace ohm {

namespace {
// What every rank must agree on before a distributed operator is built: the
// graph's size and the conductances, bit for bit (FNV-1a over their bits).
std::uint64_t fingerprint(const BondGraph& g, const std::vector<double>& conductance, const std::vector<char>& free) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) {
    h ^= v;
    h *= 1099511628211ull;
  };
  mix(free.size());
  mix(g.bond_count());
  for (double c : conductance) mix(std::bit_cast<std::uint64_t>(c));
  for (char f : free) mix(static_cast<std::uint64_t>(f));
  return h;
}
}  // namespace

NetworkLaplacian::NetworkLaplacian(const BondGraph& g, const std::vector<double>& conductance, std::vector<char> free,
                                   const std::vector<double>& shift, const Communicator& communicator)
    : graph_(g), conductance_(conductance), free_(std::move(free)), communicator_(communicator) {
  const std::size_t n = free_.size();
  partition_ = communicator.partition(n);
  first_row_ = graph_first_ = partition_.begin(communicator.rank());
  rows_ = partition_.count(communicator.rank());
  if (communicator.distributed()) {
    communicator.check_same(fingerprint(g, conductance, free_), "the network (element count, bonds, conductances)");
    halo_ = std::make_unique<Halo>(g, partition_, communicator);
    extended_.assign(halo_->owned() + halo_->ghosts(), 0.0);
  }
  build_diagonal(shift);
}

NetworkLaplacian::NetworkLaplacian(const Subdomain& share, const std::vector<double>& conductance,
                                   std::vector<char> free, const std::vector<double>& shift,
                                   const Communicator& communicator)
    : graph_(share.domain.bonds), conductance_(conductance), free_(std::move(free)), communicator_(communicator),
      share_(&share) {
  const std::size_t n = share.element.size();
  if (free_.size() != n || conductance.size() != graph_.bond_count() || (!shift.empty() && shift.size() != n))
    throw InputError("network on a share: " + std::to_string(free_.size()) + " free flags and " +
                     std::to_string(conductance.size()) + " conductances for " + std::to_string(n) +
                     " elements and " + std::to_string(graph_.bond_count()) + " bonds");
  share.require_rank(communicator.rank(), communicator.size(), "network on a share");
  partition_ = share.partition;
  communicator.check_same(partition_.start.back(), "the domain's element count");
  first_row_ = partition_.begin(share.rank);
  rows_ = share.owned();
  graph_first_ = row_slot_ = share.owned_begin;
  if (communicator.distributed()) {
    halo_ = std::make_unique<Halo>(share, communicator);
    extended_.assign(n, 0.0);
  }
  build_diagonal(shift);
}

void NetworkLaplacian::build_diagonal(const std::vector<double>& shift) {
  shift_ = shift;
  diagonal_.assign(rows_, 0.0);
  parallel_for(rows_, [&](std::size_t r) {
    const std::size_t i = graph_first_ + r;
    if (!free_[i]) return;
    double d = shift.empty() ? 0.0 : shift[i];
    for (std::int64_t k = graph_.offset[i]; k < graph_.offset[i + 1]; ++k) d += conductance_[graph_.bond[k]];
    diagonal_[r] = d;
  });
  // The sliced-ELLPACK layout waits for the first product: a solver that
  // never applies K (ssor-cg keeps its own layout) does not pay for it.
}

// Lays out the couplings in sliced ELLPACK (once, on the first product).
void NetworkLaplacian::build_layout() const {
  // Slot of graph element j in the vector the product reads (serial and
  // on a share: j itself).
  auto slot = [&](index_t j) -> index_t {
    return halo_ && !share_ ? static_cast<index_t>(halo_->local(j)) : j;
  };
  const std::size_t chunks = (rows_ + C - 1) / C;
  auto degree = [&](std::size_t row) { return graph_.offset[graph_first_ + row + 1] - graph_.offset[graph_first_ + row]; };
  // Each window's rows, longest first; a stable sort, so the layout is one
  // function of the graph.
  chunk_row_.resize(rows_);
  for (std::size_t r = 0; r < rows_; ++r) chunk_row_[r] = static_cast<index_t>(r);
  parallel_for((rows_ + sigma - 1) / sigma, rows_, [&](std::size_t window) {
    const auto first = chunk_row_.begin() + static_cast<std::ptrdiff_t>(window * sigma);
    const auto last = chunk_row_.begin() + static_cast<std::ptrdiff_t>(std::min(rows_, window * sigma + sigma));
    std::stable_sort(first, last, [&](index_t a, index_t b) {
      return degree(static_cast<std::size_t>(a)) > degree(static_cast<std::size_t>(b));
    });
  });
  // Chunk widths (its longest row: the first), then their running sum.
  chunk_start_.assign(chunks + 1, 0);
  for (std::size_t c = 0; c < chunks; ++c)
    chunk_start_[c + 1] = chunk_start_[c] + degree(static_cast<std::size_t>(chunk_row_[c * C])) * static_cast<std::int64_t>(C);
  column_.resize(static_cast<std::size_t>(chunk_start_[chunks]));
  value_.resize(column_.size());
  std::vector<char> touches_ghost(chunks, 0);
  parallel_for(chunks, rows_, [&](std::size_t c) {
    const std::int64_t width = (chunk_start_[c + 1] - chunk_start_[c]) / static_cast<std::int64_t>(C);
    for (std::size_t r = 0; r < C; ++r) {
      const bool held = c * C + r < rows_;  // a place of the last chunk may hold no row
      const std::size_t local_row = static_cast<std::size_t>(chunk_row_[held ? c * C + r : c * C]);
      const std::size_t i = graph_first_ + local_row;
      for (std::int64_t s = 0; s < width; ++s) {
        const std::size_t e = static_cast<std::size_t>(chunk_start_[c] + s * static_cast<std::int64_t>(C)) + r;
        const std::int64_t k = graph_.offset[i] + s;
        if (held && k < graph_.offset[i + 1]) {
          const index_t j = graph_.neighbor[k];
          column_[e] = slot(j);
          value_[e] = free_[i] && free_[j] ? conductance_[graph_.bond[k]] : 0.0;
          const auto column = static_cast<std::size_t>(column_[e]);
          if (column < row_slot_ || column >= row_slot_ + rows_) touches_ghost[c] = 1;
        } else {
          column_[e] = static_cast<index_t>(row_slot_ + local_row);
          value_[e] = 0.0;
        }
      }
    }
  });
  if (halo_)
    for (std::size_t c = 0; c < chunks; ++c) (touches_ghost[c] ? halo_chunks_ : inner_chunks_).push_back(static_cast<long>(c));
}

// y = K x over the chunks listed, or over all of them (chunks == nullptr).
void NetworkLaplacian::apply_chunks(const double* in, double* out, const std::vector<long>* chunks) const {
  const long count = chunks ? static_cast<long>(chunks->size()) : static_cast<long>(chunk_start_.size()) - 1;
  // Raw pointers, so the compiler keeps them in registers inside the loop.
  const std::int64_t* start = chunk_start_.data();
  const index_t* column = column_.data();
  const double* value = value_.data();
  const double* diagonal = diagonal_.data();
  const long* list = chunks ? chunks->data() : nullptr;
  const index_t* chunk_row = chunk_row_.data();
  const std::size_t n = rows_;
  const double* own = in + row_slot_;  // row r's own value
  parallel_for(static_cast<std::size_t>(count), static_cast<std::size_t>(count) * C, [&](std::size_t k) {
    const long c = list ? list[k] : static_cast<long>(k);
    // Rows of elements that are not free have a zero diagonal and zero
    // couplings, so y is zero there whatever x holds.
    const std::size_t place0 = static_cast<std::size_t>(c) * C, rows = std::min(C, n - place0);
    const index_t* row = chunk_row + place0;
    double s[C];
    for (std::size_t r = 0; r < C; ++r) s[r] = r < rows ? diagonal[row[r]] * own[row[r]] : 0.0;
    for (std::int64_t e = start[c]; e < start[c + 1]; e += static_cast<std::int64_t>(C))
      for (std::size_t r = 0; r < C; ++r) s[r] -= value[e + r] * in[column[e + r]];
    for (std::size_t r = 0; r < rows; ++r) out[row[r]] = s[r];
  });
}

std::size_t NetworkLaplacian::stored_entries() const {
  require_layout();
  return column_.size();
}

void NetworkLaplacian::apply(const std::vector<double>& x, std::vector<double>& y) const {
  require_layout();
  y.resize(rows_);
  if (!halo_) {
    apply_chunks(x.data(), y.data(), nullptr);
    return;
  }
  std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(rows_),
            extended_.begin() + static_cast<std::ptrdiff_t>(row_slot_));
  halo_->begin_exchange(extended_);
  apply_chunks(extended_.data(), y.data(), &inner_chunks_);
  halo_->finish_exchange(extended_);
  apply_chunks(extended_.data(), y.data(), &halo_chunks_);
}

NetworkLaplacian::CompactRows NetworkLaplacian::compact_rows() const {
  CompactRows out;
  const std::size_t n = free_.size();
  out.compact.assign(n, -1);
  if (!share_) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!free_[i]) continue;
      if (i < first_row_) ++out.first;
      out.compact[i] = out.total++;
    }
  } else {
    // A share: its own free elements numbered after those of the ranks
    // before it (each rank's count gathered), the ghosts' numbers from
    // their owners.
    std::int64_t own = 0;
    for (std::size_t r = 0; r < rows_; ++r) own += free_[graph_first_ + r];
    const std::vector<std::int64_t> counts = communicator_.concatenate(std::vector<std::int64_t>{own});
    for (int q = 0; q < static_cast<int>(counts.size()); ++q) {
      if (q < communicator_.rank()) out.first += counts[q];
      out.total += counts[q];
    }
    std::vector<double> number(n, -1.0);  // exact as doubles below 2^53
    std::int64_t next = out.first;
    for (std::size_t r = 0; r < rows_; ++r)
      if (free_[graph_first_ + r]) number[graph_first_ + r] = static_cast<double>(next++);
    if (halo_) {
      halo_->begin_exchange(number);
      halo_->finish_exchange(number);
    }
    for (std::size_t i = 0; i < n; ++i) out.compact[i] = free_[i] ? static_cast<std::int64_t>(number[i]) : -1;
  }
  out.offset.push_back(0);
  for (std::size_t r = 0; r < rows_; ++r) {
    const std::size_t i = graph_first_ + r;
    if (!free_[i]) continue;
    out.column.push_back(out.compact[i]);
    out.value.push_back(diagonal_[r]);
    for (std::int64_t k = graph_.offset[i]; k < graph_.offset[i + 1]; ++k) {
      const index_t j = graph_.neighbor[k];
      if (!free_[j]) continue;
      out.column.push_back(out.compact[j]);
      out.value.push_back(-conductance_[graph_.bond[k]]);
    }
    out.offset.push_back(static_cast<std::int64_t>(out.column.size()));
  }
  return out;
}

Eigen::SparseMatrix<double> NetworkLaplacian::assemble(std::vector<std::int64_t>& compact) const {
  if (halo_)
    throw InputError("the assembled matrix (direct solvers, eigen-cg) is built on one rank only; with " +
                     std::to_string(communicator_.size()) + " ranks use \"cg\", \"ssor-cg\", \"deflated-ssor-cg\" or \"amg-cg\"");
  // One rank holds every row: the CSR of compact_rows() is the whole block.
  CompactRows rows = compact_rows();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(rows.column.size());
  for (std::size_t r = 0; r + 1 < rows.offset.size(); ++r)
    for (std::int64_t k = rows.offset[r]; k < rows.offset[r + 1]; ++k)
      entries.emplace_back(static_cast<std::int64_t>(r), rows.column[k], rows.value[k]);
  Eigen::SparseMatrix<double> K(rows.total, rows.total);
  K.setFromTriplets(entries.begin(), entries.end());
  compact = std::move(rows.compact);
  return K;
}

}  // namespace ohm

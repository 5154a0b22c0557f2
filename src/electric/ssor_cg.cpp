#include "electric/ssor_cg.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/error.h"
#include "core/parallel_for.h"
#include "electric/free_row_sums.h"

namespace ohm {

namespace {
// Calls f with the head length as a compile-time constant, so that the head
// loop is unrolled.
template <class F>
void with_head_length(std::size_t head, F&& f) {
  switch (head) {
    case 1: return f(std::integral_constant<std::size_t, 1>{});
    case 2: return f(std::integral_constant<std::size_t, 2>{});
    case 3: return f(std::integral_constant<std::size_t, 3>{});
    case 4: return f(std::integral_constant<std::size_t, 4>{});
    case 5: return f(std::integral_constant<std::size_t, 5>{});
    default: return f(std::integral_constant<std::size_t, 6>{});
  }
}

// The rows of each block in the order the sweeps take them: by level, ties
// in row order (a stable counting sort, one pass; a level range far wider
// than the block falls back to a stable sort). row[k] is the local row
// swept k-th.
std::vector<index_t> sweep_rows(const std::vector<std::int32_t>& levels, std::size_t g0,
                                const std::vector<std::size_t>& block_first) {
  std::vector<index_t> row(block_first.back());
  std::vector<std::size_t> count;
  for (std::size_t block = 0; block + 1 < block_first.size(); ++block) {
    const std::size_t begin = block_first[block], end = block_first[block + 1];
    if (begin == end) continue;
    auto level = [&](std::size_t r) { return static_cast<std::int64_t>(levels[g0 + r]); };
    std::int64_t low = level(begin), high = low;
    for (std::size_t r = begin; r < end; ++r) low = std::min(low, level(r)), high = std::max(high, level(r));
    if (static_cast<std::uint64_t>(high - low) > 4 * (end - begin) + 1024) {
      std::iota(row.begin() + static_cast<std::ptrdiff_t>(begin), row.begin() + static_cast<std::ptrdiff_t>(end),
                static_cast<index_t>(begin));
      std::stable_sort(row.begin() + static_cast<std::ptrdiff_t>(begin), row.begin() + static_cast<std::ptrdiff_t>(end),
                       [&](index_t a, index_t b) { return level(a) < level(b); });
      continue;
    }
    count.assign(static_cast<std::size_t>(high - low) + 2, 0);
    for (std::size_t r = begin; r < end; ++r) ++count[static_cast<std::size_t>(level(r) - low) + 1];
    for (std::size_t l = 1; l < count.size(); ++l) count[l] += count[l - 1];
    for (std::size_t r = begin; r < end; ++r)
      row[begin + count[static_cast<std::size_t>(level(r) - low)]++] = static_cast<index_t>(r);
  }
  return row;
}
}  // namespace

// The split of K's couplings into the sweeps' parts, rows in sweep order
// (permuted: compared by sweep position, else by row).
template <bool permuted>
void SsorSystem::split_couplings(const NetworkLaplacian& K, std::size_t head, std::size_t g0,
                                 const std::vector<index_t>& sweep_position) {
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  // Which kind the coupling k of global row i (in the block of global rows
  // [begin, end)) is: 0 lower, 1 upper (swept before or after row i), 2
  // between blocks (or ranks), 3 not a coupling of the system. Without
  // branches: j before i is a coin toss, and mispredicting it made this
  // set-up as slow as five iterations.
  const index_t* neighbor = g.neighbor.data();
  const index_t* bond = g.bond.data();
  const double* conductance_of = c.data();
  const char* is_free = free.data();
  const index_t* position = sweep_position.data();
  auto kind = [=](std::size_t i, std::int64_t k, std::size_t begin, std::size_t end) {
    const auto j = static_cast<std::size_t>(neighbor[k]);
    const bool coupled = is_free[i] & is_free[j] & (conductance_of[bond[k]] != 0.0);
    const bool outside = (j < begin) | (j >= end);
    int inside;
    if constexpr (permuted) {
      const std::size_t j_here = outside ? i : j;  // a row of this block, whose position exists
      inside = position[j_here - g0] > position[i - g0] ? 1 : 0;
    } else {
      inside = j > i ? 1 : 0;
    }
    const int part = outside ? 2 : inside;
    return coupled ? part : 3;
  };
  counts_.assign(n_, RowCounts{});
  // A row whose bonds are all couplings within its block is plain: its
  // neighbours are sorted (BondGraph), so its lower couplings are its first
  // `lower` bonds and its upper ones the rest, copied below without sorting
  // each bond into its kind (5000 packed elements: this set-up in 185 us
  // against 220). Rows next to imposed potentials, block and rank edges are
  // not: -1. Swept out of row order, no row is plain: each bond's kind is
  // kept from this pass for the copy instead (5000 packed elements: the
  // set-up in 320 us against 350 computing it again).
  std::vector<std::int16_t> plain_lower(n_, -1);
  const std::int64_t first_bond = g.offset[g0];
  std::vector<std::uint8_t> kept_kind(permuted ? static_cast<std::size_t>(g.offset[g0 + n_] - first_bond) : 0);
  for (std::size_t block = 0; block < blocks(); ++block) {
    const std::size_t begin = g0 + block_first_[block], end = g0 + block_first_[block + 1];
    parallel_for(end - begin, [&](std::size_t r) {
      const std::size_t i = begin + r;  // in row order, each row's counts where it is swept
      std::uint64_t packed = 0;  // four 16-bit counters, one per kind
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const int p = kind(i, k, begin, end);
        if constexpr (permuted) kept_kind[static_cast<std::size_t>(k - first_bond)] = static_cast<std::uint8_t>(p);
        packed += std::uint64_t{1} << (16 * p);
      }
      const std::size_t at = static_cast<std::size_t>(position[i - g0]);
      counts_[at] = {static_cast<std::uint16_t>(packed), static_cast<std::uint16_t>(packed >> 16),
                     static_cast<std::uint16_t>(packed >> 32)};
      if (!permuted && (packed >> 32) == 0 && g.offset[i + 1] > g.offset[i])
        plain_lower[at] = static_cast<std::int16_t>(packed & 0xffff);
    });
  }
  head_slots_ = head ? head : choose_head_length(counts_);
  for (RowCounts& r : counts_) {  // from here on, the couplings beyond the head
    r.lower = static_cast<std::uint16_t>(r.lower > head_slots_ ? r.lower - head_slots_ : 0);
    r.upper = static_cast<std::uint16_t>(r.upper > head_slots_ ? r.upper - head_slots_ : 0);
  }
  // Each block's first entry of each kind (a running sum over the rows).
  Couplings* parts[3] = {&lower_, &upper_, &between_};
  for (Couplings* part : parts) part->block_start.assign(blocks() + 1, 0);
  std::int64_t total[3] = {0, 0, 0};
  for (std::size_t block = 0; block < blocks(); ++block) {
    for (int p = 0; p < 3; ++p) parts[p]->block_start[block] = total[p];
    for (std::size_t r = block_first_[block]; r < block_first_[block + 1]; ++r) {
      total[0] += static_cast<std::int64_t>(head_slots_) + counts_[r].lower;
      total[1] += static_cast<std::int64_t>(head_slots_) + counts_[r].upper;
      total[2] += counts_[r].between;
    }
  }
  for (int p = 0; p < 3; ++p) {
    parts[p]->block_start[blocks()] = total[p];
    parts[p]->column.resize(static_cast<std::size_t>(total[p]));
    parts[p]->conductance.resize(static_cast<std::size_t>(total[p]));
  }
  // Columns are local: sweep positions of this rank's rows for the sweeps'
  // own couplings, and on several ranks for those between blocks the slot
  // in exchanged_t_ (this rank's rows, then ghosts; on a share, its element
  // in the share).
  auto slot = [&](index_t j) { return static_cast<index_t>(halo_ ? halo_->local(j) : j); };
  scaled_diagonal_.assign(n_, 0.0);
  inverse_scaled_.assign(n_, 0.0);
  diagonal_shift_.assign(n_, 0.0);
  const double* diagonal = K.diagonal().data();
  parallel_for(blocks(), n_, [&](std::size_t block) {
    // Destinations by kind; kind 3 (not a coupling) writes into a scratch
    // slot and does not advance, so the loop has no branch on the kind.
    index_t scratch_column = 0;
    double scratch_conductance = 0.0;
    index_t* column[4] = {lower_.column.data(), upper_.column.data(), between_.column.data(), &scratch_column};
    double* conductance[4] = {lower_.conductance.data(), upper_.conductance.data(), between_.conductance.data(),
                              &scratch_conductance};
    std::int64_t next[4] = {lower_.block_start[block], upper_.block_start[block], between_.block_start[block], 0};
    const std::size_t begin = g0 + block_first_[block], end = g0 + block_first_[block + 1];
    // Padding reads the row each sweep writes first: the block's first row
    // going forward, its last going back. Those rows have no couplings of
    // that kind; each sweep writes 0 into that row's slot before it starts,
    // so their own padding reads 0, and every later row a written value.
    const index_t pad_column[2] = {static_cast<index_t>(block_first_[block]),
                                   static_cast<index_t>(block_first_[block + 1] - 1)};
    // Any other row: each bond sorted into its kind.
    auto copy_sorted = [&](std::size_t i) {
      // Every row has a head: pad it first, its couplings then overwrite
      // the padding (without a loop that exits at the row's count).
      const std::int64_t row_start[2] = {next[0], next[1]};
      for (int p = 0; p < 2; ++p)
        for (std::size_t h = 0; h < head_slots_; ++h) {
          column[p][next[p] + static_cast<std::int64_t>(h)] = pad_column[p];
          conductance[p][next[p] + static_cast<std::int64_t>(h)] = 0.0;
        }
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {  // CSR order inside each kind
        int p;
        if constexpr (permuted)
          p = kept_kind[static_cast<std::size_t>(k - first_bond)];
        else
          p = kind(i, k, begin, end);
        const index_t j = neighbor[k];
        // A row of this rank (p < 2, or p = 2 on one rank) by its sweep
        // position; kind 3 reads row i's, whose position exists.
        index_t own;
        if constexpr (permuted)
          own = position[p < 2 || (p == 2 && !halo_) ? static_cast<std::size_t>(j) - g0 : i - g0];
        else
          own = static_cast<index_t>(static_cast<std::size_t>(j) - g0);
        column[p][next[p]] = p == 2 && halo_ ? (on_share_ ? j : slot(j)) : own;
        conductance[p][next[p]] = conductance_of[bond[k]];
        next[p] += p < 3;
      }
      for (int p = 0; p < 2; ++p) next[p] = std::max(next[p], row_start[p] + static_cast<std::int64_t>(head_slots_));
    };
    // A plain row's m couplings of one kind from bond `from` on: the head
    // (its first m, then padding) in a loop of fixed length, the rest after.
    auto copy_plain = [&](int p, std::int64_t from, std::int64_t m, std::int64_t any_bond) {
      index_t* to_column = column[p] + next[p];
      double* to_conductance = conductance[p] + next[p];
      for (std::int64_t h = 0; h < static_cast<std::int64_t>(head_slots_); ++h) {
        // Without branches (h < m changes from row to row): a padding slot
        // reads a bond that exists and keeps none of it.
        const std::int64_t real = h < m;
        const std::int64_t k = real * (from + h) + (1 - real) * any_bond;
        const auto column_k = static_cast<index_t>(static_cast<std::size_t>(neighbor[k]) - g0);
        to_column[h] = static_cast<index_t>(pad_column[p] + real * (column_k - pad_column[p]));
        to_conductance[h] = static_cast<double>(real) * conductance_of[bond[k]];
      }
      for (std::int64_t h = static_cast<std::int64_t>(head_slots_); h < m; ++h) {
        to_column[h] = static_cast<index_t>(static_cast<std::size_t>(neighbor[from + h]) - g0);
        to_conductance[h] = conductance_of[bond[from + h]];
      }
      next[p] += std::max(m, static_cast<std::int64_t>(head_slots_));
    };
    for (std::size_t at = block_first_[block]; at < block_first_[block + 1]; ++at) {  // in sweep order
      const std::size_t i = g0 + static_cast<std::size_t>(sweep_row_[at]);
      const std::int64_t lower_count = plain_lower[at];
      if (lower_count >= 0) {
        const std::int64_t k0 = g.offset[i], k1 = g.offset[i + 1];
        copy_plain(0, k0, lower_count, k0);
        copy_plain(1, k0 + lower_count, k1 - k0 - lower_count, k0);
      } else {
        copy_sorted(i);
      }
      const double d = diagonal[i - g0];
      if (free[i] && d > 0.0) {
        scaled_diagonal_[at] = d / omega_;
        inverse_scaled_[at] = omega_ / d;
        diagonal_shift_[at] = d - 2.0 * scaled_diagonal_[at];
      }
    }
  });
}

SsorSystem::SsorSystem(const NetworkLaplacian& K, double omega, std::size_t block_rows, std::size_t head,
                       const std::vector<std::int32_t>* levels)
    : n_(K.size()), omega_(omega), halo_(K.halo()) {
  block_rows = std::max<std::size_t>(1, block_rows);
  if (!(omega > 0.0 && omega < 2.0))
    throw InputError("ssor-cg: relaxation = " + number_text(omega) + " is outside (0, 2), where SSOR converges");
  static_assert(max_head_length == 6, "with_head_length has a case for each length");
  if (head > max_head_length) throw std::logic_error("SsorSystem: a head of " + std::to_string(head) + " couplings");
  const std::vector<char>& free = K.free();
  const std::size_t first = K.first_row();  // global index of local row 0
  const std::size_t g0 = K.row_element(0);  // its element in K's graph (first, except on a share)
  on_share_ = K.on_share();
  // This rank's rows cut at the global multiples of block_rows.
  block_first_.push_back(0);
  for (std::size_t i = (first / block_rows + 1) * block_rows; i < first + n_; i += block_rows)
    block_first_.push_back(i - first);
  block_first_.push_back(n_);
  if (n_ == 0) block_first_.assign(1, 0);  // a rank with no rows has no block
  if (levels && levels->size() != free.size())
    throw std::logic_error("SsorSystem: " + std::to_string(levels->size()) + " sweep levels for " +
                           std::to_string(free.size()) + " elements");
  // The order of the sweeps inside each block: by level where levels are
  // given, else (or where they change nothing) the rows' own.
  if (levels) sweep_row_ = sweep_rows(*levels, g0, block_first_);
  permuted_ = false;
  for (std::size_t k = 0; k < sweep_row_.size(); ++k) permuted_ |= sweep_row_[k] != static_cast<index_t>(k);
  if (!permuted_) {
    sweep_row_.resize(n_);
    std::iota(sweep_row_.begin(), sweep_row_.end(), index_t{0});
  }
  std::vector<index_t> sweep_position(n_);  // where local row r is swept
  for (std::size_t at = 0; at < n_; ++at)
    sweep_position[static_cast<std::size_t>(sweep_row_[at])] = static_cast<index_t>(at);
  if (permuted_)
    split_couplings<true>(K, head, g0, sweep_position);
  else
    split_couplings<false>(K, head, g0, sweep_position);
  // On several ranks the couplings between blocks read t in K's numbering
  // (this rank's rows from exchange_slot_, then its ghosts), where the halo
  // exchanges it.
  if (halo_) {
    exchange_slot_ = on_share_ ? g0 : 0;
    exchanged_t_.assign(on_share_ ? free.size() : n_ + halo_->ghosts(), 0.0);
  }
  t_.assign(n_, 0.0);
  y_.assign(n_, 0.0);
}

// The sweeps take raw pointers first, so that the compiler keeps them in
// registers inside the loops (through `this` it reloads them at every
// coupling: 1.6 times slower). Each walks its block's rows in order (the
// backward sweep in reverse) with a running entry index per kind.
struct SsorSystem::Rows {
  struct Part {
    const index_t* column;
    const double* conductance;
    const std::int64_t* block_start;
  };
  Part lower, upper, between;
  const RowCounts* counts;
  const double *scaled, *inverse, *shift;
  const std::size_t* block_first;
  std::size_t first(std::size_t block) const { return block_first[block]; }
  std::size_t last(std::size_t block) const { return block_first[block + 1]; }
};

SsorSystem::Rows SsorSystem::rows() const {
  auto part = [](const Couplings& c) {
    return Rows::Part{c.column.data(), c.conductance.data(), c.block_start.data()};
  };
  return {part(lower_),      part(upper_),          part(between_),          counts_.data(),
          scaled_diagonal_.data(), inverse_scaled_.data(), diagonal_shift_.data(), block_first_.data()};
}

void SsorSystem::to_sweep_order(const std::vector<double>& local, std::vector<double>& swept) const {
  swept.resize(n_);
  for (std::size_t at = 0; at < n_; ++at) swept[at] = local[static_cast<std::size_t>(sweep_row_[at])];
}

void SsorSystem::from_sweep_order(const double* swept, double* local) const {
  for (std::size_t at = 0; at < n_; ++at) local[static_cast<std::size_t>(sweep_row_[at])] = swept[at];
}

void SsorSystem::forward_sweep(const std::vector<double>& b, std::vector<double>& b_hat) const {
  if (&b == &b_hat) throw std::logic_error("SsorSystem::forward_sweep: the output must not be the input");
  b_hat.resize(n_);
  const Rows k = rows();
  std::vector<double> swept;
  if (permuted_) to_sweep_order(b, swept);
  const double* in = permuted_ ? swept.data() : b.data();
  double* y = b_hat.data();
  with_head_length(head_slots_, [&](auto head) {
    parallel_for(blocks(), n_, [&](std::size_t block) {
      std::int64_t e = k.lower.block_start[block];
      if (k.last(block) > k.first(block)) y[k.first(block)] = 0.0;  // what the first row's padding reads
      for (std::size_t i = k.first(block); i < k.last(block); ++i) {
        double s = in[i];
        for (std::size_t h = 0; h < head; ++h) s += k.lower.conductance[e + h] * y[k.lower.column[e + h]];
        e += head;
        for (const std::int64_t end = e + k.counts[i].lower; e < end; ++e) s += k.lower.conductance[e] * y[k.lower.column[e]];
        y[i] = s * k.inverse[i];
      }
    });
  });
}

void SsorSystem::backward_sweep(const std::vector<double>& x_hat, std::vector<double>& x) const {
  if (&x_hat == &x) throw std::logic_error("SsorSystem::backward_sweep: the output must not be the input");
  if (x.size() < n_) x.resize(n_);
  if (!permuted_) return backward_rows(x_hat.data(), x.data(), nullptr, nullptr);
  std::vector<double> swept(n_);
  backward_rows(x_hat.data(), swept.data(), nullptr, nullptr);
  from_sweep_order(swept.data(), x.data());
}

void SsorSystem::backward_rows(const double* in, double* t, const DirectionPasses* passes, double* p) const {
  const Rows k = rows();
  auto sweep = [&]<std::size_t head, bool update>(std::size_t block) {
    std::int64_t e = k.upper.block_start[block + 1];
    if (k.last(block) > k.first(block)) t[k.last(block) - 1] = 0.0;  // what the last row's padding reads
    for (std::size_t i = k.last(block); i-- > k.first(block);) {
      double s;
      if constexpr (update) {  // the CG's x += alpha p, p = d r + beta p, as it makes them apart
        const double pi = p[i];
        passes->x[i] += passes->alpha * pi;
        s = passes->d[i] * passes->r[i] + passes->beta * pi;
        p[i] = s;
      } else {
        s = in[i];
      }
      for (const std::int64_t begin = e - k.counts[i].upper; e > begin;) {  // the row in reverse
        --e;
        s += k.upper.conductance[e] * t[k.upper.column[e]];
      }
      e -= head;
      for (std::size_t h = head; h-- > 0;) s += k.upper.conductance[e + h] * t[k.upper.column[e + h]];
      t[i] = s * k.inverse[i];
    }
  };
  with_head_length(head_slots_, [&](auto head) {
    if (passes && passes->pending)
      parallel_for(blocks(), n_, [&](std::size_t block) { sweep.template operator()<head, true>(block); });
    else
      parallel_for(blocks(), n_, [&](std::size_t block) { sweep.template operator()<head, false>(block); });
  });
}

void SsorSystem::triangle_product(bool lower, const std::vector<double>& x, std::vector<double>& out) const {
  out.resize(n_);
  const Rows k = rows();
  const Rows::Part& part = lower ? k.lower : k.upper;
  const std::uint16_t RowCounts::*count = lower ? &RowCounts::lower : &RowCounts::upper;
  const double* in = x.data();
  double* o = out.data();
  with_head_length(head_slots_, [&](auto head) {
    parallel_for(blocks(), n_, [&](std::size_t block) {
      std::int64_t e = part.block_start[block];
      for (std::size_t i = k.first(block); i < k.last(block); ++i) {
        double s = k.scaled[i] * in[i];
        for (std::size_t h = 0; h < head; ++h) s -= part.conductance[e + h] * in[part.column[e + h]];
        e += head;
        for (const std::int64_t end = e + k.counts[i].*count; e < end; ++e) s -= part.conductance[e] * in[part.column[e]];
        o[i] = s;
      }
    });
  });
}

void SsorSystem::upper_product(const std::vector<double>& x, std::vector<double>& x_hat) const {
  if (!permuted_) return triangle_product(false, x, x_hat);
  std::vector<double> swept;
  to_sweep_order(x, swept);
  triangle_product(false, swept, x_hat);
}

void SsorSystem::LowerProduct::apply(const std::vector<double>& r_hat, std::vector<double>& r) const {
  s_.triangle_product(true, r_hat, r);
}

void SsorSystem::apply(const std::vector<double>& v, std::vector<double>& out) const {
  out.resize(n_);
  product(v.data(), out.data(), nullptr, nullptr);
}

bool SsorSystem::fuses_direction(std::size_t sum_block) const {
  if (sum_block == 0) return false;
  for (std::size_t b = 0; b < blocks(); ++b)  // each reduction block inside one sweep block
    if (block_first_[b] % sum_block != 0) return false;
  return true;
}

void SsorSystem::apply_with_direction(const DirectionPasses& passes, std::vector<double>& p,
                                      std::vector<double>& q) const {
  if (!fuses_direction(passes.sum_block))
    throw std::logic_error("SsorSystem: reduction blocks of " + std::to_string(passes.sum_block) +
                           " rows cut a sweep block");
  q.resize(n_);
  product(p.data(), q.data(), &passes, p.data());
}

void SsorSystem::product(const double* v, double* out, const DirectionPasses* passes, double* p) const {
  // t = (D~ + U)^-1 v, block by block; on several ranks, the ghosts' t
  // from their owners (E reaches them).
  backward_rows(v, t_.data(), passes, p);
  const double* t_between = t_.data();  // where E's columns point
  if (halo_) {
    from_sweep_order(t_.data(), exchanged_t_.data() + exchange_slot_);
    halo_->begin_exchange(exchanged_t_);
    halo_->finish_exchange(exchanged_t_);
    t_between = exchanged_t_.data();
  }
  // y = (D~ + L)^-1 (v + (D - 2 D~) t + E t), and A^ v = y + t. E reaches
  // other blocks' t, all known after the first sweep.
  const Rows k = rows();
  const double* in = v;
  const double* t = t_.data();
  double* y = y_.data();
  double* o = out;
  const std::size_t sum_block = passes ? passes->sum_block : n_ + 1;
  // Without couplings between blocks (one block on one rank) the row loop
  // has no E part at all (5000 elements: 21.2 against 22.7 us per product).
  auto sweep = [&]<bool between, std::size_t head, bool dot>(std::size_t block) {
    std::int64_t e = k.lower.block_start[block], f = k.between.block_start[block];
    if (k.last(block) > k.first(block)) y[k.first(block)] = 0.0;  // what the first row's padding reads
    for (std::size_t c = k.first(block); c < k.last(block);) {  // reduction block by reduction block
      const std::size_t c_end = std::min(k.last(block), (c / sum_block + 1) * sum_block);
      double pq = 0.0;
      for (std::size_t i = c; i < c_end; ++i) {
        double s = in[i] + k.shift[i] * t[i];
        if constexpr (between)
          for (const std::int64_t end = f + k.counts[i].between; f < end; ++f)
            s -= k.between.conductance[f] * t_between[k.between.column[f]];
        for (std::size_t h = 0; h < head; ++h) s += k.lower.conductance[e + h] * y[k.lower.column[e + h]];
        e += head;
        for (const std::int64_t end = e + k.counts[i].lower; e < end; ++e) s += k.lower.conductance[e] * y[k.lower.column[e]];
        const double yi = s * k.inverse[i];
        y[i] = yi;
        const double qi = yi + t[i];
        o[i] = qi;
        if constexpr (dot) pq += in[i] * qi;
      }
      if constexpr (dot) passes->partials[c / sum_block] = pq;
      c = c_end;
    }
  };
  with_head_length(head_slots_, [&](auto head) {
    auto run = [&]<bool between, bool dot>() {
      parallel_for(blocks(), n_, [&](std::size_t block) { sweep.template operator()<between, head, dot>(block); });
    };
    const bool between = !between_.column.empty();
    if (passes) {
      if (between) run.template operator()<true, true>();
      else run.template operator()<false, true>();
    } else {
      if (between) run.template operator()<true, false>();
      else run.template operator()<false, false>();
    }
  });
}

// The head: the shortest length that at most a fifth of the coupled rows
// exceed, in either triangle (the packings of 5000 and 20 000 elements: 4,
// of 10^5: 5, whose rows have more couplings; the simple-cubic lattice: 3).
// Measured on the 5000- and 20 000-element packings and the 95 511-element
// lattice (benchmarks/README.md, "Padded heads"): on the 20 000 packing a
// head of 3 leaves the remainder loop to a third of the rows (1.68 times
// the solve time of 4), 5 stores more padding than it saves (1.07); on the
// lattice 4 takes 1.16 times the time of 3.
std::size_t SsorSystem::choose_head_length(const std::vector<RowCounts>& counts) {
  constexpr std::size_t most = 16;  // longer rows are counted as 16
  std::size_t lower[most + 1] = {}, upper[most + 1] = {}, coupled = 0;
  for (const RowCounts& r : counts) {
    ++lower[std::min<std::size_t>(r.lower, most)];
    ++upper[std::min<std::size_t>(r.upper, most)];
    coupled += r.lower + r.upper > 0;
  }
  std::size_t head = 1;
  for (; head < max_head_length; ++head) {
    std::size_t beyond_lower = 0, beyond_upper = 0;  // rows with more couplings than the head holds
    for (std::size_t c = head + 1; c <= most; ++c) beyond_lower += lower[c], beyond_upper += upper[c];
    if (5 * std::max(beyond_lower, beyond_upper) <= coupled) break;
  }
  return head;
}

double automatic_relaxation(std::size_t unknowns, double shift, double imbalance) {
  const double regular = 16.0 / std::pow(static_cast<double>(std::max<std::size_t>(unknowns, 1)), 2.0 / 3.0);
  return 2.0 / (1.0 + 2.0 * std::sqrt(std::max({regular, 0.5 * shift, 1.5 * imbalance})));
}

namespace {
// What automatic_relaxation reads from K's free rows: n, their count; s,
// the diagonal not in couplings between unknowns over the whole diagonal;
// v, the couplings' weighted mean of (f_i - 1/2)^2 (f_i: the share of row
// i's couplings to rows swept later), in element order and, where levels
// are given, in the order by (level, element), which is the sweep order
// inside a block. One pass over this rank's rows (free_row_sums.h), so
// every rank gets one rank's bits (n is a sum of integers, exact).
struct RowSplit {
  std::size_t unknowns = 0;
  double shift = 0.0, imbalance = 0.0, leveled_imbalance = 0.0;
};
RowSplit row_split(const NetworkLaplacian& K, const std::vector<std::int32_t>* levels) {
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  const std::vector<double>& diagonal = K.diagonal();
  const std::int32_t* level = levels ? levels->data() : nullptr;
  // unknowns, diagonal, shift, couplings, imbalance, imbalance by level
  auto sums_of = [&]<bool leveled>() {
    return free_row_sums<6>(K, [&](std::size_t r, std::size_t i, std::array<double, 6>& sums) {
      sums[0] += 1.0;
      if (!(diagonal[r] > 0.0)) return;
      // Without branches (the choices index two-entry tables): j > i is a
      // coin toss, and mispredicting it made this pass 3 % of a
      // 5000-element solve_electric.
      double later = 0.0, later_by_level = 0.0, coupled = 0.0;
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(g.neighbor[k]);
        const double coupling[2] = {0.0, c[g.bond[k]]};
        const double to_unknown = coupling[free[j] == 1];
        const double forward[2] = {0.0, to_unknown};
        coupled += to_unknown;
        later += forward[j > i];
        if constexpr (leveled)
          later_by_level += forward[(level[j] > level[i]) | ((level[j] == level[i]) & (j > i))];
      }
      sums[1] += diagonal[r];
      sums[2] += diagonal[r] - coupled;
      if (coupled > 0.0) {
        const double f = later / coupled - 0.5, f_by_level = later_by_level / coupled - 0.5;
        sums[3] += coupled;
        sums[4] += coupled * f * f;
        sums[5] += coupled * f_by_level * f_by_level;
      }
    });
  };
  const auto total = level ? sums_of.template operator()<true>() : sums_of.template operator()<false>();
  RowSplit split;
  split.unknowns = static_cast<std::size_t>(total[0]);
  if (total[1] > 0.0) split.shift = total[2] / total[1];
  if (total[3] > 0.0) split.imbalance = total[4] / total[3], split.leveled_imbalance = total[5] / total[3];
  return split;
}
}  // namespace

SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings) {
  return ssor_cg(K, rhs, x, settings, SsorSystem::default_block_rows);
}

SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings, std::size_t block_rows) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const SsorSetup chosen = ssor_setup(K, settings);
  const SsorSystem A(K, chosen.relaxation, block_rows, 0, chosen.levels);
  const double setup = std::chrono::duration<double>(Clock::now() - start).count();
  SolveReport report = ssor_cg(A, K, rhs, x, settings);
  report.setup_seconds += setup;
  report.seconds += setup;
  return report;
}

SsorSetup ssor_setup(const NetworkLaplacian& K, const SolverSettings& settings) {
  SsorSetup chosen{settings.relaxation, nullptr};
  if (chosen.relaxation != 0.0 && !settings.sweep_levels) return chosen;
  const RowSplit split = row_split(K, settings.sweep_levels);
  double imbalance = split.imbalance;
  // Clearly more even (packings: 0.019 against 0.040); on a lattice the two
  // are the same bits, and round-off in the levels must not tip it.
  if (settings.sweep_levels && split.leveled_imbalance < 0.75 * split.imbalance) {
    chosen.levels = settings.sweep_levels;
    imbalance = split.leveled_imbalance;
  }
  if (chosen.relaxation == 0.0) chosen.relaxation = automatic_relaxation(split.unknowns, split.shift, imbalance);
  return chosen;
}

double relaxation_for(const NetworkLaplacian& K, const SolverSettings& settings) {
  return ssor_setup(K, settings).relaxation;
}

SolveReport ssor_cg(const SsorSystem& A, const NetworkLaplacian& K, const std::vector<double>& rhs,
                    std::vector<double>& x, const SolverSettings& settings) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  // One block: the sweeps run on one thread, and the CG's vector passes on
  // more would only move the vectors between cores (5000 elements: 2.5 ms
  // on one thread, 3.4 ms on two), so the whole solve takes one thread.
  // The iterates are the same bits either way.
  struct ThreadLimit {
    int before = omp_get_max_threads();
    explicit ThreadLimit(bool one) { if (one) omp_set_num_threads(1); }
    ~ThreadLimit() { omp_set_num_threads(before); }
  } limit(A.blocks() == 1);
  const JacobiPreconditioner scaling(A.scaled_diagonal());
  const double setup = std::chrono::duration<double>(Clock::now() - start).count();
  x.resize(K.free().size(), 0.0);
  SolveReport report = solve_on_this_rank(
      K, rhs, x, settings, [&](const std::vector<double>& b, std::vector<double>& u, const CgSettings& ranks) {
        std::vector<double> b_hat, u_hat;
        A.forward_sweep(b, b_hat);
        if (all_zero(u))
          u_hat.assign(A.size(), 0.0);  // (D~ + U) 0, without the pass
        else
          A.upper_product(u, u_hat);
        CgSettings cg = ranks;
        cg.residual_map = &A.original_residual();
        const SolveReport r = conjugate_gradient(A, b_hat, u_hat, scaling, cg);
        A.backward_sweep(u_hat, u);
        return r;
      });
  report.solver = "ssor-cg";
  report.relaxation = A.relaxation();
  report.setup_seconds = setup;
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace ohm

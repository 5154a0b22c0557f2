#include "electric/ssor_cg.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/error.h"
#include "core/fingerprint.h"
#include "core/parallel_for.h"
#include "core/wide_lanes.h"
#include "electric/free_row_sums.h"

namespace ohm {

// What the sweeps read, as raw pointers, so that the compiler keeps them in
// registers inside the loops (through `this` it reloads them at every
// coupling: 1.6 times slower).
struct SweepView {
  struct Part {
    const index_t* column;
    const double* conductance;
    const std::int64_t* start;  // per chunk
  };
  Part lower, upper;
  const index_t* between_column;
  const double* between_conductance;
  const std::int64_t* between_start;  // per row; null without couplings between blocks
  const index_t* chunk_first;
  const std::size_t* block_chunk;
  const double *scaled, *inverse, *shift;
  std::size_t rows;  // this rank's
  // Deflated products (deflation.h): K Z y, taken from each row's sum
  // before its couplings; null otherwise.
  const double* less = nullptr;
};

namespace {
constexpr std::size_t lanes = SsorSystem::lanes;

// The rows of each block in the order of their levels: by level, ties in
// row order (a stable counting sort, one pass; a level range far wider
// than the block falls back to a stable sort). row[k] is the local row
// k-th in that order.
std::vector<index_t> level_order(const std::vector<std::int32_t>& levels, std::size_t g0,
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

// out[k] for k in [begin, end): the entries of in stably sorted by key(in[k]) in [0, keys).
template <class Key>
void counting_sort(const std::vector<index_t>& in, std::vector<index_t>& out, std::size_t begin, std::size_t end,
                   std::size_t keys, Key&& key, std::vector<std::size_t>& count) {
  count.assign(keys + 1, 0);
  for (std::size_t k = begin; k < end; ++k) ++count[key(in[k]) + 1];
  for (std::size_t q = 1; q <= keys; ++q) count[q] += count[q - 1];
  for (std::size_t k = begin; k < end; ++k) out[begin + count[key(in[k])]++] = in[k];
}

// Chunk c as one triangle stores it: its first row (sweep position), its
// rows, its slots and their entries.
struct Chunk {
  std::size_t first, rows, slots;
  const index_t* column;
  const double* conductance;
  Chunk(const SweepView& k, const SweepView::Part& part, std::size_t c)
      : first(static_cast<std::size_t>(k.chunk_first[c])),
        rows(static_cast<std::size_t>(k.chunk_first[c + 1]) - first),
        slots(static_cast<std::size_t>(part.start[c + 1] - part.start[c]) / lanes),
        column(part.column + part.start[c]),
        conductance(part.conductance + part.start[c]) {}
};

// The sweeps without vectors take each chunk row by row, lane by lane
// (for CPUs without AVX2): the same operations in the same order as the
// vectors' lanes, so the same bits.
struct RowByRow {};

// The helpers below pass 256-bit vectors by value: they are always inlined
// into the AVX2 sweeps, so the calling convention gcc warns of never applies.
#pragma GCC diagnostic ignored "-Wpsabi"
template <class P>
[[gnu::always_inline]] inline P load(const double* a) {
  P p;
  std::memcpy(&p, a, sizeof p);
  return p;
}
template <class P>
[[gnu::always_inline]] inline void store(double* a, const P& p) {
  std::memcpy(a, &p, sizeof p);
}

#if defined(__x86_64__) || defined(__i386__)
static_assert(sizeof(WideLanes) == lanes * sizeof(double), "a chunk's rows are the vectors' lanes");
// Lanes [0, w) of v, the others of other (w < lanes: a chunk of fewer
// rows, whose other lanes belong to rows of the next depth).
[[gnu::always_inline]] inline WideLanes first_lanes(const WideLanes& v, const WideLanes& other, std::size_t w) {
  const auto n = static_cast<std::int64_t>(w);
  return (WideMask{0, 1, 2, 3} < WideMask{n, n, n, n}) ? v : other;
}
#endif
// Stores lanes [0, w) of v, and only those: rewriting the others, rows of
// the next depth, would make every later read of them wait for this
// chunk (lanes by constant subscripts only: a subscript that varies, or
// the vector's address taken, made gcc keep it on the stack).
template <bool whole, class P>
[[gnu::always_inline]] inline void put(double* a, const P& v, std::size_t w) {
  if constexpr (whole) {
    store(a, v);
  } else {
    a[0] = v[0];
    if (w > 1) a[1] = v[1];
    if (w > 2) a[2] = v[2];
  }
}
// f(l, v[l]) for each lane (rows of the next depth in the lanes beyond a
// short chunk's rows, whose results are not stored).
template <class P, class F>
[[gnu::always_inline]] inline P each_lane(const P& v, F&& f) {
  static_assert(lanes == 4, "each_lane names four lanes");
  return P{f(0, v[0]), f(1, v[1]), f(2, v[2]), f(3, v[3])};
}

// One chunk of the backward sweep in vectors (whole: all its lanes rows).
template <class P, bool update, bool whole>
[[gnu::always_inline]] inline void backward_chunk(const SweepView& k, const Chunk& ch, const double* in, double* t,
                                                  const DirectionPasses* passes, double* p) {
  const std::size_t a = ch.first, w = ch.rows;
  P s;
  if constexpr (update) {
    const P pi = load<P>(p + a);
    put<whole>(passes->x + a, load<P>(passes->x + a) + splat<P>(passes->alpha) * pi, w);
    s = load<P>(passes->d + a) * load<P>(passes->r + a) + splat<P>(passes->beta) * pi;
    put<whole>(p + a, s, w);
  } else {
    s = load<P>(in + a);
  }
  for (std::size_t h = 0; h < ch.slots; ++h)
    s = s + load<P>(ch.conductance + lanes * h) * gather<P>(t, ch.column + lanes * h);
  put<whole>(t + a, s * load<P>(k.inverse + a), w);
}

// t = (D~ + U)^-1 in over one block, its chunks last to first; with
// passes, in = p, and each row's x += alpha p, p = d r + beta p made first.
template <class P, bool update>
[[gnu::always_inline]] inline void backward_block(const SweepView& k, std::size_t block, const double* in, double* t,
                                                  const DirectionPasses* passes, double* p) {
  // A short chunk near the block's end goes row by row (its lanes beyond its rows would leave the block).
  const auto block_end = static_cast<std::size_t>(k.chunk_first[k.block_chunk[block + 1]]);
  for (std::size_t c = k.block_chunk[block + 1]; c-- > k.block_chunk[block];) {
    const Chunk ch(k, k.upper, c);
    if constexpr (!std::is_same_v<P, RowByRow>) {
      if (ch.rows == lanes || ch.first + lanes <= block_end) {  // a short chunk reads the lanes beyond its rows
        if (ch.rows == lanes)
          backward_chunk<P, update, true>(k, ch, in, t, passes, p);
        else
          backward_chunk<P, update, false>(k, ch, in, t, passes, p);
        continue;
      }
    }
    for (std::size_t l = 0; l < ch.rows; ++l) {  // row by row, lane by lane
      const std::size_t i = ch.first + l;
      double s;
      if constexpr (update) {
        const double pi = p[i];
        passes->x[i] = passes->x[i] + passes->alpha * pi;
        s = passes->d[i] * passes->r[i] + passes->beta * pi;
        p[i] = s;
      } else {
        s = in[i];
      }
      for (std::size_t h = 0; h < ch.slots; ++h) s = s + ch.conductance[lanes * h + l] * t[ch.column[lanes * h + l]];
      t[i] = s * k.inverse[i];
    }
  }
}

// s less row i's couplings to other blocks (E t).
[[gnu::always_inline]] inline double between_terms(const SweepView& k, std::size_t i, double s, const double* t_between) {
  for (std::int64_t f = k.between_start[i]; f < k.between_start[i + 1]; ++f)
    s = s - k.between_conductance[f] * t_between[k.between_column[f]];
  return s;
}

// p . A^ p in row order, one partial per reduction block, as the CG sums
// it apart: those that lie inside the sweep block [first, last) of `rows`;
// a reduction block that an edge of a sweep block cuts is summed after
// the sweep (SsorSystem::sum_cut_partials).
struct DirectionDot {
  const DirectionPasses* passes;
  std::size_t first, last, rows, part, part_end;
  double sum = 0.0;
  DirectionDot(const DirectionPasses* p, std::size_t first_row, std::size_t last_row, std::size_t all_rows)
      : passes(p), first(first_row), last(last_row), rows(all_rows), part(p ? first_row / p->sum_block : 0),
        part_end(p ? std::min(last_row, (part + 1) * p->sum_block) : 0) {}
  [[gnu::always_inline]] bool whole() const {
    return part * passes->sum_block >= first && part_end == std::min(rows, (part + 1) * passes->sum_block);
  }
  [[gnu::always_inline]] void add(std::size_t i, double term) {
    if (i == part_end) {
      if (whole()) passes->partials[part] = sum;
      ++part;
      sum = 0.0;
      part_end = std::min(last, part_end + passes->sum_block);
    }
    sum += term;
  }
  [[gnu::always_inline]] void finish() {
    if (whole()) passes->partials[part] = sum;
  }
};

// One chunk of the forward sweep in vectors (whole: all its lanes rows).
template <class P, bool product, bool between, bool dot, bool whole>
[[gnu::always_inline]] inline void forward_chunk(const SweepView& k, const Chunk& ch, const double* in, const double* t,
                                                 const double* t_between, double* y, double* out, DirectionDot& pq) {
  const std::size_t a = ch.first, w = ch.rows;
  P s = load<P>(in + a), ti{};
  if constexpr (product) {
    ti = load<P>(t + a);
    s = s + load<P>(k.shift + a) * ti;
    if (k.less) s = s - load<P>(k.less + a);
  }
  if constexpr (between)
    s = each_lane(s, [&](std::size_t l, double sl) { return between_terms(k, a + l, sl, t_between); });
  for (std::size_t h = 0; h < ch.slots; ++h)
    s = s + load<P>(ch.conductance + lanes * h) * gather<P>(y, ch.column + lanes * h);
  const P yi = s * load<P>(k.inverse + a);
  put<whole>(y + a, yi, w);
  if constexpr (product) {
    const P qi = yi + ti;
    put<whole>(out + a, qi, w);
    if constexpr (dot) {
      const P terms = load<P>(in + a) * qi;
      if (pq.part_end < a + w) {  // a reduction block ends in the chunk
        const double lane[lanes] = {terms[0], terms[1], terms[2], terms[3]};
        for (std::size_t l = 0; l < w; ++l) pq.add(a + l, lane[l]);
      } else {  // a short chunk adds 0 for the lanes beyond its rows
        const P kept = whole ? terms : first_lanes(terms, P{}, w);
        pq.sum += kept[0];
        pq.sum += kept[1];
        pq.sum += kept[2];
        pq.sum += kept[3];
      }
    }
  }
}

// y = (D~ + L)^-1 in over one block, its chunks first to last. With t (the
// product A^ in): y = (D~ + L)^-1 (in + (D - 2 D~) t + E t) and out = y + t,
// and with passes the partial sums of in . out per reduction block.
template <class P, bool product, bool between, bool dot>
[[gnu::always_inline]] inline void forward_block(const SweepView& k, std::size_t block, const double* in, const double* t,
                                                 const double* t_between, double* y, double* out,
                                                 const DirectionPasses* passes) {
  const std::size_t first = static_cast<std::size_t>(k.chunk_first[k.block_chunk[block]]);
  const std::size_t last = static_cast<std::size_t>(k.chunk_first[k.block_chunk[block + 1]]);
  if (first == last) return;
  DirectionDot pq(dot ? passes : nullptr, first, last, k.rows);
  // A short chunk near the block's end goes row by row (its lanes beyond its rows would leave the block).
  const auto block_end = static_cast<std::size_t>(k.chunk_first[k.block_chunk[block + 1]]);
  for (std::size_t c = k.block_chunk[block]; c < k.block_chunk[block + 1]; ++c) {
    const Chunk ch(k, k.lower, c);
    if constexpr (!std::is_same_v<P, RowByRow>) {
      if (ch.rows == lanes || ch.first + lanes <= block_end) {  // a short chunk reads the lanes beyond its rows
        if (ch.rows == lanes)
          forward_chunk<P, product, between, dot, true>(k, ch, in, t, t_between, y, out, pq);
        else
          forward_chunk<P, product, between, dot, false>(k, ch, in, t, t_between, y, out, pq);
        continue;
      }
    }
    for (std::size_t l = 0; l < ch.rows; ++l) {  // row by row, lane by lane
      const std::size_t i = ch.first + l;
      double s = in[i];
      if constexpr (product) {
        s = s + k.shift[i] * t[i];
        if (k.less) s = s - k.less[i];
      }
      if constexpr (between) s = between_terms(k, i, s, t_between);
      for (std::size_t h = 0; h < ch.slots; ++h) s = s + ch.conductance[lanes * h + l] * y[ch.column[lanes * h + l]];
      const double yi = s * k.inverse[i];
      y[i] = yi;
      if constexpr (product) {
        const double qi = yi + t[i];
        out[i] = qi;
        if constexpr (dot) pq.add(i, in[i] * qi);
      }
    }
  }
  if constexpr (dot) pq.finish();
}

// The variant of each sweep for what it is asked (each a loop without tests).
template <class P>
[[gnu::always_inline]] inline void backward_variant(const SweepView& k, std::size_t block, const double* in, double* t,
                                                    const DirectionPasses* passes, double* p) {
  if (passes && passes->pending)
    backward_block<P, true>(k, block, in, t, passes, p);
  else
    backward_block<P, false>(k, block, in, t, passes, p);
}
template <class P>
[[gnu::always_inline]] inline void forward_variant(const SweepView& k, std::size_t block, const double* in,
                                                   const double* t, const double* t_between, double* y, double* out,
                                                   const DirectionPasses* passes) {
  const bool between = k.between_start != nullptr;
  if (!t)
    forward_block<P, false, false, false>(k, block, in, t, t_between, y, out, passes);
  else if (between && passes)
    forward_block<P, true, true, true>(k, block, in, t, t_between, y, out, passes);
  else if (between)
    forward_block<P, true, true, false>(k, block, in, t, t_between, y, out, passes);
  else if (passes)
    forward_block<P, true, false, true>(k, block, in, t, t_between, y, out, passes);
  else
    forward_block<P, true, false, false>(k, block, in, t, t_between, y, out, passes);
}

void backward_plain(const SweepView& k, std::size_t block, const double* in, double* t, const DirectionPasses* passes,
                    double* p) {
  backward_variant<RowByRow>(k, block, in, t, passes, p);
}
void forward_plain(const SweepView& k, std::size_t block, const double* in, const double* t, const double* t_between,
                   double* y, double* out, const DirectionPasses* passes) {
  forward_variant<RowByRow>(k, block, in, t, t_between, y, out, passes);
}
#if defined(__x86_64__) || defined(__i386__)
// The same sweeps in AVX2's 256-bit vectors (5000 packed elements: A^ v in
// 0.75 of the time lane by lane), chosen at run time, so that one build
// runs on every x86-64 CPU. Without FMA: a multiply and an add, as lane by
// lane.
[[gnu::target("avx2")]] void backward_wide(const SweepView& k, std::size_t block, const double* in, double* t,
                                           const DirectionPasses* passes, double* p) {
  backward_variant<WideLanes>(k, block, in, t, passes, p);
}
[[gnu::target("avx2")]] void forward_wide(const SweepView& k, std::size_t block, const double* in, const double* t,
                                          const double* t_between, double* y, double* out,
                                          const DirectionPasses* passes) {
  forward_variant<WideLanes>(k, block, in, t, t_between, y, out, passes);
}
#else
constexpr auto backward_wide = backward_plain;
constexpr auto forward_wide = forward_plain;
#endif
}  // namespace

// Each block once: without a separator all side by side; with one, the
// parts side by side, the separator after them forward, before them back.
template <class Body>
void SsorSystem::in_sweep_order(bool backward, Body&& body) const {
  if (separator_ && backward) body(parts());
  parallel_for(parts(), n_, body);
  if (separator_ && !backward) body(parts());
}

std::size_t SsorSystem::parts_for(std::size_t rows, std::size_t block_rows) {
  std::size_t parts = 1;
  if (block_rows != default_block_rows)
    parts = (rows + block_rows - 1) / block_rows;
  else if (rows >= fewest_rows_cut)
    parts = std::max<std::size_t>(2, (rows + part_rows - 1) / part_rows);
  return std::max<std::size_t>(1, std::min(parts, rows));
}

std::size_t SsorSystem::rows_per_part(std::size_t rows, std::size_t parts) {
  if (parts == 0) return default_block_rows;
  return std::max<std::size_t>(1, (rows + parts - 1) / parts);
}

// The rows cut into `parts` ranges of about equal length of the cut
// levels' order (each ending at a change of level; without cut levels the
// base order), each part's rows in the base order, and the rows of each
// part coupled to an earlier part taken out of it into the separator, the
// last block, in the base order. No two parts are then coupled: forward,
// the parts are swept side by side and the separator after them;
// backward, the separator first. M is SSOR's on that order, not block
// Jacobi's (ssor_cg.h).
void SsorSystem::cut_into_parts(const NetworkLaplacian& K, std::size_t g0, std::size_t parts,
                                const std::vector<std::int32_t>* levels, const std::vector<std::int32_t>* cut_levels,
                                std::vector<index_t>& base_row) {
  separator_ = false;
  if (parts < 2) return;
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  // The order the parts are ranges of. Part q starts at q n / parts, or
  // with levels at the next change of level, so that no level (a slab
  // across the field) is cut: cutting one made the separator ragged
  // (95 511-element lattice, 75 iterations against 71).
  std::vector<index_t> by_cut_levels;
  if (cut_levels != levels) by_cut_levels = level_order(*cut_levels, g0, {0, n_});
  const std::vector<index_t>& cut_order = cut_levels != levels ? by_cut_levels : base_row;
  std::vector<std::size_t> part_first(parts + 1, n_);
  part_first[0] = 0;
  for (std::size_t q = 1; q < parts; ++q) {
    std::size_t k = std::max(part_first[q - 1], static_cast<std::size_t>(static_cast<std::uint64_t>(n_) * q / parts));
    if (cut_levels)
      while (k > 0 && k < n_ && (*cut_levels)[g0 + static_cast<std::size_t>(cut_order[k])] ==
                                    (*cut_levels)[g0 + static_cast<std::size_t>(cut_order[k - 1])])
        ++k;
    part_first[q] = k;
  }
  std::vector<std::uint32_t> part(n_);  // by local row
  for (std::size_t q = 0; q < parts; ++q)
    for (std::size_t k = part_first[q]; k < part_first[q + 1]; ++k)
      part[static_cast<std::size_t>(cut_order[k])] = static_cast<std::uint32_t>(q);
  std::vector<char> in_separator(n_, 0);
  for (std::size_t r = 0; r < n_; ++r) {
    const std::size_t i = g0 + r;
    if (!free[i]) continue;
    for (std::int64_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      const auto j = static_cast<std::size_t>(g.neighbor[e]);
      if (j >= g0 && j < g0 + n_ && free[j] && c[g.bond[e]] != 0.0 && part[j - g0] < part[r]) {
        in_separator[r] = 1;
        break;
      }
    }
  }
  // Each part's other rows in the base order (a stable counting sort by
  // part), then the separator's.
  std::vector<std::size_t> first_of(parts + 2, 0);
  auto key = [&](index_t r) {
    const auto row = static_cast<std::size_t>(r);
    return in_separator[row] ? parts : static_cast<std::size_t>(part[row]);
  };
  for (index_t r : base_row) ++first_of[key(r) + 1];
  for (std::size_t q = 1; q < first_of.size(); ++q) first_of[q] += first_of[q - 1];
  std::vector<index_t> cut(n_);
  std::vector<std::size_t> next(first_of.begin(), first_of.end() - 1);
  for (index_t r : base_row) cut[next[key(r)]++] = r;
  block_first_.assign(1, 0);
  for (std::size_t q = 1; q <= parts; ++q)  // (a part left empty is none)
    if (first_of[q] > block_first_.back()) block_first_.push_back(first_of[q]);
  separator_ = n_ > block_first_.back();
  if (separator_) block_first_.push_back(n_);
  base_row = std::move(cut);
}

// The split of K's couplings into the sweeps' parts. The rows of each
// block are first taken in base_row's order (the levels', or the rows'),
// which fixes L and U: a coupling is lower where its other row comes
// first. Each row's depth is then one more than the deepest of the rows
// its lower couplings reach (0 without any), so rows of one depth are not
// coupled to each other. The sweeps take the rows by depth, ties in the
// base order: every coupling keeps its side, so L, U and M stay those of
// the base order, but consecutive rows of one depth are independent, and
// the sweeps take them lanes at a time (the chunks). Within a depth, rows
// with more lower couplings, then more upper ones, come first, so that a
// chunk's rows have similar counts and pad little.
void SsorSystem::split_couplings(const NetworkLaplacian& K, std::size_t g0, const std::vector<index_t>& base_row) {
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  std::vector<index_t> base_position(n_);  // where local row r is in the base order
  for (std::size_t k = 0; k < n_; ++k) base_position[static_cast<std::size_t>(base_row[k])] = static_cast<index_t>(k);
  // Each coupling's kind, each row's counts and its depth, in one pass
  // over each block's rows in the base order (a lower coupling's row is
  // earlier, so its depth is known). The kind of coupling e of row i, in
  // the block of global rows [begin, end): 0 lower, 1 upper (before or
  // after row i in the base order), 2 to another rank's row (E), 3 not a
  // coupling of the system. Without branches: j before i is a coin toss,
  // and mispredicting it made this set-up as slow as five iterations.
  struct Counts {
    std::uint16_t lower = 0, upper = 0, between = 0;
  };
  std::vector<Counts> counts(n_);          // by base position
  std::vector<std::int32_t> depth(n_, 0);  // by base position
  const std::int64_t first_bond = g.offset[g0];
  std::vector<std::uint8_t> kept_kind(static_cast<std::size_t>(g.offset[g0 + n_] - first_bond));
  std::vector<std::uint32_t> block_of;  // each local row's block, where there are several
  if (blocks() > 1) {
    block_of.resize(n_);
    for (std::size_t block = 0; block < blocks(); ++block)
      for (std::size_t k = block_first_[block]; k < block_first_[block + 1]; ++k)
        block_of[static_cast<std::size_t>(base_row[k])] = static_cast<std::uint32_t>(block);
  }
  in_sweep_order(false, [&](std::size_t block) {  // (the parts side by side, the small separator apart)
    // Local copies of what the loop reads: its stores of bytes (kept_kind)
    // could alias anything reached through a reference, which the compiler
    // would then load again at every bond.
    const std::int64_t* offset = g.offset.data();
    const index_t* neighbor = g.neighbor.data();
    const index_t* bond = g.bond.data();
    const double* conductance_of = c.data();
    const char* is_free = free.data();
    const index_t* position = base_position.data();
    const index_t* rows = base_row.data();
    std::uint8_t* kinds = kept_kind.data() - first_bond;
    std::int32_t* depth_at = depth.data();
    Counts* counts_at = counts.data();
    const std::uint32_t* block_at = block_of.data();
    const bool cut = blocks() > 1;
    const auto own_block = static_cast<std::uint32_t>(block);
    // Couplings to the other side of the separator are the sweeps' own: a
    // separator row's to a part are lower, a part row's to it upper.
    const bool row_in_separator = is_separator(block);
    for (std::size_t k = block_first_[block]; k < block_first_[block + 1]; ++k) {
      const std::size_t i = g0 + static_cast<std::size_t>(rows[k]);
      const bool row_free = is_free[i];
      std::uint64_t packed = 0;  // four 16-bit counters, one per kind
      std::int32_t deepest = 0;
      for (std::int64_t e = offset[i], e_end = offset[i + 1]; e < e_end; ++e) {
        const auto j = static_cast<std::size_t>(neighbor[e]);
        const bool coupled = row_free & is_free[j] & (conductance_of[bond[e]] != 0.0);
        const bool on_rank = (j >= g0) & (j < g0 + n_);
        const std::size_t own_j = (on_rank ? j : i) - g0;  // j's local row on this rank, else row i's
        const std::uint32_t block_j = cut ? block_at[own_j] : own_block;
        const bool same = on_rank & (block_j == own_block);
        // j's base position where j is a row of this block, else row i's own
        const auto at_j = static_cast<std::size_t>(position[same ? own_j : i - g0]);
        // Another block of this rank is the other side of the separator (two
        // parts are not coupled): lower from a separator row, else upper.
        const int part = same ? (at_j > k ? 1 : 0) : (on_rank ? (row_in_separator ? 0 : 1) : 2);
        const int p = coupled ? part : 3;
        kinds[e] = static_cast<std::uint8_t>(p);
        packed += std::uint64_t{1} << (16 * p);
        deepest = std::max(deepest, static_cast<std::int32_t>((p == 0) & same) * (depth_at[at_j] + 1));
      }
      counts_at[k] = {static_cast<std::uint16_t>(packed), static_cast<std::uint16_t>(packed >> 16),
                      static_cast<std::uint16_t>(packed >> 32)};
      depth_at[k] = deepest;
    }
  });
  // The sweep order: each block's base positions by depth, then by their
  // counts (two stable counting sorts), then its chunks.
  std::vector<index_t> base(n_), by_counts(n_), order(n_);  // base positions
  std::iota(base.begin(), base.end(), index_t{0});
  std::vector<std::size_t> count;
  constexpr std::size_t most = 15;  // counts beyond are sorted as 15
  auto counts_key = [&](index_t k) {
    const Counts& r = counts[static_cast<std::size_t>(k)];
    return (most - std::min<std::size_t>(r.lower, most)) * (most + 1) + (most - std::min<std::size_t>(r.upper, most));
  };
  auto depth_key = [&](index_t k) { return static_cast<std::size_t>(depth[static_cast<std::size_t>(k)]); };
  sweep_row_.resize(n_);
  chunk_first_.clear();
  block_chunk_.assign(blocks() + 1, 0);
  for (std::size_t block = 0; block < blocks(); ++block) {
    const std::size_t begin = block_first_[block], end = block_first_[block + 1];
    std::size_t deepest = 0;
    for (std::size_t k = begin; k < end; ++k) deepest = std::max(deepest, depth_key(static_cast<index_t>(k)));
    counting_sort(base, by_counts, begin, end, (most + 1) * (most + 1), counts_key, count);
    counting_sort(by_counts, order, begin, end, deepest + 1, depth_key, count);
    block_chunk_[block] = chunk_first_.size();
    for (std::size_t at = begin; at < end;) {
      chunk_first_.push_back(static_cast<index_t>(at));
      const std::size_t d = depth_key(order[at]);
      const std::size_t chunk_end = std::min(end, at + lanes);
      for (++at; at < chunk_end && depth_key(order[at]) == d; ++at) {}
    }
  }
  block_chunk_[blocks()] = chunk_first_.size();
  chunk_first_.push_back(static_cast<index_t>(n_));
  std::vector<index_t> sweep_position(n_);  // where local row r is swept
  for (std::size_t at = 0; at < n_; ++at) {
    sweep_row_[at] = base_row[static_cast<std::size_t>(order[at])];
    sweep_position[static_cast<std::size_t>(sweep_row_[at])] = static_cast<index_t>(at);
  }
  // Each chunk's slots (its rows' most couplings of the kind), and each
  // row's first coupling to other ranks' rows, kept only where ranks are
  // coupled at all (one rank has none).
  std::size_t betweens = 0;
  for (const Counts& r : counts) betweens += r.between;
  lower_.start.assign(chunks() + 1, 0);
  upper_.start.assign(chunks() + 1, 0);
  if (betweens) between_.row_start.assign(n_ + 1, 0);
  for (std::size_t block = 0; block < blocks(); ++block)
    for (std::size_t ch = block_chunk_[block]; ch < block_chunk_[block + 1]; ++ch) {
      // A block's last chunk has one slot more, of padding only: the fill
      // below writes padding one slot past a row's last coupling.
      const std::size_t extra = ch + 1 == block_chunk_[block + 1];
      std::size_t lower = extra, upper = extra;
      for (auto at = static_cast<std::size_t>(chunk_first_[ch]); at < static_cast<std::size_t>(chunk_first_[ch + 1]);
           ++at) {
        const Counts& r = counts[static_cast<std::size_t>(order[at])];
        lower = std::max<std::size_t>(lower, r.lower + extra);
        upper = std::max<std::size_t>(upper, r.upper + extra);
        if (betweens) between_.row_start[at + 1] = r.between;
      }
      lower_.start[ch + 1] = lower_.start[ch] + static_cast<std::int64_t>(lanes * lower);
      upper_.start[ch + 1] = upper_.start[ch] + static_cast<std::int64_t>(lanes * upper);
    }
  if (betweens)
    for (std::size_t at = 0; at < n_; ++at) between_.row_start[at + 1] += between_.row_start[at];
  // Padding's conductance 0 and bond -1 here; its columns, which depend on
  // the block, in the fill below.
  for (Lanes* part : {&lower_, &upper_}) {
    part->column.resize(static_cast<std::size_t>(part->start.back()));
    part->conductance.assign(static_cast<std::size_t>(part->start.back()), 0.0);
    if (refillable_) part->bond.assign(static_cast<std::size_t>(part->start.back()), index_t{-1});
  }
  between_.column.resize(betweens);
  between_.conductance.resize(betweens);
  if (refillable_) between_.bond.resize(betweens);
  // Columns are local: sweep positions of this rank's rows for the sweeps'
  // own couplings, and for those to other ranks' rows the slot
  // in exchanged_t_ (this rank's rows, then ghosts; on a share, its element
  // in the share).
  auto slot = [&](index_t j) { return static_cast<index_t>(halo_ ? halo_->local(j) : j); };
  scaled_diagonal_.assign(n_, 0.0);
  inverse_scaled_.assign(n_, 0.0);
  diagonal_shift_.assign(n_, 0.0);
  const double* diagonal = K.diagonal().data();
  in_sweep_order(false, [&](std::size_t block) {  // (the parts side by side, the small separator apart)
    // Local copies of what the loop reads (through the lambda's references
    // gcc loaded each of them again at every bond).
    const std::int64_t* offset = g.offset.data();
    const std::uint8_t* kinds = kept_kind.data() - first_bond;
    const index_t* neighbor_of = g.neighbor.data();
    const index_t* bond_of = g.bond.data();
    const double* bond_conductance = c.data();
    const index_t* swept_at = sweep_position.data();
    const index_t* row_swept = sweep_row_.data();
    // Padding reads a row written before it in each sweep, and finite: the
    // block's first row going forward, its last going back (the rows each
    // sweep writes first, which have no coupling of that kind); across a
    // separator, whose first rows have couplings to the other side, the
    // first part's first row forward and the separator's first row back.
    const index_t pad_column[2] = {
        static_cast<index_t>(is_separator(block) ? 0 : block_first_[block]),
        static_cast<index_t>(separator_ && !is_separator(block) ? block_first_[blocks() - 1] : block_first_[block + 1] - 1)};
    Lanes* parts[2] = {&lower_, &upper_};
    for (int p = 0; p < 2; ++p) {  // every slot padding first, the couplings then written over it
      const std::int64_t from = parts[p]->start[block_chunk_[block]], to = parts[p]->start[block_chunk_[block + 1]];
      std::fill(parts[p]->column.begin() + from, parts[p]->column.begin() + to, pad_column[p]);
    }
    for (std::size_t ch = block_chunk_[block]; ch < block_chunk_[block + 1]; ++ch) {
      const auto chunk_begin = static_cast<std::size_t>(chunk_first_[ch]);
      for (std::size_t at = chunk_begin; at < static_cast<std::size_t>(chunk_first_[ch + 1]); ++at) {
        const std::size_t i = g0 + static_cast<std::size_t>(row_swept[at]), l = at - chunk_begin;
        // Lane l of the chunk's slots, over the padding written above. Each
        // coupling takes the next slot of its triangle's lane; a bond of
        // kind 2 or 3 writes padding into the lower one's next slot without
        // taking it (a later coupling overwrites it, or it stays padding: at
        // most one slot past the row's last, in the next chunk of the block
        // or in the last chunk's extra slot). So the loop has no branch on
        // the kind, and its two next slots stay in registers.
        index_t* column[2] = {lower_.column.data() + lower_.start[ch] + l, upper_.column.data() + upper_.start[ch] + l};
        double* conductance[2] = {lower_.conductance.data() + lower_.start[ch] + l,
                                  upper_.conductance.data() + upper_.start[ch] + l};
        // Each entry's bond, for refill (only when asked: 4 bytes more per entry).
        index_t* source[2] = {nullptr, nullptr};
        if (refillable_) source[0] = lower_.bond.data() + lower_.start[ch] + l, source[1] = upper_.bond.data() + upper_.start[ch] + l;
        std::int64_t next_lower = 0, next_upper = 0, between = betweens ? between_.row_start[at] : 0;
        for (std::int64_t e = offset[i], e_end = offset[i + 1]; e < e_end; ++e) {  // CSR order inside each kind
          const int p = kinds[e];
          const index_t j = neighbor_of[e];
          const double c_e = bond_conductance[bond_of[e]];
          // A row of this rank (p < 2) by its sweep position; kinds 2 and 3
          // read row i's, whose position exists. (Without branches, as above.)
          const std::size_t by_j = p < 2;
          const index_t own = swept_at[i - g0 + by_j * (static_cast<std::size_t>(j) - i)];
          const bool upper = p == 1, kept = p < 2;
          const std::int64_t slot_at = upper ? next_upper : next_lower;
          column[upper][slot_at] = kept ? own : pad_column[0];
          conductance[upper][slot_at] = kept ? c_e : 0.0;
          if (refillable_) source[upper][slot_at] = kept ? bond_of[e] : -1;
          next_lower += p == 0 ? static_cast<std::int64_t>(lanes) : 0;
          next_upper += upper ? static_cast<std::int64_t>(lanes) : 0;
          if (p == 2) {  // rows on a rank's edge only
            between_.column[static_cast<std::size_t>(between)] = on_share_ ? j : slot(j);
            between_.conductance[static_cast<std::size_t>(between)] = c_e;
            if (refillable_) between_.bond[static_cast<std::size_t>(between)] = bond_of[e];
            ++between;
          }
        }
        scale_row(at, free[i] ? diagonal[i - g0] : 0.0);
      }
    }
  });
}

void SsorSystem::scale_row(std::size_t at, double d) {
  const bool in_system = d > 0.0;
  scaled_diagonal_[at] = in_system ? d / omega_ : 0.0;
  inverse_scaled_[at] = in_system ? omega_ / d : 0.0;
  diagonal_shift_[at] = in_system ? d - 2.0 * scaled_diagonal_[at] : 0.0;
}

namespace {
void check_relaxation(double omega) {
  if (!(omega > 0.0 && omega < 2.0))
    throw InputError("ssor-cg: relaxation = " + number_text(omega) + " is outside (0, 2), where SSOR converges");
}

// What fixes the split besides K's free elements and zero couplings: this
// rank's rows of K's graph (each row's bonds, their neighbours and bond
// numbers), the block size and the levels (both). A hash in eight running lanes
// (one would wait on each multiply); two different structures collide with
// probability ~2^-64.
std::uint64_t structure_sum(const NetworkLaplacian& K, std::size_t block_rows, const std::vector<std::int32_t>* levels,
                            const std::vector<std::int32_t>* cut_levels) {
  const BondGraph& g = K.graph();
  const std::size_t g0 = K.row_element(0), n = K.size();
  constexpr std::size_t lanes = 8;
  Fingerprint lane[lanes];
  lane[0].mix(n);
  lane[1].mix(block_rows);
  lane[2].mix(levels != nullptr);
  lane[3].mix(cut_levels != levels);
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t i = g0 + r;
    lane[r % lanes].mix(static_cast<std::uint64_t>(g.offset[i + 1] - g.offset[i]));
    if (levels) lane[(r + 1) % lanes].mix(static_cast<std::uint32_t>((*levels)[i]));
    if (cut_levels != levels) lane[(r + 2) % lanes].mix(static_cast<std::uint32_t>((*cut_levels)[i]));
  }
  for (std::int64_t e = g.offset[g0]; e < g.offset[g0 + n]; ++e)
    lane[static_cast<std::size_t>(e) % lanes].mix((static_cast<std::uint64_t>(static_cast<std::uint32_t>(g.neighbor[e])) << 32) |
                    static_cast<std::uint32_t>(g.bond[e]));
  Fingerprint all;
  for (const Fingerprint& f : lane) all.mix(f.value());
  return all.value();
}

// The bonds between two free elements that do not conduct (broken): the
// couplings a split leaves out, which must still be out for it to be
// refilled (one rank: every bond of the graph).
std::vector<index_t> idle_bonds(const NetworkLaplacian& K) {
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  std::vector<index_t> idle;
  for (std::size_t b = 0; b < g.bond_count(); ++b)
    if (free[static_cast<std::size_t>(g.first[b])] && free[static_cast<std::size_t>(g.second[b])] && c[b] == 0.0)
      idle.push_back(static_cast<index_t>(b));
  return idle;
}
}  // namespace

SsorSystem::SsorSystem(const NetworkLaplacian& K, double omega, std::size_t block_rows,
                       const std::vector<std::int32_t>* levels, Sweeps sweeps, Reuse reuse,
                       const std::vector<std::int32_t>* cut_levels)
    : n_(K.size()), omega_(omega), wide_(sweeps == Sweeps::wide && cpu_has_wide_lanes()), halo_(K.halo()),
      refillable_(reuse == Reuse::refillable && !K.halo() && !K.on_share()) {
  check_relaxation(omega);
  const std::vector<char>& free = K.free();
  const std::size_t first = K.first_row();  // global index of local row 0
  const std::size_t g0 = K.row_element(0);  // its element in K's graph (first, except on a share)
  on_share_ = K.on_share();
  for (const std::vector<std::int32_t>* given : {levels, cut_levels})
    if (given && given->size() != free.size())
      throw std::logic_error("SsorSystem: " + std::to_string(given->size()) + " sweep levels for " +
                             std::to_string(free.size()) + " elements");
  if (!cut_levels) cut_levels = levels;
  // This rank's rows: one block, cut below into parts and their separator
  // (on several ranks the couplings to other ranks' rows are E).
  block_first_.assign(1, 0);
  if (n_ > 0) block_first_.push_back(n_);  // a rank with no rows has no block
  // The base order (which fixes L and U): by level where levels are
  // given, else the rows' own.
  std::vector<index_t> base_row(n_);
  if (levels)
    base_row = level_order(*levels, g0, block_first_);
  else
    std::iota(base_row.begin(), base_row.end(), index_t{0});
  cut_into_parts(K, g0, parts_for(n_, block_rows), levels, cut_levels, base_row);
  split_couplings(K, g0, base_row);
  // What refill checks before it reuses the split.
  if (refillable_) {
    free_ = free;
    first_row_ = first;
    graph_first_ = g0;
    structure_ = structure_sum(K, block_rows, levels, cut_levels);
    idle_ = idle_bonds(K);
  }
  // On several ranks the couplings to other ranks' rows read t in K's numbering
  // (this rank's rows from exchange_slot_, then its ghosts), where the halo
  // exchanges it.
  if (halo_) {
    exchange_slot_ = on_share_ ? g0 : 0;
    exchanged_t_.assign(on_share_ ? free.size() : n_ + halo_->ghosts(), 0.0);
  }
  t_.assign(n_, 0.0);
  y_.assign(n_, 0.0);
}

bool SsorSystem::refill(const NetworkLaplacian& K, double omega, std::size_t block_rows,
                        const std::vector<std::int32_t>* levels, const std::vector<std::int32_t>* cut_levels) {
  check_relaxation(omega);
  if (!cut_levels) cut_levels = levels;
  if (!refillable_ || K.halo() || K.on_share() || K.size() != n_ || K.first_row() != first_row_ ||
      K.row_element(0) != graph_first_ || K.free() != free_ || structure_sum(K, block_rows, levels, cut_levels) != structure_)
    return false;
  // The same couplings: each kept one still conducts, each left out still does not.
  const std::vector<double>& c = K.conductance();
  bool same = true;
  for (const Lanes* part : {&lower_, &upper_})
    for (index_t b : part->bond) same &= (b < 0) | (c[static_cast<std::size_t>(std::max(b, index_t{0}))] != 0.0);
  for (index_t b : between_.bond) same &= c[static_cast<std::size_t>(b)] != 0.0;
  for (index_t b : idle_) same &= c[static_cast<std::size_t>(b)] == 0.0;
  if (!same) return false;
  // The values, as the constructor's fill writes them (padding: 0).
  for (Lanes* part : {&lower_, &upper_})
    for (std::size_t k = 0; k < part->bond.size(); ++k) {
      const index_t b = part->bond[k];
      part->conductance[k] = b >= 0 ? c[static_cast<std::size_t>(std::max(b, index_t{0}))] : 0.0;
    }
  for (std::size_t f = 0; f < between_.bond.size(); ++f) between_.conductance[f] = c[static_cast<std::size_t>(between_.bond[f])];
  omega_ = omega;
  const std::vector<double>& diagonal = K.diagonal();
  for (std::size_t at = 0; at < n_; ++at) {
    const auto r = static_cast<std::size_t>(sweep_row_[at]);
    scale_row(at, free_[graph_first_ + r] ? diagonal[r] : 0.0);
  }
  deflation_.reset();  // built again by the caller, for the new K (deflate)
  return true;
}

SweepView SsorSystem::view() const {
  auto part = [](const Lanes& c) { return SweepView::Part{c.column.data(), c.conductance.data(), c.start.data()}; };
  return {part(lower_),
          part(upper_),
          between_.column.data(),
          between_.conductance.data(),
          between_.row_start.empty() ? nullptr : between_.row_start.data(),
          chunk_first_.data(),
          block_chunk_.data(),
          scaled_diagonal_.data(),
          inverse_scaled_.data(),
          diagonal_shift_.data(),
          n_};
}

void SsorSystem::to_sweep_order(const std::vector<double>& local, std::vector<double>& swept) const {
  swept.resize(n_);
  for (std::size_t at = 0; at < n_; ++at) swept[at] = local[static_cast<std::size_t>(sweep_row_[at])];
}

void SsorSystem::from_sweep_order(const double* swept, double* local) const {
  for (std::size_t at = 0; at < n_; ++at) local[static_cast<std::size_t>(sweep_row_[at])] = swept[at];
}

SsorSystem::~SsorSystem() = default;

void SsorSystem::forward_sweep(const std::vector<double>& b, std::vector<double>& b_hat) const {
  if (&b == &b_hat) throw std::logic_error("SsorSystem::forward_sweep: the output must not be the input");
  std::vector<double> swept;
  to_sweep_order(b, swept);
  forward_rows(swept, b_hat);
}

void SsorSystem::forward_rows(const std::vector<double>& swept, std::vector<double>& y) const {
  y.resize(n_);
  const SweepView k = view();
  in_sweep_order(false, [&](std::size_t block) {
    (wide_ ? forward_wide : forward_plain)(k, block, swept.data(), nullptr, nullptr, y.data(), nullptr, nullptr);
  });
}

void SsorSystem::deflate(const NetworkLaplacian& K, std::size_t rows, const std::vector<std::int32_t>* cells) {
  deflation_rows_ = rows;
  if (rows == 0) {
    deflation_.reset();
    deflated_.clear();
    return;
  }
  deflation_ = std::make_unique<Deflation>(K, sweep_row_, rows, cells);
  deflated_.assign(n_, 0.0);
}

void SsorSystem::take_coarse_part(std::vector<double>& swept) const {
  deflation_->coarse_of(swept.data(), coarse_);
  deflation_->product(coarse_, deflated_.data());
  for (std::size_t at = 0; at < n_; ++at) swept[at] -= deflated_[at];
}

void SsorSystem::transformed_rhs(const std::vector<double>& b, std::vector<double>& b_hat) const {
  std::vector<double> swept;
  to_sweep_order(b, swept);
  if (deflation_) take_coarse_part(swept);  // P b
  forward_rows(swept, b_hat);
}

void SsorSystem::coarse_correction(std::vector<double>& r, std::vector<double>& x) const {
  std::vector<double> r_swept, x_swept;
  to_sweep_order(r, r_swept);
  to_sweep_order(x, x_swept);
  take_coarse_part(r_swept);
  deflation_->add_prolonged(coarse_, x_swept.data());
  from_sweep_order(r_swept.data(), r.data());
  from_sweep_order(x_swept.data(), x.data());
}

void SsorSystem::original_solution(const std::vector<double>& b, const std::vector<double>& x_hat,
                                   std::vector<double>& x) const {
  if (&x_hat == &x) throw std::logic_error("SsorSystem::original_solution: the output must not be the input");
  if (x.size() < n_) x.resize(n_);
  std::vector<double> swept(n_);
  backward_rows(x_hat.data(), swept.data(), nullptr, nullptr);
  if (deflation_) {  // x += Z E^-1 (Z^T b - (K Z)^T x), by linearity two coarse solves
    std::vector<double> b_swept, from_x;
    to_sweep_order(b, b_swept);
    deflation_->coarse_of(b_swept.data(), coarse_);
    deflation_->coarse_of_product(swept.data(), from_x);
    for (std::size_t k = 0; k < coarse_.size(); ++k) coarse_[k] -= from_x[k];
    deflation_->add_prolonged(coarse_, swept.data());
  }
  from_sweep_order(swept.data(), x.data());
}

void SsorSystem::backward_sweep(const std::vector<double>& x_hat, std::vector<double>& x) const {
  if (&x_hat == &x) throw std::logic_error("SsorSystem::backward_sweep: the output must not be the input");
  if (x.size() < n_) x.resize(n_);
  std::vector<double> swept(n_);
  backward_rows(x_hat.data(), swept.data(), nullptr, nullptr);
  from_sweep_order(swept.data(), x.data());
}

void SsorSystem::backward_rows(const double* in, double* t, const DirectionPasses* passes, double* p) const {
  const SweepView k = view();
  in_sweep_order(true, [&](std::size_t block) { (wide_ ? backward_wide : backward_plain)(k, block, in, t, passes, p); });
}

void SsorSystem::triangle_product(bool lower, const std::vector<double>& x, std::vector<double>& out) const {
  out.resize(n_);
  const SweepView k = view();
  const SweepView::Part& part = lower ? k.lower : k.upper;
  in_sweep_order(false, [&](std::size_t block) {
    for (std::size_t c = block_chunk_[block]; c < block_chunk_[block + 1]; ++c) {
      const Chunk ch(k, part, c);
      for (std::size_t l = 0; l < ch.rows; ++l) {
        const std::size_t i = ch.first + l;
        double s = k.scaled[i] * x[i];
        for (std::size_t h = 0; h < ch.slots; ++h)
          s -= ch.conductance[lanes * h + l] * x[static_cast<std::size_t>(ch.column[lanes * h + l])];
        out[i] = s;
      }
    }
  });
}

void SsorSystem::upper_product(const std::vector<double>& x, std::vector<double>& x_hat) const {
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

bool SsorSystem::fuses_direction(std::size_t sum_block) const { return sum_block != 0; }

void SsorSystem::sum_cut_partials(const double* p, const double* q, const DirectionPasses& passes) const {
  const std::size_t sum_block = passes.sum_block;
  std::size_t summed = n_;  // the last one summed (none yet)
  for (std::size_t b = 1; b < blocks(); ++b) {
    const std::size_t edge = block_first_[b], c = edge / sum_block;
    if (edge % sum_block == 0 || edge >= n_ || c == summed) continue;
    double sum = 0.0;  // in row order from 0, as the CG sums it apart
    for (std::size_t i = c * sum_block; i < std::min(n_, (c + 1) * sum_block); ++i) sum += p[i] * q[i];
    passes.partials[c] = sum;
    summed = c;
  }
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
  // other blocks' t, all known after the first sweep. Deflated, K t is
  // P K t = K t - K Z E^-1 (K Z)^T t: the forward sweep's sums less K Z y.
  SweepView k = view();
  if (deflation_) {
    deflation_->coarse_of_product(t_.data(), coarse_);
    deflation_->product(coarse_, deflated_.data());
    k.less = deflated_.data();
  }
  in_sweep_order(false, [&](std::size_t block) {
    (wide_ ? forward_wide : forward_plain)(k, block, v, t_.data(), t_between, y_.data(), out, passes);
  });
  if (passes) sum_cut_partials(v, out, *passes);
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
  return ssor_cg(K, rhs, x, settings, SsorSystem::rows_per_part(K.size(), settings.sweep_parts));
}

SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings, std::size_t block_rows) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const SsorSetup chosen = ssor_setup(K, settings);
  const SsorSystem A(K, chosen.relaxation, block_rows, chosen.levels, SsorSystem::Sweeps::wide, SsorSystem::Reuse::once,
                     chosen.cut_levels);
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
  // Where a rank cuts its rows into parts (SsorSystem decides), they are
  // cut across the field whichever order the sweeps keep inside them.
  chosen.cut_levels = settings.sweep_levels;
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
        CgSettings cg = ranks;
        cg.residual_map = &A.original_residual();
        if (A.deflation()) {
          // The CG solves for the correction d of the start u (and of its
          // coarse solution): K d = r0, r0 = b - K u less the coarse part,
          // from zero. On b itself the deflated system's right-hand side,
          // P b, can be far smaller than b (a solution near a constant,
          // temperatures near 293 K): the projection's round-off, of the
          // order of b's, then overtook the CG below 1e-13 and broke it down.
          std::vector<double> r0 = b, d(u.size(), 0.0);
          const Communicator& ranks = K.communicator();
          if (ranks.any(!all_zero(u))) {  // (a product with K on several ranks is made by all)
            K.apply(u, d);
            for (std::size_t i = 0; i < r0.size(); ++i) r0[i] -= d[i];
            std::fill(d.begin(), d.end(), 0.0);
          }
          A.coarse_correction(r0, u);
          A.transformed_rhs(r0, b_hat);
          u_hat.assign(A.size(), 0.0);
          cg.reference_norm = std::sqrt(ranks.ordered_total(std::inner_product(b.begin(), b.end(), b.begin(), 0.0)));
          const SolveReport r = conjugate_gradient(A, b_hat, u_hat, scaling, cg);
          A.original_solution(r0, u_hat, d);
          for (std::size_t i = 0; i < u.size(); ++i) u[i] += d[i];
          return r;
        }
        A.transformed_rhs(b, b_hat);
        if (all_zero(u))
          u_hat.assign(A.size(), 0.0);  // (D~ + U) 0, without the pass
        else
          A.upper_product(u, u_hat);
        const SolveReport r = conjugate_gradient(A, b_hat, u_hat, scaling, cg);
        A.original_solution(b, u_hat, u);
        return r;
      });
  report.solver = A.deflation() ? "deflated-ssor-cg" : "ssor-cg";
  report.relaxation = A.relaxation();
  report.aggregates = A.deflation() ? A.deflation()->aggregates() : 0;
  report.sweep_parts = A.parts();
  report.setup_seconds = setup;
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace ohm

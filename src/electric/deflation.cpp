#include "electric/deflation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "core/error.h"
#include "core/parallel_for.h"

namespace ohm {

Deflation::Deflation(const NetworkLaplacian& K, const std::vector<index_t>& row_at, std::size_t rows,
                     const std::vector<std::int32_t>* cells)
    : ranks_(K.communicator()) {
  if (rows == 0) throw std::logic_error("Deflation: aggregates of at least one row");
  if (K.on_share() && !cells) throw std::logic_error("Deflation: on a share, aggregates need the cells");
  const BondGraph& g = K.graph();
  const std::vector<double>& c = K.conductance();
  const std::vector<char>& free = K.free();
  const std::size_t n = K.size(), elements = free.size();
  const std::size_t g0 = K.row_element(0);  // local row r is element g0 + r of the graph
  if (cells && cells->size() != elements)
    throw std::logic_error("Deflation: " + std::to_string(cells->size()) + " cells for " +
                           std::to_string(elements) + " elements");
  std::vector<index_t> position(n);  // of each row
  for (std::size_t a = 0; a < n; ++a) position[static_cast<std::size_t>(row_at[a])] = static_cast<index_t>(a);
  // The passes below take the rows in element order, the graph's memory order.
  // A row is in the system if it is free and not empty (its diagonal positive).
  const double* diagonal = K.diagonal().data();
  const std::vector<double>& shift = K.shift();
  auto row_in_system = [&](std::size_t r) { return free[g0 + r] && diagonal[r] > 0.0; };

  // 1. Aggregates of the graph's elements, numbered as on one rank: the
  // cells, numbered as the elements of the system meet them; or grown
  // breadth-first from the first element without one.
  std::vector<index_t> aggregate_of_element(elements, -1);
  std::size_t m = 0;
  if (cells) {
    // A cell is an aggregate if it holds a row of the system, numbered by
    // its first such row in the domain's order (its global index): found
    // over this rank's rows, then the least over the ranks (as doubles,
    // exact below 2^53, the least the largest of their negatives). On one
    // rank that numbers them as the rows meet them.
    std::int32_t most = -1;
    for (std::int32_t cell : *cells) {
      if (cell < 0) throw std::logic_error("Deflation: a negative cell");
      most = std::max(most, cell);
    }
    if (K.distributed()) most = static_cast<std::int32_t>(ranks_.largest(static_cast<double>(most)));
    const Subdomain* share = K.share();
    constexpr double none = -std::numeric_limits<double>::infinity();
    std::vector<double> least(static_cast<std::size_t>(most + 1), none);  // the negated first row
    for (std::size_t r = n; r-- > 0;)
      if (row_in_system(r)) {
        const std::size_t e = g0 + r;
        least[static_cast<std::size_t>((*cells)[e])] = -static_cast<double>(share ? share->element[e] : e);
      }
    if (K.distributed()) ranks_.largest(least);
    std::vector<std::pair<double, std::int32_t>> first;
    for (std::size_t cell = 0; cell < least.size(); ++cell)
      if (least[cell] != none) first.emplace_back(-least[cell], static_cast<std::int32_t>(cell));
    std::sort(first.begin(), first.end());
    std::vector<index_t> id(least.size(), -1);
    for (const auto& [row, cell] : first) id[static_cast<std::size_t>(cell)] = static_cast<index_t>(m++);
    // Elements not in the system belong to none. Elements that are not
    // rows here take their cell's where free: one that couples to a row
    // here through a bond that conducts is in the system.
    for (std::size_t e = 0; e < elements; ++e) {
      const bool row_here = e >= g0 && e < g0 + n;
      if (row_here ? row_in_system(e - g0) : free[e] != 0) aggregate_of_element[e] = id[static_cast<std::size_t>((*cells)[e])];
    }
  } else {
    // Over every element of the graph (the whole domain): on several
    // ranks, where a rank holds the diagonal of its own rows only, an
    // element is in the system if it is free with a shift or a bond that
    // conducts, which is the same (conductances are not negative).
    std::vector<char> counted(elements);
    for (std::size_t e = 0; e < elements; ++e) {
      if (e >= g0 && e < g0 + n) {
        counted[e] = row_in_system(e - g0);
        continue;
      }
      bool conducts = free[e] && !shift.empty() && shift[e] > 0.0;
      for (std::int64_t k = g.offset[e]; free[e] && !conducts && k < g.offset[e + 1]; ++k) conducts = c[g.bond[k]] != 0.0;
      counted[e] = conducts;
    }
    std::vector<index_t> queue;
    for (std::size_t seed = 0; seed < elements; ++seed) {
      if (aggregate_of_element[seed] >= 0 || !counted[seed]) continue;
      const auto id = static_cast<index_t>(m++);
      queue.assign(1, static_cast<index_t>(seed));
      aggregate_of_element[seed] = id;
      for (std::size_t head = 0; head < queue.size() && queue.size() < rows; ++head) {
        const auto r = static_cast<std::size_t>(queue[head]);
        for (std::int64_t k = g.offset[r]; k < g.offset[r + 1] && queue.size() < rows; ++k) {
          const auto j = static_cast<std::size_t>(g.neighbor[k]);
          if (aggregate_of_element[j] >= 0 || !counted[j] || c[g.bond[k]] == 0.0) continue;
          aggregate_of_element[j] = id;
          queue.push_back(static_cast<index_t>(j));
        }
      }
    }
  }
  // This rank's rows: their aggregates, and each aggregate's positions
  // here, its rows in increasing order (a counting sort).
  const index_t* aggregate_of_row = aggregate_of_element.data() + g0;
  aggregate_of_.resize(n);
  for (std::size_t a = 0; a < n; ++a) aggregate_of_[a] = aggregate_of_row[static_cast<std::size_t>(row_at[a])];
  member_start_.assign(m + 1, 0);
  for (std::size_t r = 0; r < n; ++r)
    if (aggregate_of_row[r] >= 0) ++member_start_[static_cast<std::size_t>(aggregate_of_row[r]) + 1];
  for (std::size_t k = 0; k < m; ++k) member_start_[k + 1] += member_start_[k];
  member_.resize(static_cast<std::size_t>(member_start_[m]));
  {
    std::vector<std::int64_t> next(member_start_.begin(), member_start_.end() - 1);
    for (std::size_t r = 0; r < n; ++r)
      if (const index_t to = aggregate_of_row[r]; to >= 0)
        member_[static_cast<std::size_t>(next[static_cast<std::size_t>(to)]++)] = position[r];
  }

  // 2. K Z by row, summed per aggregate in the order the couplings meet
  // them: in the row's own aggregate its shift and its couplings to rows
  // outside it (imposed neighbours, other aggregates), which is K's
  // diagonal less the couplings inside, summed without cancelling (an
  // implicit heat step of large dt, whose shift is tiny against the
  // couplings, made E singular to round-off and broke the CG); in another
  // aggregate less the couplings to it. slot[k]: 1 + the entry of
  // aggregate k in the row being made, 0 if none (chosen by conditional
  // moves: whether an aggregate is new to the row is a coin toss).
  // (Written through a cursor into room for every coupling, left
  // uninitialised: resizing at each row was most of this pass, and zeroing
  // the room, three times what is written, faulted in its pages. The rows
  // are read from there until the layouts below are made.)
  std::vector<std::int64_t> row_start(n + 1, 0);
  const std::size_t room = n + static_cast<std::size_t>(g.offset[g0 + n] - g.offset[g0]);
  const std::unique_ptr<index_t[]> aggregate_room(new index_t[room]);
  const std::unique_ptr<double[]> value_room(new double[room]);
  std::vector<int> slot(m, 0);
  std::size_t cursor = 0;
  for (std::size_t r = 0; r < n; ++r) {
    if (aggregate_of_row[r] >= 0) {
      index_t* to_of = aggregate_room.get() + cursor;
      double* value_of = value_room.get() + cursor;
      const index_t own = aggregate_of_row[r];
      to_of[0] = own;
      value_of[0] = shift.empty() ? 0.0 : shift[g0 + r];
      slot[static_cast<std::size_t>(own)] = 1;
      int count = 1;
      for (std::int64_t k = g.offset[g0 + r], end = g.offset[g0 + r + 1]; k < end; ++k) {
        const index_t to = aggregate_of_element[static_cast<std::size_t>(g.neighbor[k])];
        const double coupling = c[g.bond[k]];
        if (to == own || coupling == 0.0) continue;  // inside the aggregate, or broken
        value_of[0] += coupling;
        if (to < 0) continue;  // an imposed neighbour: K's diagonal only
        int& s = slot[static_cast<std::size_t>(to)];
        const int e = s ? s - 1 : count;
        value_of[e] = (s ? value_of[e] : 0.0) - coupling;
        to_of[e] = to;
        count += s == 0;
        s = e + 1;
      }
      for (int e = 0; e < count; ++e) slot[static_cast<std::size_t>(to_of[e])] = 0;
      cursor += static_cast<std::size_t>(count);
    }
    row_start[r + 1] = static_cast<std::int64_t>(cursor);
  }
  const index_t* row_aggregate = aggregate_room.get();
  const double* row_value = value_room.get();
  // The same entries by aggregate (its rows increasing), with their positions.
  column_start_.assign(m + 1, 0);
  for (std::size_t e = 0; e < cursor; ++e) ++column_start_[static_cast<std::size_t>(row_aggregate[e]) + 1];
  for (std::size_t k = 0; k < m; ++k) column_start_[k + 1] += column_start_[k];
  column_position_.resize(cursor);
  column_value_.resize(cursor);
  {
    std::vector<std::int64_t> next(column_start_.begin(), column_start_.end() - 1);
    for (std::size_t r = 0; r < n; ++r)
      for (std::int64_t e = row_start[r]; e < row_start[r + 1]; ++e) {
        const auto at = static_cast<std::size_t>(next[static_cast<std::size_t>(row_aggregate[e])]++);
        column_position_[at] = position[r];
        column_value_[at] = row_value[e];
      }
  }
  // 3. E = Z^T (K Z), column by column: column k sums the rows of K Z of
  // aggregate k (E is symmetric, so these are its columns too).
  std::vector<int> outer(m + 1, 0), inner;
  std::vector<double> value;
  std::vector<double> sum(m, 0.0);
  std::vector<int> touched;
  for (std::size_t k = 0; k < m; ++k) {
    touched.clear();
    for (std::int64_t q = member_start_[k]; q < member_start_[k + 1]; ++q) {
      const auto r = static_cast<std::size_t>(row_at[static_cast<std::size_t>(member_[q])]);
      for (std::int64_t e = row_start[r]; e < row_start[r + 1]; ++e) {
        const auto to = static_cast<std::size_t>(row_aggregate[e]);
        if (sum[to] == 0.0) touched.push_back(static_cast<int>(to));
        sum[to] += row_value[e];
        if (sum[to] == 0.0) sum[to] = std::numeric_limits<double>::min();  // stays touched (cancelled sums)
      }
    }
    std::sort(touched.begin(), touched.end());
    for (int to : touched) {
      inner.push_back(to);
      value.push_back(sum[static_cast<std::size_t>(to)]);
      sum[static_cast<std::size_t>(to)] = 0.0;
    }
    outer[k + 1] = static_cast<int>(inner.size());
  }
  if (K.distributed()) {
    // Each rank summed its own rows' part of each column; E's entries are
    // the sums of the ranks' parts in rank order, the same on every rank.
    std::vector<std::int64_t> keys;  // k m + to
    keys.reserve(inner.size());
    for (std::size_t k = 0; k < m; ++k)
      for (int q = outer[k]; q < outer[k + 1]; ++q)
        keys.push_back(static_cast<std::int64_t>(k * m) + inner[static_cast<std::size_t>(q)]);
    const std::vector<std::int64_t> all_keys = ranks_.concatenate(keys);
    const std::vector<double> all_values = ranks_.concatenate(value);
    std::vector<std::size_t> order(all_keys.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) { return all_keys[p] < all_keys[q]; });
    outer.assign(m + 1, 0);
    inner.clear();
    value.clear();
    for (std::size_t q = 0; q < order.size();) {
      const std::int64_t key = all_keys[order[q]];
      double total = all_values[order[q]];
      for (++q; q < order.size() && all_keys[order[q]] == key; ++q) total += all_values[order[q]];
      inner.push_back(static_cast<int>(key % static_cast<std::int64_t>(m)));
      value.push_back(total == 0.0 ? std::numeric_limits<double>::min() : total);
      ++outer[static_cast<std::size_t>(key / static_cast<std::int64_t>(m)) + 1];
    }
    for (std::size_t k = 0; k < m; ++k) outer[k + 1] += outer[k];
  }
  const Eigen::Map<const Eigen::SparseMatrix<double>> E(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m),
                                                         static_cast<Eigen::Index>(inner.size()), outer.data(),
                                                         inner.data(), value.data());
  if (m > 0) coarse_.compute(E);
  if (m > 0 && coarse_.info() != Eigen::Success)
    throw InputError("deflated-ssor-cg: the coarse matrix of " + std::to_string(m) +
                     " aggregates is not positive definite (a part of the network without an imposed potential?)");

  // 4. K Z's rows in position order for the product: each row's first two
  // entries side by side (a row with fewer padded with 0 at its own
  // aggregate, or at aggregate 0 outside the system), the rest apart.
  paired_aggregate_.assign(2 * n, 0);
  paired_value_.assign(2 * n, 0.0);
  more_start_.assign(1, 0);
  more_position_.clear();
  more_aggregate_.clear();
  more_value_.clear();
  for (std::size_t a = 0; a < n; ++a) {
    const auto r = static_cast<std::size_t>(row_at[a]);
    const std::int64_t from = row_start[r], count = row_start[r + 1] - from;
    for (std::int64_t e = 0; e < 2; ++e) {
      paired_aggregate_[2 * a + static_cast<std::size_t>(e)] =
          e < count ? row_aggregate[from + e] : (count > 0 ? row_aggregate[from] : 0);
      paired_value_[2 * a + static_cast<std::size_t>(e)] = e < count ? row_value[from + e] : 0.0;
    }
    if (count > 2) {
      more_position_.push_back(static_cast<index_t>(a));
      more_aggregate_.insert(more_aggregate_.end(), row_aggregate + from + 2, row_aggregate + from + count);
      more_value_.insert(more_value_.end(), row_value + from + 2, row_value + from + count);
      more_start_.push_back(static_cast<std::int64_t>(more_aggregate_.size()));
    }
  }

  // 5. On several ranks: the aggregates this rank's sums reach (its rows'
  // own, and those its rows of K Z reach), and every rank's list.
  if (K.distributed()) {
    std::vector<std::int64_t> reached;
    for (std::size_t k = 0; k < m; ++k)
      if (member_start_[k + 1] > member_start_[k] || column_start_[k + 1] > column_start_[k])
        reached.push_back(static_cast<std::int64_t>(k));
    reached_by_all_ = ranks_.concatenate(reached);
    reached_ = std::move(reached);
  }
}

void Deflation::solve_coarse(std::vector<double>& y) const {
  if (y.empty()) return;
  if (ranks_.distributed()) {
    // Each rank's parts of the aggregates it reaches (the others' parts are
    // zero here), gathered and summed in rank order: about one value per
    // aggregate in all, not one per aggregate and rank.
    std::vector<double> mine(reached_.size());
    for (std::size_t q = 0; q < reached_.size(); ++q) mine[q] = y[static_cast<std::size_t>(reached_[q])];
    const std::vector<double> all = ranks_.concatenate(mine);
    std::fill(y.begin(), y.end(), 0.0);
    for (std::size_t q = 0; q < all.size(); ++q) y[static_cast<std::size_t>(reached_by_all_[q])] += all[q];
  }
  Eigen::Map<Eigen::VectorXd> v(y.data(), static_cast<Eigen::Index>(y.size()));
  v = coarse_.solve(v);
}

namespace {
// sum over e in [begin, end) of term(e), in four running sums (a single
// one waits on each add): a fixed order, so the same bits on any thread.
template <class Term>
double sum_of(std::int64_t begin, std::int64_t end, Term&& term) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  std::int64_t e = begin;
  for (; e + 4 <= end; e += 4) {
    s[0] += term(e);
    s[1] += term(e + 1);
    s[2] += term(e + 2);
    s[3] += term(e + 3);
  }
  for (int l = 0; e < end; ++e, ++l) s[l] += term(e);
  return (s[0] + s[1]) + (s[2] + s[3]);
}
}  // namespace

void Deflation::coarse_of_product(const double* v, std::vector<double>& y) const {
  y.resize(aggregates());
  const std::int64_t* start = column_start_.data();
  const index_t* at = column_position_.data();
  const double* value = column_value_.data();
  parallel_for(aggregates(), member_.size(), [&](std::size_t k) {
    y[k] = sum_of(start[k], start[k + 1], [&](std::int64_t e) { return value[e] * v[at[e]]; });
  });
  solve_coarse(y);
}

void Deflation::coarse_of(const double* v, std::vector<double>& y) const {
  y.resize(aggregates());
  const std::int64_t* start = member_start_.data();
  const index_t* member = member_.data();
  parallel_for(aggregates(), member_.size(), [&](std::size_t k) {
    y[k] = sum_of(start[k], start[k + 1], [&](std::int64_t e) { return v[member[e]]; });
  });
  solve_coarse(y);
}

void Deflation::product(const std::vector<double>& y, double* out) const {
  if (aggregates() == 0) {
    std::fill(out, out + aggregate_of_.size(), 0.0);
    return;
  }
  const index_t* to = paired_aggregate_.data();
  const double* value = paired_value_.data();
  const double* coarse = y.data();
  parallel_for(aggregate_of_.size(), [&](std::size_t a) {
    out[a] = value[2 * a] * coarse[to[2 * a]] + value[2 * a + 1] * coarse[to[2 * a + 1]];
  });
  parallel_for(more_position_.size(), [&](std::size_t p) {
    double s = out[more_position_[p]];
    for (std::int64_t e = more_start_[p]; e < more_start_[p + 1]; ++e) s += more_value_[e] * coarse[more_aggregate_[e]];
    out[more_position_[p]] = s;
  });
}

void Deflation::add_prolonged(const std::vector<double>& y, double* x) const {
  parallel_for(aggregate_of_.size(), [&](std::size_t a) {
    if (aggregate_of_[a] >= 0) x[a] += y[static_cast<std::size_t>(aggregate_of_[a])];
  });
}

namespace {
// The grid of coarse_cells: cubes of edge 2 r (rows)^(1/3), r the mean
// radius, from the domain's lowest corner; key(i) numbers element i's
// cube in the grid.
struct CellGrid {
  const std::vector<double>* x[3];
  double low[3], edge;
  std::int64_t count[3];
  // low and high: the domain's corners; mean: its mean radius.
  CellGrid(const Domain& d, const double (&lowest)[3], const double (&highest)[3], double mean, std::size_t rows)
      : x{&d.x, &d.y, &d.z}, edge(2.0 * mean * std::cbrt(static_cast<double>(std::max<std::size_t>(rows, 1)))) {
    for (int k = 0; k < 3; ++k) {
      low[k] = lowest[k];
      count[k] = static_cast<std::int64_t>((highest[k] - lowest[k]) / edge) + 1;
    }
  }
  std::int64_t key(std::size_t i) const {
    std::int64_t at = 0;
    for (int k = 2; k >= 0; --k)
      at = at * count[k] + std::min(count[k] - 1, static_cast<std::int64_t>(((*x[k])[i] - low[k]) / edge));
    return at;
  }
  double cells() const { return static_cast<double>(count[0]) * static_cast<double>(count[1]) * static_cast<double>(count[2]); }
};

// The grid over elements [begin, end) of d and the other ranks' (total:
// their count over the ranks, not 0): the corner and extent from the
// largest and least coordinates, the mean radius summed exactly, each
// radius in whole units of 2^-32 of the power of two above the largest (at
// most 2^32 units each, so 2^31 elements fit in 64 bits). Integers add in
// any order to the same total, so the edge is the same bits however the
// elements are numbered or shared out, and an element within round-off of
// a cube's face falls in the same cube on any number of ranks. (The units
// drop 2^-32 of a radius: nothing, for a cube's edge.)
CellGrid grid_over(const Domain& d, std::size_t begin, std::size_t end, std::size_t total, std::size_t rows,
                   const Communicator& ranks) {
  const std::vector<double>* x[3] = {&d.x, &d.y, &d.z};
  // -low and high per axis, then the largest radius
  std::vector<double> extreme(7, -std::numeric_limits<double>::infinity());
  for (std::size_t i = begin; i < end; ++i) {
    for (int k = 0; k < 3; ++k) {
      extreme[k] = std::max(extreme[k], -(*x[k])[i]);
      extreme[3 + k] = std::max(extreme[3 + k], (*x[k])[i]);
    }
    extreme[6] = std::max(extreme[6], d.radius[i]);
  }
  ranks.largest(extreme);
  int exponent = 0;
  std::frexp(extreme[6], &exponent);
  const double unit = std::ldexp(1.0, exponent - 32);
  std::uint64_t units = 0;
  for (std::size_t i = begin; i < end; ++i) units += static_cast<std::uint64_t>(d.radius[i] / unit);
  const double mean = static_cast<double>(ranks.total(units)) * unit / static_cast<double>(total);
  const double low[3] = {-extreme[0], -extreme[1], -extreme[2]}, high[3] = {extreme[3], extreme[4], extreme[5]};
  return CellGrid(d, low, high, mean, Deflation::rows_for(total, rows));
}
}  // namespace

std::vector<std::int32_t> coarse_cells(const Subdomain& share, std::size_t rows, const Communicator& ranks) {
  const Domain& d = share.domain;
  const std::size_t n = d.count();
  // The grid of the whole domain, over every rank's own elements.
  const std::size_t total = ranks.total(share.owned());
  if (total == 0) return std::vector<std::int32_t>(n, 0);
  const CellGrid grid = grid_over(d, share.owned_begin, share.owned_end, total, rows, ranks);
  // Each cube numbered by its first element in the domain's order (global
  // indices increase with the local ones): this rank's own first, then the
  // least over the ranks, gathered as (key, element) pairs.
  std::unordered_map<std::int64_t, std::int64_t> first_of;
  for (std::size_t l = share.owned_begin; l < share.owned_end; ++l) first_of.try_emplace(grid.key(l), share.element[l]);
  std::vector<std::int64_t> pairs;
  for (const auto& [key, first] : first_of) pairs.insert(pairs.end(), {key, first});
  const std::vector<std::int64_t> all = ranks.concatenate(pairs);
  first_of.clear();
  for (std::size_t q = 0; q < all.size(); q += 2) {
    const auto [at, made] = first_of.try_emplace(all[q], all[q + 1]);
    if (!made) at->second = std::min(at->second, all[q + 1]);
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> order;  // (first element, key)
  order.reserve(first_of.size());
  for (const auto& [key, first] : first_of) order.emplace_back(first, key);
  std::sort(order.begin(), order.end());
  std::unordered_map<std::int64_t, std::int32_t> number;
  for (std::size_t q = 0; q < order.size(); ++q) number[order[q].second] = static_cast<std::int32_t>(q);
  std::vector<std::int32_t> cell(n);
  for (std::size_t l = 0; l < n; ++l) cell[l] = number.at(grid.key(l));  // a ghost's key is its owner's
  return cell;
}

std::vector<std::int32_t> coarse_cells(const Domain& d, std::size_t rows) {
  const std::size_t n = d.count();
  std::vector<std::int32_t> cell(n, 0);
  if (n == 0) return cell;
  const CellGrid grid = grid_over(d, 0, n, n, rows, Communicator::self());
  // Cubes numbered densely as the elements meet them: through a table
  // where the grid is not much larger than the domain, else a hash (a
  // domain that fills little of its box).
  std::int32_t next = 0;
  if (grid.cells() <= 4.0 * static_cast<double>(n) + 1024.0) {
    std::vector<std::int32_t> dense(static_cast<std::size_t>(grid.cells()), -1);
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t& to = dense[static_cast<std::size_t>(grid.key(i))];
      if (to < 0) to = next++;
      cell[i] = to;
    }
  } else {
    std::unordered_map<std::int64_t, std::int32_t> dense;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [at, made] = dense.try_emplace(grid.key(i), next);
      if (made) ++next;
      cell[i] = at->second;
    }
  }
  return cell;
}

}  // namespace ohm

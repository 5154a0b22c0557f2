#include "electric/sweep_order.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ohm {

namespace {
// The bounding box of some elements (empty: low > high).
struct Box {
  double low[3], high[3];
  bool empty() const { return low[0] > high[0]; }
  double centre(int a) const { return 0.5 * (low[a] + high[a]); }
};

// Of the elements `of` (null: all of d's), on this rank; -low and high of
// each axis (per_box values) appended to `out`, so that one reduction of
// largest values takes every box over the ranks.
constexpr std::size_t per_box = 6;
void add_bounds(const Domain& d, const std::vector<index_t>* of, std::vector<double>& out) {
  const std::vector<double>* coordinate[3] = {&d.x, &d.y, &d.z};
  for (int a = 0; a < 3; ++a) {
    const std::vector<double>& x = *coordinate[a];
    double low = std::numeric_limits<double>::infinity(), high = -low;
    auto take = [&](double v) { low = std::min(low, v), high = std::max(high, v); };
    if (of)
      for (const index_t i : *of) take(x[static_cast<std::size_t>(i)]);
    else
      for (const double v : x) take(v);
    out.push_back(-low);
    out.push_back(high);
  }
}

// The box whose bounds start at `at` in what add_bounds appended.
Box box_at(const std::vector<double>& bounds, std::size_t at) {
  Box box;
  for (int a = 0; a < 3; ++a) box.low[a] = -bounds[at + 2 * a], box.high[a] = bounds[at + 2 * a + 1];
  return box;
}
}  // namespace

std::vector<std::int32_t> sweep_levels_between(const Domain& d, const std::vector<index_t>* highest,
                                               const std::vector<index_t>* lowest, const Communicator& ranks) {
  // The domain's box, the two sets' and the smallest radius over the ranks,
  // in one reduction (minima as largest negatives: exact, so every rank
  // and every partition gets the same levels).
  const bool sets = highest && lowest;
  std::vector<double> bounds;
  add_bounds(d, nullptr, bounds);
  if (sets) add_bounds(d, highest, bounds), add_bounds(d, lowest, bounds);
  double smallest = std::numeric_limits<double>::infinity();
  for (const double r : d.radius) smallest = std::min(smallest, r);
  bounds.push_back(-smallest);
  ranks.largest(bounds);
  const Box domain = box_at(bounds, 0);
  if (domain.empty()) return std::vector<std::int32_t>(d.count(), 0);
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (domain.high[a] - domain.low[a] > domain.high[axis] - domain.low[axis]) axis = a;
  if (sets) {
    const Box high = box_at(bounds, per_box), low = box_at(bounds, 2 * per_box);
    if (!high.empty() && !low.empty()) {
      double apart[3];
      for (int a = 0; a < 3; ++a) apart[a] = std::abs(high.centre(a) - low.centre(a));
      if (apart[0] > 0 || apart[1] > 0 || apart[2] > 0)
        axis = static_cast<int>(std::max_element(apart, apart + 3) - apart);
    }
  }
  const double per_width = 2.0 / -bounds.back();  // the same bits on every rank
  const double low = domain.low[axis];
  const std::vector<double>& x = axis == 0 ? d.x : axis == 1 ? d.y : d.z;
  std::vector<std::int32_t> level(d.count());
  constexpr double top = std::numeric_limits<std::int32_t>::max();
  for (std::size_t i = 0; i < d.count(); ++i)  // x >= low, so truncation is floor
    level[i] = static_cast<std::int32_t>(std::min(top, (x[i] - low) * per_width));
  return level;
}

}  // namespace ohm

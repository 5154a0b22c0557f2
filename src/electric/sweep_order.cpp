#include "electric/sweep_order.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ohm {

namespace {
// The bounding box of some elements over all ranks (empty: low > high).
struct Box {
  double low[3], high[3];
  bool empty() const { return low[0] > high[0]; }
  double centre(int a) const { return 0.5 * (low[a] + high[a]); }
};

template <class Elements>
Box bounding_box(const Domain& d, const Elements& elements, const Communicator& ranks) {
  const std::vector<double>* coordinate[3] = {&d.x, &d.y, &d.z};
  Box box;
  for (int a = 0; a < 3; ++a) {
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (const auto i : elements) {
      low = std::min(low, (*coordinate[a])[static_cast<std::size_t>(i)]);
      high = std::max(high, (*coordinate[a])[static_cast<std::size_t>(i)]);
    }
    box.low[a] = -ranks.largest(-low);
    box.high[a] = ranks.largest(high);
  }
  return box;
}

// 0, 1, ..., n - 1 as a range of indices.
struct AllElements {
  std::size_t n;
  struct It {
    std::size_t i;
    std::size_t operator*() const { return i; }
    It& operator++() { return ++i, *this; }
    bool operator!=(const It& o) const { return i != o.i; }
  };
  It begin() const { return {0}; }
  It end() const { return {n}; }
};
}  // namespace

std::vector<std::int32_t> field_sweep_levels(const Domain& d, const ElectricalConditions& bc,
                                             const Communicator& ranks) {
  const Box domain = bounding_box(d, AllElements{d.count()}, ranks);
  if (domain.empty()) return std::vector<std::int32_t>(d.count(), 0);
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (domain.high[a] - domain.low[a] > domain.high[axis] - domain.low[axis]) axis = a;
  // The highest and lowest potentials (the first of equal ones), the same
  // choice on every rank: the conditions are the whole domain's.
  const PotentialCondition *highest = nullptr, *lowest = nullptr;
  for (const PotentialCondition& p : bc.potentials) {
    if (!highest || p.value > highest->value) highest = &p;
    if (!lowest || p.value < lowest->value) lowest = &p;
  }
  if (highest && lowest && highest->value != lowest->value) {
    const Box high = bounding_box(d, highest->elements, ranks), low = bounding_box(d, lowest->elements, ranks);
    if (!high.empty() && !low.empty()) {
      double apart[3];
      for (int a = 0; a < 3; ++a) apart[a] = std::abs(high.centre(a) - low.centre(a));
      if (apart[0] > 0 || apart[1] > 0 || apart[2] > 0)
        axis = static_cast<int>(std::max_element(apart, apart + 3) - apart);
    }
  }
  double smallest = std::numeric_limits<double>::infinity();
  for (const double r : d.radius) smallest = std::min(smallest, r);
  const double width = 0.5 * -ranks.largest(-smallest);
  const std::vector<double>& x = axis == 0 ? d.x : axis == 1 ? d.y : d.z;
  std::vector<std::int32_t> level(d.count());
  constexpr double top = std::numeric_limits<std::int32_t>::max();
  for (std::size_t i = 0; i < d.count(); ++i)
    level[i] = static_cast<std::int32_t>(std::min(top, std::floor((x[i] - domain.low[axis]) / width)));
  return level;
}

}  // namespace ohm

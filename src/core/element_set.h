#pragma once
// A set of elements (sorted, unique indices) with a note of where it came
// from, so that messages about it can say so ("face zmin", "select()").
#include <string>
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

struct ElementSet {
  std::vector<index_t> elements;
  std::string origin;
};

}  // namespace ohm

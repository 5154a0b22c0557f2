#pragma once
// Electrical boundary conditions (DESIGN 1.3).
//  - imposed potential on an element set (an electrode), V;
//  - imposed current on an element set, A, positive into the domain, shared
//    equally by the set's elements (I / k each);
//  - EMF on bonds, V, driving current from the bond's first element to its
//    second: e = b - A u, so w_b = c_b (u_first - u_second + b_b).
#include <string>
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

struct PotentialCondition {
  std::string name;
  std::vector<index_t> elements;
  double value = 0.0;
};

struct CurrentCondition {
  std::string name;
  std::vector<index_t> elements;
  double value = 0.0;
};

struct EmfCondition {
  std::vector<index_t> bonds;
  double value = 0.0;
};

struct ElectricalConditions {
  std::vector<PotentialCondition> potentials;
  std::vector<CurrentCondition> currents;
  std::vector<EmfCondition> emfs;
};

}  // namespace ohm

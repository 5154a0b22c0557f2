#pragma once
// Electrical boundary conditions (DESIGN 1.3).
//  - imposed potential on an element set (an electrode), V: held at the
//    element centres, or (a face electrode) on a face of the container, each
//    element joined to it by the part of its cell between its centre and
//    the face, a conductance g_i = (A_i / h_i) / rho_i (A_i its section on
//    the face, h_i the distance from its centre to the face);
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
  // Face electrode: per element, A_i / h_i (m); empty: the elements are held.
  std::vector<double> contact = {};
  bool held() const { return contact.empty(); }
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

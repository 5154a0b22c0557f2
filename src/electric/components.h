#pragma once
// Connected components of the bond graph (union-find, near-linear): every
// component must touch an imposed potential, else its potentials are
// undefined (K is singular there) and the run must say so (DESIGN 1.3).
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

struct Components {
  std::vector<index_t> id;  // component of each element, 0 .. count-1, numbered by first element
  std::size_t count = 0;
};

// conductance (per bond, or null): a bond of conductance 0 (broken,
// scene/mechanics_model.h) joins nothing.
Components connected_components(const BondGraph& g, std::size_t element_count,
                                const std::vector<double>* conductance = nullptr);

}  // namespace ohm

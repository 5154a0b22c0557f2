#pragma once
// Connected components of the bond graph (union-find, near-linear): every
// component must touch an imposed potential, else its potentials are
// undefined (K is singular there) and the run must say so (DESIGN 1.3).
#include <cstdint>
#include <vector>

#include "core/bond_graph.h"
#include "parallel/communicator.h"
#include "parallel/halo.h"
#include "parallel/subdomain.h"

namespace ohm {

struct Components {
  std::vector<index_t> id;  // component of each element, 0 .. count-1, numbered by first element
  std::size_t count = 0;
};

// conductance (per bond, or null): a bond of conductance 0 (broken,
// scene/mechanics_model.h) joins nothing.
Components connected_components(const BondGraph& g, std::size_t element_count,
                                const std::vector<double>* conductance = nullptr);

// The same components of the whole domain, found on the ranks' shares
// (parallel/subdomain.h) without gathering the graph. Each element a share
// holds (ghosts too) gets its component's label: the smallest global index
// in it, so labels order components as `id` does. Union-find runs on each
// share; then, in rounds, every rank sends its elements' labels to the ranks
// holding them as ghosts (`halo`, built on the share) and lowers the label
// of each of its sets that a ghost's owner labels lower, until no rank
// lowers any: one round per rank a component crosses in a chain, plus one.
// conductance (per bond of the share, or null) as above.
struct ShareComponents {
  std::vector<std::int64_t> label;  // per element of the share
  int rounds = 0;                   // label exchanges made
};
ShareComponents share_components(const Subdomain& share, const Halo* halo, const Communicator& ranks,
                                 const std::vector<double>* conductance = nullptr);

}  // namespace ohm

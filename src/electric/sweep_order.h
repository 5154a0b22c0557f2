#pragma once
// The order of ssor-cg's sweeps for an electrical (or heat conduction)
// problem: slabs across the imposed field (ssor_cg.h,
// SolverSettings::sweep_levels).
//
// A Gauss-Seidel sweep carries a correction as far as its order runs in
// one direction. Along the Morton curve it turns back at every cell; in
// slabs across the field it runs from one electrode's side to the other's,
// the direction in which the slowest error of a two-electrode problem
// varies (the first mode, sin(pi s / L) along the distance s between the
// electrodes). Measured with ssor-cg to 1e-10, one thread
// (benchmarks/README.md, "Sweeps across the field"): the packings of the
// paper's cylinder take 41 iterations instead of 49 at 5000 elements, 62
// instead of 73 at 20 000 and 101 instead of 127 at 10^5; a 3 x 2 x 2 mm
// box packing of 8000 elements 38 instead of 43 with its electrodes on the
// 2 mm axis. ssor-cg takes the slabs only where they split the couplings
// more evenly than the element order (ssor_setup, ssor_cg.h): on a lattice
// the two orient every bond alike and the curve is kept.
//
// The axis is the coordinate axis along which the centres of the bounding
// boxes of the highest and the lowest imposed potential (or temperature)
// lie furthest apart; with fewer than two distinct values (one ground and
// imposed currents, say), the axis of the domain's longest extent. The level of an
// element is floor((x_a - low) / w), x_a its coordinate on that axis, low
// the domain's smallest, w half the smallest radius: thin enough that the
// slabs act as a sort along the axis (slabs of a whole diameter lose most
// of the gain: 47 iterations at 5000), yet one counting pass to order. All
// are minima and maxima over the ranks (in one reduction), which are exact,
// so every rank and every partition gets the same levels.
#include <cstdint>
#include <vector>

#include "core/domain.h"
#include "electric/boundary_conditions.h"
#include "parallel/communicator.h"

namespace ohm {

// One level per element of d (on a share: of the share, with the sets in
// its numbering; ranks: the share's ranks), in slabs across the axis from
// the set `highest` to the set `lowest` (null: the domain's longest
// extent).
std::vector<std::int32_t> sweep_levels_between(const Domain& d, const std::vector<index_t>* highest,
                                               const std::vector<index_t>* lowest, const Communicator& ranks);

// The same between the conditions of the highest and the lowest imposed
// value (the first of equal ones; the conditions are the whole domain's,
// so every rank chooses alike): potentials, or temperatures (ssor-cg's
// sweeps in heat conduction, thermal/heat_conduction.h). Condition has
// `elements` and `value`.
template <class Condition>
std::vector<std::int32_t> field_sweep_levels(const Domain& d, const std::vector<Condition>& imposed,
                                             const Communicator& ranks) {
  const Condition *highest = nullptr, *lowest = nullptr;
  for (const Condition& c : imposed) {
    if (!highest || c.value > highest->value) highest = &c;
    if (!lowest || c.value < lowest->value) lowest = &c;
  }
  const bool apart = highest && lowest && highest->value != lowest->value;
  return sweep_levels_between(d, apart ? &highest->elements : nullptr, apart ? &lowest->elements : nullptr, ranks);
}

inline std::vector<std::int32_t> field_sweep_levels(const Domain& d, const ElectricalConditions& bc,
                                                    const Communicator& ranks) {
  return field_sweep_levels(d, bc.potentials, ranks);
}

}  // namespace ohm

#pragma once
#include "core/domain.h"

namespace ohm {

// Finds every pair of elements in contact, |x_i - x_j| <= (r_i + r_j)(1 + tol)
// with tol = d.bond_tolerance, using a cell list (never all pairs), and stores
// them in d.bonds sorted by (first, second). OpenMP over elements in two
// passes (count, then fill), so the result is the same for any thread count.
void detect_bonds(Domain& d);

}  // namespace ohm

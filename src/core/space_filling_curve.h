#pragma once
// Ordering along a space-filling curve (Morton / Z-order): elements close in
// space get close indices, so the bond loops touch memory that is close too.
#include <cstdint>
#include <vector>

#include "core/vec3.h"

namespace ohm {

// Interleaves the bits of three 21-bit integers: x in bits 0, 3, 6, ...
std::uint64_t morton_code(std::uint32_t ix, std::uint32_t iy, std::uint32_t iz);

// The permutation that sorts the points along the Morton curve of their
// bounding box: order[k] = index of the point placed k-th. Ties (points in
// one curve cell) are broken by the coordinates themselves, so the result
// depends only on the set of points, never on their input order.
std::vector<std::int64_t> morton_order(const std::vector<double>& x, const std::vector<double>& y,
                                       const std::vector<double>& z);

}  // namespace ohm

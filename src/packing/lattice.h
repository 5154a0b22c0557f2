#pragma once
// Regular domains: equal touching spheres on a simple-cubic or FCC lattice
// filling a shape. Used for checks with known answers (interior coordination
// 6 or 12, packing fraction pi/6 or pi/(3 sqrt 2)) before random packings.
#include <string>

#include "core/domain.h"

namespace ohm {

enum class Arrangement { cubic, fcc };
Arrangement parse_arrangement(const std::string& name);  // "cubic" | "fcc"

struct LatticeParameters {
  ShapePtr shape;
  double spacing = 0;  // nearest-neighbour centre distance, m; radius = spacing / 2
  Arrangement arrangement = Arrangement::cubic;
  Material material;
  double bond_tolerance = 1e-3;
  // Refuse to build more elements than this (memory guard).
  std::size_t max_elements = 200'000'000;
};

// Keeps the lattice sites whose whole sphere lies inside the shape (signed
// distance <= -r, to 1e-9 of the spacing). The lattice is aligned so that
// the first layer touches the low faces of the shape's bounding box. Bonds
// are detected and the elements renumbered along the Morton curve.
Domain make_lattice(const LatticeParameters& p);

}  // namespace ohm

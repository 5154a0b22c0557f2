#pragma once
// ohm.pack: a dense, isotropic, polydisperse random packing filling a shape,
// built by DEM compaction (DESIGN 1.1, issue 3).
//
// Radii: uniform in [r_mean (1 - spread), r_mean (1 + spread)], default
// spread 0.2. Protocol (a soft-sphere Lubachevsky-Stillinger compaction):
//  1. centres drawn uniformly inside the shape (seeded, so reproducible),
//     radii scaled to a packing fraction of 0.25;
//  2. the DEM loop (frictionless linear contacts, damping) runs while all
//     radii grow by a common factor; the growth rate is throttled by the mean
//     contact overlap, g = g_max (1 - overlap / target_overlap), so the
//     packing grows until it jams at random close packing and then holds
//     there with mean overlap = target_overlap (default 0.4 % of a radius);
//  3. it stops when the overlap is on target, the radii have stopped growing
//     and the kinetic energy has died out; then bonds are detected with
//     bond_tolerance and elements renumbered along the Morton curve.
// The loop runs in reduced units (lengths in mean radii, unit stiffness and
// density); the result is scaled back to metres.
#include <cstdint>

#include "core/domain.h"

namespace ohm {

struct PackParameters {
  ShapePtr shape;
  std::size_t count = 0;      // number of elements, or 0 to derive it from mean_radius
  double mean_radius = 0.0;   // m, used when count == 0
  Material material;
  std::uint64_t seed = 1;
  double radius_spread = 0.2;    // half-width of the uniform radius distribution / mean
  double bond_tolerance = 0.01;  // bonds: |x_i - x_j| <= (r_i + r_j)(1 + tol)
  double target_overlap = 0.004; // mean contact overlap / radius at the end
  std::size_t max_steps = 400000;
  bool progress = true;          // a progress line on stderr for runs over 2 s
};

struct PackResult {
  Domain domain;
  std::size_t steps = 0;
  double seconds = 0.0;
};

// Throws InputError for impossible requests (shape without volume, too few
// or too many elements, bad spread) and for a compaction that does not
// converge within max_steps (saying how far it got).
PackResult pack(const PackParameters& p);

}  // namespace ohm

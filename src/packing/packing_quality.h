#pragma once
// Quality figures of a packed domain (issue 3, point 3), printed by
// d:report() and stored with the domain as attributes of /packing.
#include "core/domain.h"

namespace ohm {

// Fills d.figures with:
//  packing_fraction, interior_packing_fraction (elements at least one mean
//  diameter inside the surface, over the volume of that eroded region),
//  mean_coordination, mean_overlap and max_overlap (over overlapping bonded
//  pairs, overlap / mean radius of the pair), fabric_min/mid/max (eigenvalues
//  of the fabric tensor (1/M) sum n n of bond directions; 1/3 each when
//  isotropic) and fabric_ratio = max / min, outside_count (elements poking
//  out of the container by more than 1 % of their radius) and max_outside
//  (largest protrusion / radius).
void measure_packing_quality(Domain& d, const Shape& container);

}  // namespace ohm

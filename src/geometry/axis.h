#pragma once
#include <string>

#include "core/vec3.h"

namespace ohm {

// A coordinate axis: 0 = x, 1 = y, 2 = z.
using Axis = int;
// "x", "y" or "z"; throws InputError naming `where` otherwise.
Axis parse_axis(const std::string& name, const std::string& where);
inline const char* axis_name(Axis a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

// Splits p (relative to a point on the axis) into its axial coordinate and
// its distance from the axis.
inline void axial_split(const Vec3& p, Axis axis, double& along, double& radial) {
  along = p[axis];
  const double a = p[(axis + 1) % 3], b = p[(axis + 2) % 3];
  radial = std::sqrt(a * a + b * b);
}

}  // namespace ohm

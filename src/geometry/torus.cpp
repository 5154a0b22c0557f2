#include "geometry/torus.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.h"

namespace ohm {

Torus::Torus(const Vec3& centre, Axis axis, double major, double minor)
    : centre_(centre), axis_(axis), major_(major), minor_(minor) {
  if (!(major > 0.0) || !std::isfinite(major) || !(minor > 0.0) || !std::isfinite(minor))
    throw InputError("ohm.torus: major and minor radii must be positive and finite");
  if (minor > major)
    throw InputError("ohm.torus: minor radius larger than the major one (a spindle torus) "
                     "is not supported");
}

double Torus::distance(const Vec3& p) const {
  double along, radial;
  axial_split(p - centre_, axis_, along, radial);
  return std::hypot(radial - major_, along) - minor_;
}

Aabb Torus::bounds() const {
  Aabb b;
  b.min = centre_ - Vec3::Constant(major_ + minor_);
  b.max = centre_ + Vec3::Constant(major_ + minor_);
  b.min[axis_] = centre_[axis_] - minor_;
  b.max[axis_] = centre_[axis_] + minor_;
  return b;
}

double Torus::volume() const {
  return 2.0 * std::numbers::pi * std::numbers::pi * major_ * minor_ * minor_;
}

std::string Torus::describe() const {
  std::ostringstream s;
  s << "torus axis " << axis_name(axis_) << " centre [" << centre_.transpose() << "] major "
    << major_ << " minor " << minor_;
  return s.str();
}

}  // namespace ohm

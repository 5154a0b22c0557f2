#include "geometry/cylinder.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.h"

namespace ohm {

Cylinder::Cylinder(const Vec3& origin, Axis axis, double radius, double length)
    : origin_(origin), axis_(axis), radius_(radius), length_(length) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InputError("ohm.cylinder: radius must be positive and finite");
  if (!(length > 0.0) || !std::isfinite(length))
    throw InputError("ohm.cylinder: length must be positive and finite");
}

double Cylinder::distance(const Vec3& p) const {
  double along, radial;
  axial_split(p - origin_, axis_, along, radial);
  // Distance outside the infinite cylinder and outside the slab of the caps;
  // combined as for a 2D box in the (radial, axial) half-plane.
  const double dr = radial - radius_;
  const double da = std::abs(along - 0.5 * length_) - 0.5 * length_;
  const double outside = std::hypot(std::max(dr, 0.0), std::max(da, 0.0));
  return outside + std::min(std::max(dr, da), 0.0);
}

Aabb Cylinder::bounds() const {
  Aabb b;
  b.min = origin_ - Vec3::Constant(radius_);
  b.max = origin_ + Vec3::Constant(radius_);
  b.min[axis_] = origin_[axis_];
  b.max[axis_] = origin_[axis_] + length_;
  return b;
}

double Cylinder::volume() const { return std::numbers::pi * radius_ * radius_ * length_; }

std::string Cylinder::describe() const {
  std::ostringstream s;
  s << "cylinder axis " << axis_name(axis_) << " origin [" << origin_.transpose() << "] radius "
    << radius_ << " length " << length_;
  return s.str();
}

}  // namespace ohm

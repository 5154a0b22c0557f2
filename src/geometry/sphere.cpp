#include "geometry/sphere.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.h"

namespace ohm {

Sphere::Sphere(const Vec3& centre, double radius) : centre_(centre), radius_(radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InputError("ohm.sphere: radius must be positive and finite");
}

Aabb Sphere::bounds() const {
  const Vec3 r = Vec3::Constant(radius_);
  return {centre_ - r, centre_ + r};
}

double Sphere::volume() const { return 4.0 / 3.0 * std::numbers::pi * std::pow(radius_, 3); }

std::string Sphere::describe() const {
  std::ostringstream s;
  s << "sphere centre [" << centre_.transpose() << "] radius " << radius_;
  return s.str();
}

}  // namespace ohm

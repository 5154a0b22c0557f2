#include "geometry/cylinder.h"

#include <Eigen/Geometry>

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

void Cylinder::tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const {
  const Vec3 rel = p - origin_;
  Vec3 axis = Vec3::Zero();
  axis[axis_] = 1.0;
  const double along = rel[axis_];
  const Vec3 radial = rel - along * axis;
  const double r = radial.norm();
  // The side: the plane tangent at the nearest point of the circle, and at
  // points a twelfth and a sixth of the reach around it on either side (the
  // cylinder is convex, so every tangent plane holds it; five of them follow
  // the curve across a boundary cell far better than one).
  if (radius_ - r <= reach && r > 0) {
    const Vec3 u = radial / r, v = axis.cross(u);
    const double step = std::min(reach / (12.0 * radius_), 0.5);  // rad
    for (int k = -2; k <= 2; ++k) {
      const Vec3 n = std::cos(k * step) * u + std::sin(k * step) * v;
      out.push_back({n, n.dot(origin_) + radius_});
    }
  }
  // The caps.
  if (along <= reach) out.push_back({Vec3(-axis), -origin_[axis_]});
  if (length_ - along <= reach) out.push_back({axis, origin_[axis_] + length_});
}

double Cylinder::volume() const { return std::numbers::pi * radius_ * radius_ * length_; }

std::string Cylinder::describe() const {
  std::ostringstream s;
  s << "cylinder axis " << axis_name(axis_) << " origin [" << origin_.transpose() << "] radius "
    << radius_ << " length " << length_;
  return s.str();
}

}  // namespace ohm

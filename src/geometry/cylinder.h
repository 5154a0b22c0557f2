#pragma once
#include "geometry/axis.h"
#include "geometry/shape.h"

namespace ohm {

// Solid circular cylinder along a coordinate axis, from `origin` to
// origin + length along that axis (DESIGN 2.2).
class Cylinder final : public Shape {
 public:
  Cylinder(const Vec3& origin, Axis axis, double radius, double length);
  double distance(const Vec3& p) const override;
  Aabb bounds() const override;
  std::string describe() const override;
  double volume() const override;
  void tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const override;

 private:
  Vec3 origin_;
  Axis axis_;
  double radius_, length_;
};

}  // namespace ohm

#pragma once
#include "geometry/shape.h"

namespace ohm {

class Sphere final : public Shape {
 public:
  Sphere(const Vec3& centre, double radius);
  double distance(const Vec3& p) const override { return (p - centre_).norm() - radius_; }
  Aabb bounds() const override;
  std::string describe() const override;
  double volume() const override;

 private:
  Vec3 centre_;
  double radius_;
};

}  // namespace ohm

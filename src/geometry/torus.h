#pragma once
#include "geometry/axis.h"
#include "geometry/shape.h"

namespace ohm {

// Solid torus around a coordinate axis through `centre`: tube of radius
// `minor` whose centre line is a circle of radius `major`.
class Torus final : public Shape {
 public:
  Torus(const Vec3& centre, Axis axis, double major, double minor);
  double distance(const Vec3& p) const override;
  Aabb bounds() const override;
  std::string describe() const override;
  double volume() const override;  // Pappus: 2 pi^2 R r^2

 private:
  Vec3 centre_;
  Axis axis_;
  double major_, minor_;
};

}  // namespace ohm

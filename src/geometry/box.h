#pragma once
#include "geometry/shape.h"

namespace ohm {

// Axis-aligned box [min, max].
class Box final : public Shape {
 public:
  Box(const Vec3& min, const Vec3& max);  // throws unless min < max on every axis
  double distance(const Vec3& p) const override;
  Aabb bounds() const override { return {min_, max_}; }
  std::string describe() const override;
  double volume() const override { return (max_ - min_).prod(); }
  void tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const override;

 private:
  Vec3 min_, max_;
};

}  // namespace ohm

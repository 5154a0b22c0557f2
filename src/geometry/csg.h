#pragma once
// Constructive solid geometry on signed distances: union = min, intersection
// = max, difference a - b = max(a, -b). Volumes come from the quadrature of
// shape.h; bounds are those of the boolean combination of boxes.
#include <vector>

#include "geometry/shape.h"

namespace ohm {

class Union final : public Shape {
 public:
  explicit Union(std::vector<ShapePtr> parts);
  double distance(const Vec3& p) const override;
  Aabb bounds() const override;
  std::string describe() const override;

 private:
  std::vector<ShapePtr> parts_;
};

class Intersection final : public Shape {
 public:
  explicit Intersection(std::vector<ShapePtr> parts);
  double distance(const Vec3& p) const override;
  // Every part's planes: each part holds the intersection.
  void tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const override;
  Aabb bounds() const override;
  std::string describe() const override;

 private:
  std::vector<ShapePtr> parts_;
};

class Difference final : public Shape {
 public:
  Difference(ShapePtr kept, ShapePtr removed);
  double distance(const Vec3& p) const override;
  // The kept shape's planes, and the plane tangent to the removed one at its
  // point nearest p, facing away from it.
  void tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const override;
  Aabb bounds() const override { return kept_->bounds(); }
  std::string describe() const override;

 private:
  ShapePtr kept_, removed_;
};

}  // namespace ohm

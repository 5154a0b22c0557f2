#pragma once
// Signed-distance solids (metres). distance() is negative inside, zero on the
// surface, positive outside. For the primitives it is the exact Euclidean
// distance; for CSG combinations it has the exact sign and a magnitude that
// never exceeds the true distance (min/max of exact distances), which is all
// that inside tests, wall contacts and the volume quadrature below rely on.
#include <memory>
#include <string>
#include <vector>

#include "core/vec3.h"

namespace ohm {

struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  Vec3 extent() const { return max - min; }
  bool empty() const { return (max.array() <= min.array()).any(); }
};

// The half-space normal . x <= offset (normal of unit length).
struct HalfSpace {
  Vec3 normal;
  double offset;
};

class Shape {
 public:
  virtual ~Shape() = default;
  virtual double distance(const Vec3& p) const = 0;
  virtual Aabb bounds() const = 0;
  virtual std::string describe() const = 0;
  // Volume in m^3. Primitives give the closed form; the default integrates
  // the inside indicator (see integrate_volume).
  virtual double volume() const;

  bool contains(const Vec3& p) const { return distance(p) <= 0.0; }

  // Half-spaces that hold the shape near the inside point p: the planes
  // tangent to its surfaces where they pass within `reach` of p. Laguerre
  // cells are clipped by them (electric/voronoi_surfaces.h). Box, cylinder
  // and intersection give every face in reach (exact at edges and corners);
  // the default gives the plane tangent at the nearest boundary point, from
  // distance() and its gradient (exact for a sphere or a torus alone).
  virtual void tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const;
};

// Unit gradient of `distance` at p by central differences of step h (the
// outward normal of the nearest boundary), or zero where it is flat.
template <class Distance>
Vec3 unit_gradient(const Distance& distance, const Vec3& p, double h) {
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 plus = p, minus = p;
    plus[a] += h;
    minus[a] -= h;
    g[a] = distance(plus) - distance(minus);
  }
  const double norm = g.norm();
  return norm > 0 ? Vec3(g / norm) : Vec3(Vec3::Zero());
}

// The half-space tangent to {distance <= 0} (inside = true) or to its
// complement (inside = false) at the boundary point nearest p, if that lies
// within reach; from the gradient of the distance by central differences.
void nearest_tangent_plane(const Shape& shape, const Vec3& p, double reach, bool inside,
                           std::vector<HalfSpace>& out);

using ShapePtr = std::shared_ptr<const Shape>;

// Volume of {distance <= 0} by an adaptive octree over the bounding box: a cell
// whose centre lies deeper than its half-diagonal is wholly inside (or
// outside), which is safe because |distance| never exceeds the true distance;
// undecided cells are split `depth` times and then counted by their centre.
// With depth 6 on a 16-cell base grid the resolution is 1/1024 of the longest
// side and the relative error is below 1e-4 for the shapes in the tests.
double integrate_volume(const Shape& shape, int depth = 6);

}  // namespace ohm

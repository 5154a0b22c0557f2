#include "geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ohm {

double Shape::volume() const { return integrate_volume(*this); }

void Shape::tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const {
  nearest_tangent_plane(*this, p, reach, true, out);
}

void nearest_tangent_plane(const Shape& shape, const Vec3& p, double reach, bool inside,
                           std::vector<HalfSpace>& out) {
  const double d = shape.distance(p);
  if (std::abs(d) > reach) return;
  const Vec3 gradient = unit_gradient([&](const Vec3& q) { return shape.distance(q); }, p, 1e-6 * reach);
  if (gradient.isZero(0.0)) return;  // no direction to the boundary
  // Nearest boundary point q = p - d grad; the shape lies on the side the
  // gradient points away from.
  const Vec3 q = p - d * gradient;
  const Vec3 normal = inside ? gradient : Vec3(-gradient);
  out.push_back({normal, normal.dot(q)});
}

namespace {
double cell_volume(const Shape& shape, const Vec3& centre, const Vec3& size, int depth) {
  const double half_diagonal = 0.5 * size.norm();
  const double d = shape.distance(centre);
  if (d <= -half_diagonal) return size.prod();
  if (d >= half_diagonal) return 0.0;
  if (depth == 0) return d <= 0.0 ? size.prod() : 0.0;
  const Vec3 half = 0.5 * size;
  double v = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 offset((corner & 1 ? 0.5 : -0.5) * half.x(), (corner & 2 ? 0.5 : -0.5) * half.y(),
                      (corner & 4 ? 0.5 : -0.5) * half.z());
    v += cell_volume(shape, centre + offset, half, depth - 1);
  }
  return v;
}
}  // namespace

double integrate_volume(const Shape& shape, int depth) {
  const Aabb box = shape.bounds();
  if (box.empty()) return 0.0;
  const Vec3 extent = box.extent();
  const double base = extent.maxCoeff() / 16.0;
  const int nx = std::max(1, static_cast<int>(std::ceil(extent.x() / base)));
  const int ny = std::max(1, static_cast<int>(std::ceil(extent.y() / base)));
  const int nz = std::max(1, static_cast<int>(std::ceil(extent.z() / base)));
  const Vec3 size(extent.x() / nx, extent.y() / ny, extent.z() / nz);
  // One slot per base cell, summed in a fixed order afterwards, so the result
  // does not depend on the thread count.
  std::vector<double> per_cell(static_cast<size_t>(nx) * ny * nz, 0.0);
#pragma omp parallel for schedule(dynamic, 16)
  for (long c = 0; c < static_cast<long>(per_cell.size()); ++c) {
    const long i = c % nx, j = (c / nx) % ny, k = c / (static_cast<long>(nx) * ny);
    const Vec3 centre = box.min + Vec3((i + 0.5) * size.x(), (j + 0.5) * size.y(), (k + 0.5) * size.z());
    per_cell[c] = cell_volume(shape, centre, size, depth);
  }
  double v = 0.0;
  for (double x : per_cell) v += x;
  return v;
}

}  // namespace ohm

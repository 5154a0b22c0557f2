#include "packing/packing_quality.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace ohm {

namespace {
// The shape eroded by `margin`: the points at least `margin` inside it.
class Eroded final : public Shape {
 public:
  Eroded(const Shape& s, double margin) : shape_(s), margin_(margin) {}
  double distance(const Vec3& p) const override { return shape_.distance(p) + margin_; }
  Aabb bounds() const override {
    Aabb b = shape_.bounds();
    b.min.array() += margin_;
    b.max.array() -= margin_;
    return b;
  }
  std::string describe() const override { return "eroded " + shape_.describe(); }

 private:
  const Shape& shape_;
  double margin_;
};
}  // namespace

void measure_packing_quality(Domain& d, const Shape& container) {
  const std::size_t n = d.count(), m = d.bond_count();
  double mean_radius = 0.0;
  for (double r : d.radius) mean_radius += r;
  mean_radius /= static_cast<double>(std::max<std::size_t>(n, 1));

  const Eroded interior(container, 2.0 * mean_radius);
  const double interior_volume = interior.bounds().empty() ? 0.0 : interior.volume();
  double interior_solid = 0.0, max_outside = 0.0;
  std::size_t outside = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dist = container.distance(d.position(i));
    if (dist <= -2.0 * mean_radius) interior_solid += d.element_volume(i);
    const double protrusion = (dist + d.radius[i]) / d.radius[i];
    max_outside = std::max(max_outside, protrusion);
    if (protrusion > 0.01) ++outside;
  }

  double overlap_sum = 0.0, overlap_max = 0.0;
  std::size_t overlapping = 0;
  Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();
  for (std::size_t b = 0; b < m; ++b) {
    const index_t i = d.bonds.first[b], j = d.bonds.second[b];
    const double overlap = (d.radius[i] + d.radius[j] - d.bonds.length[b]) / (0.5 * (d.radius[i] + d.radius[j]));
    if (overlap > 0) {
      overlap_sum += overlap;
      overlap_max = std::max(overlap_max, overlap);
      ++overlapping;
    }
    const Vec3 direction = (d.position(j) - d.position(i)) / d.bonds.length[b];
    fabric += direction * direction.transpose();
  }
  if (m > 0) fabric /= static_cast<double>(m);
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(fabric).eigenvalues();

  d.figures = {
      {"packing_fraction", d.packing_fraction()},
      {"interior_packing_fraction", interior_volume > 0 ? interior_solid / interior_volume : 0.0},
      {"mean_coordination", d.coordination()},
      {"mean_radius", mean_radius},
      {"mean_overlap", overlapping ? overlap_sum / static_cast<double>(overlapping) : 0.0},
      {"max_overlap", overlap_max},
      {"fabric_min", eig[0]},
      {"fabric_mid", eig[1]},
      {"fabric_max", eig[2]},
      {"fabric_ratio", eig[0] > 0 ? eig[2] / eig[0] : INFINITY},
      {"outside_count", static_cast<double>(outside)},
      {"max_outside", max_outside},
  };
}

}  // namespace ohm

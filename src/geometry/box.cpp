#include "geometry/box.h"

#include <sstream>

#include "core/error.h"

namespace ohm {

Box::Box(const Vec3& min, const Vec3& max) : min_(min), max_(max) {
  if (!(min.array() < max.array()).all() || !min.allFinite() || !max.allFinite())
    throw InputError("ohm.box: min must be smaller than max on every axis");
}

double Box::distance(const Vec3& p) const {
  // q: per-axis distance outside the slab (negative inside).
  const Vec3 centre = 0.5 * (min_ + max_), half = 0.5 * (max_ - min_);
  const Vec3 q = (p - centre).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

void Box::tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const {
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = 1.0;
    if (max_[k] - p[k] <= reach) out.push_back({e, max_[k]});
    if (p[k] - min_[k] <= reach) out.push_back({Vec3(-e), -min_[k]});
  }
}

std::string Box::describe() const {
  std::ostringstream s;
  s << "box [" << min_.transpose() << "] - [" << max_.transpose() << "]";
  return s.str();
}

}  // namespace ohm

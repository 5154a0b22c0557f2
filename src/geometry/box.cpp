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

std::string Box::describe() const {
  std::ostringstream s;
  s << "box [" << min_.transpose() << "] - [" << max_.transpose() << "]";
  return s.str();
}

}  // namespace ohm

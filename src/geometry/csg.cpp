#include "geometry/csg.h"

#include <algorithm>
#include <limits>

#include "core/error.h"

namespace ohm {

namespace {
std::string list(const std::vector<ShapePtr>& parts) {
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : ", ") + p->describe();
  return s;
}
void need_two(const std::vector<ShapePtr>& parts, const char* who) {
  if (parts.size() < 2) throw InputError(std::string(who) + ": needs at least two shapes");
}
}  // namespace

Union::Union(std::vector<ShapePtr> parts) : parts_(std::move(parts)) { need_two(parts_, "ohm.union"); }

double Union::distance(const Vec3& p) const {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& s : parts_) d = std::min(d, s->distance(p));
  return d;
}

Aabb Union::bounds() const {
  Aabb b = parts_.front()->bounds();
  for (const auto& s : parts_) {
    b.min = b.min.cwiseMin(s->bounds().min);
    b.max = b.max.cwiseMax(s->bounds().max);
  }
  return b;
}

std::string Union::describe() const { return "union(" + list(parts_) + ")"; }

Intersection::Intersection(std::vector<ShapePtr> parts) : parts_(std::move(parts)) {
  need_two(parts_, "ohm.intersection");
}

double Intersection::distance(const Vec3& p) const {
  double d = -std::numeric_limits<double>::infinity();
  for (const auto& s : parts_) d = std::max(d, s->distance(p));
  return d;
}

Aabb Intersection::bounds() const {
  Aabb b = parts_.front()->bounds();
  for (const auto& s : parts_) {
    b.min = b.min.cwiseMax(s->bounds().min);
    b.max = b.max.cwiseMin(s->bounds().max);
  }
  return b;
}

void Intersection::tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const {
  for (const auto& s : parts_) s->tangent_planes(p, reach, out);
}

std::string Intersection::describe() const { return "intersection(" + list(parts_) + ")"; }

Difference::Difference(ShapePtr kept, ShapePtr removed)
    : kept_(std::move(kept)), removed_(std::move(removed)) {}

double Difference::distance(const Vec3& p) const {
  return std::max(kept_->distance(p), -removed_->distance(p));
}

void Difference::tangent_planes(const Vec3& p, double reach, std::vector<HalfSpace>& out) const {
  kept_->tangent_planes(p, reach, out);
  nearest_tangent_plane(*removed_, p, reach, false, out);
}

std::string Difference::describe() const {
  return "difference(" + kept_->describe() + ", " + removed_->describe() + ")";
}

}  // namespace ohm

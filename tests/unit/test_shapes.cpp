// Signed distances against values worked out by hand, bounds, and volumes:
// closed forms against the octree quadrature that CSG shapes rely on.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "geometry/box.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "geometry/sphere.h"
#include "geometry/torus.h"

using namespace ohm;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("box distance: inside, on faces, outside faces, edges and corners") {
  const Box b(Vec3(0, 0, 0), Vec3(2, 4, 6));
  CHECK_THAT(b.distance({1, 2, 3}), WithinAbs(-1.0, 1e-15));   // nearest face x = 0 or 2
  CHECK_THAT(b.distance({1, 0.5, 3}), WithinAbs(-0.5, 1e-15));
  CHECK_THAT(b.distance({2, 2, 3}), WithinAbs(0.0, 1e-15));
  CHECK_THAT(b.distance({5, 2, 3}), WithinAbs(3.0, 1e-15));     // face
  CHECK_THAT(b.distance({5, 8, 3}), WithinAbs(5.0, 1e-15));     // edge: hypot(3, 4)
  CHECK_THAT(b.distance({-1, -2, -2}), WithinAbs(3.0, 1e-15));  // corner: sqrt(1+4+4)
  CHECK(b.volume() == 48.0);
  CHECK_THROWS_AS(Box(Vec3(0, 0, 0), Vec3(1, -1, 1)), InputError);
}

TEST_CASE("sphere distance and volume") {
  const Sphere s(Vec3(1, 1, 1), 2);
  CHECK_THAT(s.distance({1, 1, 1}), WithinAbs(-2.0, 1e-15));
  CHECK_THAT(s.distance({1, 1, 5}), WithinAbs(2.0, 1e-15));
  CHECK_THAT(s.volume(), WithinRel(32.0 / 3.0 * std::numbers::pi, 1e-15));
  CHECK_THROWS_AS(Sphere(Vec3::Zero(), -1), InputError);
}

TEST_CASE("cylinder distance along each axis, from origin to origin + length") {
  for (Axis a = 0; a < 3; ++a) {
    const Vec3 origin(1, 2, 3);
    const Cylinder c(origin, a, 1.0, 4.0);
    auto at = [&](double along, double radial) {
      Vec3 p = origin;
      p[a] += along;
      p[(a + 1) % 3] += radial;
      return p;
    };
    CHECK_THAT(c.distance(at(2, 0)), WithinAbs(-1.0, 1e-14));    // axis, mid-length: radius wins
    CHECK_THAT(c.distance(at(0.25, 0)), WithinAbs(-0.25, 1e-14)); // near the cap
    CHECK_THAT(c.distance(at(2, 3)), WithinAbs(2.0, 1e-14));     // beside the mantle
    CHECK_THAT(c.distance(at(-3, 0.5)), WithinAbs(3.0, 1e-14));  // below the low cap
    CHECK_THAT(c.distance(at(7, 5)), WithinAbs(5.0, 1e-14));     // beyond the rim: hypot(7-4, 5-1)
    const Aabb b = c.bounds();
    CHECK(b.min[a] == origin[a]);
    CHECK(b.max[a] == origin[a] + 4.0);
    CHECK(b.max[(a + 1) % 3] == origin[(a + 1) % 3] + 1.0);
  }
}

TEST_CASE("torus distance and volume (Pappus)") {
  const Torus t(Vec3(0, 0, 0), 2, 2.0, 0.5);
  CHECK_THAT(t.distance({2, 0, 0}), WithinAbs(-0.5, 1e-15));
  CHECK_THAT(t.distance({0, 0, 0}), WithinAbs(1.5, 1e-15));
  CHECK_THAT(t.distance({0, 3, 0}), WithinAbs(0.5, 1e-15));
  CHECK_THAT(t.distance({2, 0, 1.5}), WithinAbs(1.0, 1e-15));
  CHECK_THAT(t.volume(), WithinRel(2 * std::numbers::pi * std::numbers::pi * 2.0 * 0.25, 1e-15));
  CHECK_THAT(integrate_volume(t), WithinRel(t.volume(), 1e-3));
}

TEST_CASE("octree quadrature reproduces closed-form volumes") {
  // Tolerance 1e-3: the quadrature resolves 1/1024 of the longest side.
  const Cylinder c(Vec3::Zero(), 2, 1e-3, 5e-3);
  CHECK_THAT(integrate_volume(c), WithinRel(c.volume(), 1e-3));
  const Sphere s(Vec3(0.3, 0, 0), 0.7);
  CHECK_THAT(integrate_volume(s), WithinRel(s.volume(), 1e-3));
}

TEST_CASE("CSG: signs, bounds and volumes of union, intersection, difference") {
  auto a = std::make_shared<Sphere>(Vec3(0, 0, 0), 1.0);
  auto b = std::make_shared<Sphere>(Vec3(1, 0, 0), 1.0);
  const Union u({a, b});
  const Intersection i({a, b});
  const Difference d(a, b);
  CHECK(u.contains({1.8, 0, 0}));
  CHECK_FALSE(i.contains({1.8, 0, 0}));
  CHECK(i.contains({0.5, 0, 0}));
  CHECK(d.contains({-0.5, 0, 0}));
  CHECK_FALSE(d.contains({0.5, 0, 0}));
  CHECK_THAT(u.bounds().max.x(), WithinAbs(2.0, 0));
  CHECK_THAT(i.bounds().min.x(), WithinAbs(0.0, 0));
  // Lens of two unit spheres one radius apart: 5 pi / 12.
  const double lens = 5.0 * std::numbers::pi / 12.0;
  CHECK_THAT(i.volume(), WithinRel(lens, 1e-3));
  CHECK_THAT(u.volume(), WithinRel(2 * a->volume() - lens, 1e-3));
  CHECK_THAT(d.volume(), WithinRel(a->volume() - lens, 1e-3));
  CHECK_THROWS_AS(Union({a}), InputError);
}

TEST_CASE("notched cylinder: cylinder minus a torus around its middle") {
  // The torus tube is centred on the mantle, so the part it removes has the
  // inner half-disc as cross-section; Pappus: V = 2 pi (R - 4r/(3 pi)) pi r^2/2
  // = pi^2 R r^2 - 4/3 pi r^3.
  const double R = 1e-3, r = 0.5e-3;
  auto c = std::make_shared<Cylinder>(Vec3::Zero(), 2, R, 5e-3);
  auto t = std::make_shared<Torus>(Vec3(0, 0, 2.5e-3), 2, R, r);
  const Difference notched(c, t);
  CHECK_FALSE(notched.contains({0.9e-3, 0, 2.5e-3}));
  CHECK(notched.contains({0.4e-3, 0, 2.5e-3}));
  CHECK(notched.contains({0.9e-3, 0, 0.5e-3}));
  const double removed = std::numbers::pi * std::numbers::pi * R * r * r - 4.0 / 3.0 * std::numbers::pi * r * r * r;
  CHECK_THAT(notched.volume(), WithinRel(c->volume() - removed, 1e-3));
}

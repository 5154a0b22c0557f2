// ohm.pack: the quality targets of issue 3 on a 2000-element cylinder,
// determinism across thread counts, walls of a non-convex shape, bond
// symmetry, save/load, and refusal of impossible requests.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <random>
#include <map>
#include <set>

#include "core/parallel_for.h"
#include "dem/dem_system.h"
#include "core/error.h"
#include "geometry/box.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "geometry/sphere.h"
#include "geometry/torus.h"
#include "io/state_file.h"
#include "packing/compaction.h"

#include "test_domains.h"

using namespace ohm;

namespace {
std::map<std::string, double> figures(const Domain& d) { return {d.figures.begin(), d.figures.end()}; }

PackParameters cylinder(std::size_t count, std::uint64_t seed = 1) { return test::paper_cylinder_parameters(count, seed); }

// Shared by the tests below: one 2000-element cylinder, packed once.
const Domain& paper_cylinder() {
  static const Domain d = pack(cylinder(2000)).domain;
  return d;
}
}  // namespace

TEST_CASE("2000-element cylinder meets the packing quality targets") {
  const Domain& d = paper_cylinder();
  auto f = figures(d);
  INFO("interior fraction " << f["interior_packing_fraction"] << ", coordination " << f["mean_coordination"]
                            << ", fabric ratio " << f["fabric_ratio"] << ", mean overlap " << f["mean_overlap"]
                            << ", max outside " << f["max_outside"]);
  CHECK(d.count() == 2000);
  // Random close packing away from walls (Scott & Kilgour: 0.64 monodisperse).
  CHECK(f["interior_packing_fraction"] >= 0.61);
  CHECK(f["interior_packing_fraction"] <= 0.65);
  CHECK(f["mean_coordination"] >= 5.8);
  CHECK(f["mean_coordination"] <= 6.6);
  CHECK(f["fabric_ratio"] <= 1.15);
  CHECK(f["mean_overlap"] < 0.01);
  CHECK(f["max_outside"] <= 0.01);
  CHECK(f["outside_count"] == 0);
  // Mean radius near the paper's 106 um for 2000 elements in this cylinder.
  CHECK(f["mean_radius"] == Approx(106e-6).epsilon(0.05));
}

TEST_CASE("bonds are symmetric, unique and within the bond tolerance") {
  const Domain& d = paper_cylinder();
  std::set<std::pair<index_t, index_t>> seen;
  for (std::size_t b = 0; b < d.bond_count(); ++b) {
    const index_t i = d.bonds.first[b], j = d.bonds.second[b];
    CHECK(i < j);
    CHECK(seen.emplace(i, j).second);
    CHECK(d.bonds.length[b] <= (d.radius[i] + d.radius[j]) * (1 + d.bond_tolerance));
  }
  std::int64_t row_entries = 0;
  for (std::size_t i = 0; i < d.count(); ++i) row_entries += d.bonds.degree(static_cast<index_t>(i));
  CHECK(row_entries == static_cast<std::int64_t>(2 * d.bond_count()));
}

TEST_CASE("the same seed gives the same domain bit for bit, for 1 and 2 threads") {
  const ShareEveryLoop share;  // short loops too run on both threads
  PackParameters p = cylinder(400, 5);
  omp_set_num_threads(1);
  const Domain one = pack(p).domain;
  omp_set_num_threads(2);
  const Domain two = pack(p).domain;
  CHECK(one.x == two.x);
  CHECK(one.y == two.y);
  CHECK(one.z == two.z);
  CHECK(one.radius == two.radius);
  CHECK(one.bonds.first == two.bonds.first);
  CHECK(one.bonds.second == two.bonds.second);
  p.seed = 6;
  const Domain other = pack(p).domain;
  CHECK(other.x != one.x);
}

TEST_CASE("walls are respected in a non-convex shape: the notched cylinder") {
  PackParameters p = cylinder(1500);
  auto bar = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  auto ring = std::make_shared<Torus>(Vec3(0, 0, 2.5e-3), 2, 1e-3, 0.5e-3);
  p.shape = std::make_shared<Difference>(bar, ring);
  const Domain d = pack(p).domain;
  auto f = figures(d);
  CHECK(f["max_outside"] <= 0.01);
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(p.shape->distance(d.position(i)) <= 0.01 * d.radius[i]);
  // Some elements fill the neck (radius 0.5 mm at mid-length).
  int in_neck = 0;
  for (std::size_t i = 0; i < d.count(); ++i) in_neck += std::abs(d.z[i] - 2.5e-3) < 1e-4;
  CHECK(in_neck > 10);
}

TEST_CASE("a packed domain saved and reloaded is identical, figures included") {
  const Domain& d = paper_cylinder();
  const std::string path = (std::filesystem::temp_directory_path() / "ohmdem_test_pack.h5").string();
  save_domain(d, path);
  const Domain e = load_domain(path);
  std::filesystem::remove(path);
  std::filesystem::remove(xdmf_path_for(path));
  CHECK(e.x == d.x);
  CHECK(e.radius == d.radius);
  CHECK(e.bonds.first == d.bonds.first);
  CHECK(e.bonds.length == d.bonds.length);
  CHECK(e.figures == d.figures);
}

TEST_CASE("the DEM loop's forces: every pair and the wall, the same bits four pairs at a time as pair by pair") {
  // Spheres dropped at random into a notched cylinder (reduced units),
  // thrown at its wall and growing as in the compaction, overlapping each
  // other and the wall: every 25 steps (the Verlet list and the list of
  // elements near the wall rebuilt as they move), each element's force
  // must be the sum over every other element and the wall, made here pair
  // by pair with no list; and the vectors' steps the plain steps' bits.
  const Cylinder bar(Vec3::Zero(), 2, 6.0, 24.0);
  const Difference notched(std::make_shared<Cylinder>(bar), std::make_shared<Torus>(Vec3(0, 0, 12), 2, 6.0, 3.0));
  DemParameters p;
  p.contact = {1.0, 0.05};
  p.wall = {5.0, 0.1};
  p.global_damping = 0.1;
  p.skin = 0.4;
  auto make = [&](bool wide) {
    DemSystem s(&notched, 1.0);
    std::mt19937_64 random(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    while (s.count() < 300) {
      const Vec3 c(6 * u(random), 6 * u(random), 12 + 12 * u(random));
      if (notched.distance(c) > -0.3) continue;
      const Vec3 v = 0.02 * Vec3(c.x(), c.y(), 0) + 0.05 * Vec3(u(random), u(random), u(random));  // outwards
      s.x.push_back(c.x()), s.y.push_back(c.y()), s.z.push_back(c.z());
      s.vx.push_back(v.x()), s.vy.push_back(v.y()), s.vz.push_back(v.z());
      s.radius.push_back(0.9 + 0.2 * u(random));
      s.mass.push_back(1.0);
    }
    s.fx.assign(s.count(), 0.0), s.fy.assign(s.count(), 0.0), s.fz.assign(s.count(), 0.0);
    s.set_parameters(p);
    DemParameters q = p;
    q.time_step = s.stable_time_step(0.1);
    s.set_parameters(q);
    s.use_wide_lanes(wide);
    s.compute_forces();
    return s;
  };
  auto grow_and_step = [](DemSystem& s) {
    for (double& r : s.radius) r *= 1.0 + 2e-4;
    s.step();
  };
  // Every pair, every element against the wall, at the velocities of the
  // step's end (a step's forces saw those of its half kick); the largest
  // error over the largest force.
  std::size_t contacts = 0, at_wall = 0;
  auto error_against_every_pair = [&](DemSystem s) {
    s.compute_forces();
    const std::size_t n = s.count();
    double scale = 0, worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 f = Vec3::Zero();
      const Vec3 pi(s.x[i], s.y[i], s.z[i]), vi(s.vx[i], s.vy[i], s.vz[i]);
      for (std::size_t j = 0; j < n; ++j) {
        const Vec3 d = pi - Vec3(s.x[j], s.y[j], s.z[j]);
        const double overlap = s.radius[i] + s.radius[j] - d.norm();
        if (j == i || overlap <= 0) continue;
        const Vec3 normal = d.normalized();
        const double approach = -(vi - Vec3(s.vx[j], s.vy[j], s.vz[j])).dot(normal);
        f += p.contact.normal_force(overlap, approach) * normal;
        contacts += j > i;
      }
      const double dw = notched.distance(pi);
      if (dw > -s.radius[i]) {
        const Vec3 outward = unit_gradient([&](const Vec3& q) { return notched.distance(q); }, pi, 1e-4);
        f -= p.wall.normal_force(s.radius[i] + dw, vi.dot(outward)) * outward;
        ++at_wall;
      }
      f -= p.global_damping * s.mass[i] * vi;
      scale = std::max(scale, f.norm());
      worst = std::max(worst, (Vec3(s.fx[i], s.fy[i], s.fz[i]) - f).norm());
    }
    return worst / scale;
  };
  DemSystem wide = make(true), plain = make(false);
  double worst = 0;
  for (int step = 1; step <= 400; ++step) {
    grow_and_step(wide);
    grow_and_step(plain);
    if (step % 25 == 0) worst = std::max(worst, error_against_every_pair(wide));
  }
  INFO(contacts << " contacts and " << at_wall << " elements at the wall in 16 checks");
  CHECK(contacts > 16 * 100);
  CHECK(at_wall > 16 * 20);
  CHECK(worst <= 1e-12);

  const std::size_t n = wide.count();
  auto same = [&](const std::vector<double>& a, const std::vector<double>& b) {
    return std::memcmp(a.data(), b.data(), n * sizeof(double)) == 0;
  };
  CHECK(same(wide.x, plain.x));
  CHECK(same(wide.vz, plain.vz));
  CHECK(same(wide.fx, plain.fx));
  CHECK(same(wide.fz, plain.fz));
  CHECK(wide.statistics().contacts == plain.statistics().contacts);
  CHECK(wide.statistics().mean_overlap == plain.statistics().mean_overlap);
}

TEST_CASE("impossible packings are refused with a message") {
  PackParameters p = cylinder(2000);
  p.radius_spread = -0.1;
  CHECK_THROWS_WITH(pack(p), Catch::Contains("radius_spread must lie in [0, 1)"));
  p = cylinder(3);
  CHECK_THROWS_WITH(pack(p), Catch::Contains("too few to fill"));
  p = cylinder(0);
  p.mean_radius = 1e-9;
  CHECK_THROWS_WITH(pack(p), Catch::Contains("more than this machine can hold"));
  p = cylinder(100);
  auto a = std::make_shared<Sphere>(Vec3::Zero(), 1e-3);
  auto b = std::make_shared<Sphere>(Vec3(5e-3, 0, 0), 1e-3);
  p.shape = std::make_shared<Intersection>(std::vector<ShapePtr>{a, b});
  CHECK_THROWS_WITH(pack(p), Catch::Contains("has no volume"));
  p = cylinder(300);
  p.max_steps = 500;
  CHECK_THROWS_WITH(pack(p), Catch::Contains("did not converge within 500 steps"));
}

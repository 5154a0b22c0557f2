// Lattice domains and bond detection: counts and coordinations known by
// hand, cell-list bonds against a brute-force search, and independence from
// the thread count.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <set>

#include "core/parallel_for.h"
#include "core/error.h"
#include "dem/bond_detection.h"
#include "geometry/box.h"
#include "geometry/cylinder.h"
#include "geometry/sphere.h"
#include "packing/lattice.h"

using namespace ohm;
using Catch::Matchers::WithinRel;

namespace {
LatticeParameters box_lattice(int nx, int ny, int nz, Arrangement a, double s = 1e-4) {
  LatticeParameters p;
  p.spacing = s;
  p.arrangement = a;
  const double edge = a == Arrangement::fcc ? s * std::sqrt(2.0) : s;
  // Room for n conventional cells plus one more layer of spheres.
  const Vec3 extent = a == Arrangement::fcc ? Vec3(nx * edge + s, ny * edge + s, nz * edge + s)
                                            : Vec3(nx * s, ny * s, nz * s);
  p.shape = std::make_shared<Box>(Vec3::Zero(), extent);
  p.material.resistivity = 1e-6;
  return p;
}

// All pairs within reach, the slow way: the reference for the cell list.
std::set<std::pair<index_t, index_t>> brute_force_bonds(const Domain& d) {
  std::set<std::pair<index_t, index_t>> pairs;
  for (std::size_t i = 0; i < d.count(); ++i)
    for (std::size_t j = i + 1; j < d.count(); ++j)
      if ((d.position(i) - d.position(j)).norm() <= (d.radius[i] + d.radius[j]) * (1 + d.bond_tolerance))
        pairs.emplace(static_cast<index_t>(i), static_cast<index_t>(j));
  return pairs;
}
}  // namespace

TEST_CASE("simple cubic lattice filling a box: counts, bonds, coordination, packing fraction") {
  const Domain d = make_lattice(box_lattice(6, 5, 4, Arrangement::cubic));
  REQUIRE(d.count() == 120);
  CHECK(d.bond_count() == 5 * 5 * 4 + 6 * 4 * 4 + 6 * 5 * 3);
  // A filled box: sphere volume / cube volume = pi / 6 exactly.
  CHECK_THAT(d.packing_fraction(), WithinRel(std::numbers::pi / 6, 1e-12));
  const auto h = d.coordination_histogram();
  REQUIRE(h.size() == 7);
  CHECK(h[3] == 8);                               // corners
  CHECK(h[4] == 4 * (4 + 3 + 2));                 // edges without corners
  CHECK(h[5] == 2 * (4 * 3 + 4 * 2 + 3 * 2));     // faces without edges
  CHECK(h[6] == 4 * 3 * 2);                       // interior: six neighbours
  for (std::size_t b = 0; b < d.bond_count(); ++b) CHECK_THAT(d.bonds.length[b], WithinRel(1e-4, 1e-12));
}

TEST_CASE("FCC lattice: interior elements have twelve neighbours at one spacing") {
  const Domain d = make_lattice(box_lattice(4, 4, 4, Arrangement::fcc));
  const double s = 1e-4;
  const Vec3 centre = 0.5 * d.container_bounds.max;
  int interior = 0;
  for (std::size_t i = 0; i < d.count(); ++i) {
    // More than one spacing from every face: a full shell of neighbours.
    const Vec3 p = d.position(i);
    const bool deep = (p.array() > s * 1.01).all() && (p.array() < d.container_bounds.max.array() - s * 1.01).all();
    if (!deep) continue;
    ++interior;
    CHECK(d.bonds.degree(static_cast<index_t>(i)) == 12);
  }
  CHECK(interior > 50);
  for (std::size_t b = 0; b < d.bond_count(); ++b) CHECK_THAT(d.bonds.length[b], WithinRel(s, 1e-12));
  (void)centre;
}

TEST_CASE("FCC packing fraction tends to pi/(3 sqrt 2) far from the walls") {
  // Count elements in a cube in the middle of a large lattice: conventional
  // cells hold 4 spheres of radius a / (2 sqrt 2).
  const Domain d = make_lattice(box_lattice(10, 10, 10, Arrangement::fcc));
  const double a = 1e-4 * std::sqrt(2.0);
  const Vec3 lo = Vec3::Constant(0.5e-4 + 3 * a - 0.25 * a), hi = lo + Vec3::Constant(4 * a);
  int inside = 0;
  for (std::size_t i = 0; i < d.count(); ++i)
    if ((d.position(i).array() >= lo.array()).all() && (d.position(i).array() < hi.array()).all()) ++inside;
  CHECK(inside == 4 * 64);
  const double fraction = inside * 4.0 / 3.0 * std::numbers::pi * std::pow(0.5e-4, 3) / std::pow(4 * a, 3);
  CHECK_THAT(fraction, WithinRel(std::numbers::pi / (3 * std::sqrt(2.0)), 1e-12));
}

TEST_CASE("cell-list bonds equal the brute-force pairs, with no duplicates and symmetric adjacency") {
  // Spheres in a sphere: an irregular boundary, and a bond tolerance wide
  // enough to catch FCC second neighbours (sqrt 2 spacing) too.
  LatticeParameters p;
  p.spacing = 1e-4;
  p.arrangement = Arrangement::fcc;
  p.shape = std::make_shared<Sphere>(Vec3::Zero(), 6e-4);
  p.material.resistivity = 1e-6;
  p.bond_tolerance = 0.45;
  const Domain d = make_lattice(p);
  const auto reference = brute_force_bonds(d);
  REQUIRE(d.bond_count() == reference.size());
  std::set<std::pair<index_t, index_t>> found;
  for (std::size_t b = 0; b < d.bond_count(); ++b) found.emplace(d.bonds.first[b], d.bonds.second[b]);
  CHECK(found == reference);
  // Adjacency: j in row i <=> i in row j, through the same bond.
  for (std::size_t i = 0; i < d.count(); ++i)
    for (std::int64_t k = d.bonds.offset[i]; k < d.bonds.offset[i + 1]; ++k) {
      const index_t j = d.bonds.neighbor[k], b = d.bonds.bond[k];
      CHECK(((d.bonds.first[b] == static_cast<index_t>(i) && d.bonds.second[b] == j) ||
             (d.bonds.second[b] == static_cast<index_t>(i) && d.bonds.first[b] == j)));
    }
  CHECK(d.bonds.offset.back() == static_cast<std::int64_t>(2 * d.bond_count()));
}

TEST_CASE("bond detection gives the same graph for 1 and 2 threads") {
  const ShareEveryLoop share;  // short loops too run on both threads
  LatticeParameters p = box_lattice(12, 12, 12, Arrangement::fcc);
  p.bond_tolerance = 0.45;
  Domain d = make_lattice(p);
  omp_set_num_threads(1);
  detect_bonds(d);
  const BondGraph one = d.bonds;
  omp_set_num_threads(2);
  detect_bonds(d);
  CHECK(d.bonds.first == one.first);
  CHECK(d.bonds.second == one.second);
  CHECK(d.bonds.length == one.length);
  CHECK(d.bonds.neighbor == one.neighbor);
}

TEST_CASE("lattice in a cylinder: every sphere inside, faces at the caps") {
  LatticeParameters p;
  p.spacing = 1e-4;
  p.shape = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  p.material.resistivity = 1e-6;
  const Domain d = make_lattice(p);
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(p.shape->distance(d.position(i)) <= -d.radius[i] * (1 - 1e-6));
  const ElementSet bottom = face_elements(d, Face::zmin), top = face_elements(d, Face::zmax);
  CHECK(bottom.elements.size() == top.elements.size());
  CHECK(bottom.elements.size() * 50 == d.count());  // 50 layers of 1e-4 in 5e-3
  for (index_t i : bottom.elements) CHECK(d.z[i] == Approx(0.5e-4));
}

TEST_CASE("impossible lattices are refused with a message") {
  LatticeParameters p;
  p.shape = std::make_shared<Sphere>(Vec3::Zero(), 1e-4);
  p.spacing = 1e-3;
  CHECK_THROWS_WITH(make_lattice(p), Catch::Contains("larger than the shape"));
  p.spacing = -1;
  CHECK_THROWS_WITH(make_lattice(p), Catch::Contains("spacing must be positive"));
  p.spacing = 1e-7;
  p.max_elements = 1000;
  CHECK_THROWS_WITH(make_lattice(p), Catch::Contains("more than the limit"));
}

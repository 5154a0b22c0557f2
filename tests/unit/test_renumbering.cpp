// Renumbering along the space-filling curve: no physical quantity changes,
// the order depends only on the set of elements, and it brings bonded
// elements close in memory.
#include <catch2/catch.hpp>
#include <algorithm>
#include <numeric>
#include <random>

#include "core/space_filling_curve.h"
#include "dem/bond_detection.h"
#include "geometry/cylinder.h"
#include "packing/lattice.h"

using namespace ohm;

namespace {
Domain cylinder_lattice() {
  LatticeParameters p;
  p.spacing = 1e-4;
  p.arrangement = Arrangement::fcc;
  p.shape = std::make_shared<Cylinder>(Vec3::Zero(), 2, 5e-4, 2e-3);
  p.material.resistivity = 1e-6;
  return make_lattice(p);
}

std::vector<std::int64_t> shuffled(std::size_t n, unsigned seed) {
  std::vector<std::int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

double mean_index_gap(const Domain& d) {
  double sum = 0;
  for (std::size_t b = 0; b < d.bond_count(); ++b) sum += d.bonds.second[b] - d.bonds.first[b];
  return sum / static_cast<double>(d.bond_count());
}
}  // namespace

TEST_CASE("morton codes interleave bits") {
  CHECK(morton_code(1, 0, 0) == 1);
  CHECK(morton_code(0, 1, 0) == 2);
  CHECK(morton_code(0, 0, 1) == 4);
  CHECK(morton_code(3, 0, 0) == 0b1001);
  CHECK(morton_code((1u << 21) - 1, 0, 0) == 0x1249249249249249ULL);
}

TEST_CASE("a shuffled domain renumbered along the curve is the original, bit for bit") {
  const Domain original = cylinder_lattice();
  Domain d = original;
  permute_elements(d, shuffled(d.count(), 7));
  CHECK(d.x != original.x);
  renumber_along_curve(d);
  CHECK(d.x == original.x);
  CHECK(d.y == original.y);
  CHECK(d.z == original.z);
  CHECK(d.radius == original.radius);
  CHECK(d.bonds.first == original.bonds.first);
  CHECK(d.bonds.second == original.bonds.second);
  CHECK(d.bonds.length == original.bonds.length);
}

TEST_CASE("renumbering changes no physical quantity") {
  const Domain original = cylinder_lattice();
  Domain d = original;
  const auto order = shuffled(d.count(), 11);
  permute_elements(d, order);
  CHECK(d.count() == original.count());
  CHECK(d.bond_count() == original.bond_count());
  CHECK(d.packing_fraction() == original.packing_fraction());
  CHECK(d.coordination_histogram() == original.coordination_histogram());
  // Each element keeps its position, radius and number of bonds.
  for (std::size_t k = 0; k < d.count(); ++k) {
    CHECK(d.position(k) == original.position(order[k]));
    CHECK(d.bonds.degree(static_cast<index_t>(k)) == original.bonds.degree(static_cast<index_t>(order[k])));
  }
  // Bonds detected afresh on the permuted domain are the permuted bonds.
  Domain redetected = d;
  detect_bonds(redetected);
  CHECK(redetected.bonds.first == d.bonds.first);
  CHECK(redetected.bonds.second == d.bonds.second);
  CHECK(redetected.bonds.length == d.bonds.length);
  // Faces select the same elements (by position).
  const auto a = face_elements(original, Face::zmin).elements, b = face_elements(d, Face::zmin).elements;
  REQUIRE(a.size() == b.size());
  std::vector<std::int64_t> mapped;
  for (index_t k : b) mapped.push_back(order[k]);
  std::sort(mapped.begin(), mapped.end());
  CHECK(std::equal(mapped.begin(), mapped.end(), a.begin()));
}

TEST_CASE("curve order keeps bonded elements close in memory") {
  Domain d = cylinder_lattice();
  const double curve_gap = mean_index_gap(d);
  permute_elements(d, shuffled(d.count(), 3));
  const double random_gap = mean_index_gap(d);
  // A random order puts partners ~N/3 apart; the curve, a few layers apart.
  CHECK(curve_gap < 0.1 * random_gap);
}

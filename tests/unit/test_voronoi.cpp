// Laguerre (radical Voronoi) surfaces: on lattices the cells are known in
// closed form (cubes, rhombic dodecahedra); on a packing the cells must tile
// the container and not depend on the thread count.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>

#include "core/error.h"
#include "electric/electric_solve.h"
#include "electric/voronoi_surfaces.h"
#include "geometry/box.h"
#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
double resistance_between_z_faces(const Domain& d, const SurfaceModel& surfaces) {
  ElectricalConditions bc;
  bc.potentials.push_back({"top", face_elements(d, Face::zmin).elements, 1.0});
  bc.potentials.push_back({"bottom", face_elements(d, Face::zmax).elements, 0.0});
  ElectricSettings settings;
  settings.solver = {"lu", 1e-12, 0};
  return solve_electric(d, build_network(d, surfaces), bc, settings).resistance;
}
}  // namespace

namespace {
struct Laguerre {
  Domain faces;
  VoronoiSurfaces surfaces;
  explicit Laguerre(const Domain& d, const LaguerreCells& cells = {})
      : Laguerre(d, cells.volume.empty() ? laguerre_cells(d) : cells, 0) {}

 private:
  Laguerre(const Domain& d, const LaguerreCells& cells, int) : faces(face_bonded(d, cells)), surfaces(faces, cells) {}
};
}  // namespace

TEST_CASE("Laguerre cells of a simple-cubic block are its cubes", "[voronoi]") {
  const double s = 1e-4;
  const Domain block = test::cubic_block(4, 5, 6, s);
  const Laguerre laguerre(block);
  const Domain& d = laguerre.faces;
  const VoronoiSurfaces& voronoi = laguerre.surfaces;
  const SurfaceFields f = voronoi.compute(d);
  // The faces are the lattice's six neighbours: the same bonds (diagonal
  // neighbours share an edge at most, which is no face).
  CHECK(d.bonds.first == block.bonds.first);
  CHECK(d.bonds.second == block.bonds.second);
  for (std::size_t b = 0; b < d.bond_count(); ++b) {
    REQUIRE_THAT(f.bond[b], WithinRel(s * s, 1e-12));     // the shared square face
    REQUIRE_THAT(f.first_fraction[b], WithinRel(0.5, 1e-12));
  }
  for (std::size_t i = 0; i < d.count(); ++i)
    REQUIRE_THAT(f.volume_fraction[i], WithinRel(std::numbers::pi / 6, 1e-12));  // sphere / cube (2r)^3
  const VoronoiStatistics& st = voronoi.statistics();
  CHECK_THAT(st.cell_volume, WithinRel(d.container_volume, 1e-12));
  CHECK(st.contact_bonds_without_face == 0);
  CHECK_THAT(st.contact_face_share, WithinRel(1.0, 1e-12));
  // The table is exact on this lattice (alpha = 4 for every element), so both give the same network.
  CHECK_THAT(resistance_between_z_faces(d, voronoi),
             WithinRel(resistance_between_z_faces(d, TableSurfaces(terreros_table())), 1e-12));
}

TEST_CASE("Laguerre cells of an FCC lattice are rhombic dodecahedra", "[voronoi]") {
  LatticeParameters p;
  p.spacing = 1e-4;
  p.arrangement = Arrangement::fcc;
  p.shape = std::make_shared<Box>(Vec3::Zero(), Vec3(6e-4, 6e-4, 6e-4));
  p.material.resistivity = 1e-6;
  const Laguerre laguerre(make_lattice(p));
  const Domain& d = laguerre.faces;
  const VoronoiSurfaces& voronoi = laguerre.surfaces;
  const SurfaceFields f = voronoi.compute(d);
  const double r = p.spacing / 2;
  std::size_t interior = 0;
  for (std::size_t b = 0; b < d.bond_count(); ++b) {
    const index_t i = d.bonds.first[b], j = d.bonds.second[b];
    if (d.bonds.degree(i) < 12 || d.bonds.degree(j) < 12) continue;
    // Two full cells: their rhombic face has area sqrt(2) r^2 (the table's alpha for n = 12).
    REQUIRE_THAT(f.bond[b], WithinRel(std::sqrt(2.0) * r * r, 1e-9));
    ++interior;
  }
  CHECK(interior > 100);
  for (std::size_t i = 0; i < d.count(); ++i)
    if (d.bonds.degree(static_cast<index_t>(i)) == 12 && f.element[i] > 0) {
      // Unclipped cells: volume 4 sqrt(2) r^3, so f_v = pi / (3 sqrt 2). A
      // cell with 12 bonds may still touch the container; skip those.
      const double cell = 4.0 / 3.0 * std::numbers::pi * r * r * r / f.volume_fraction[i];
      if (std::abs(cell / (4 * std::sqrt(2.0) * r * r * r) - 1) < 1e-3)
        REQUIRE_THAT(f.volume_fraction[i], WithinRel(std::numbers::pi / (3 * std::sqrt(2.0)), 1e-9));
    }
  CHECK_THAT(voronoi.statistics().cell_volume, WithinRel(d.container_volume, 1e-12));
}

TEST_CASE("Laguerre cells of a packed cylinder tile it, the same for any thread count", "[voronoi]") {
  const Domain packed = test::packed_cylinder(2000);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const LaguerreCells cells_one = laguerre_cells(packed);
  omp_set_num_threads(2);
  const LaguerreCells cells_two = laguerre_cells(packed);
  omp_set_num_threads(threads);
  REQUIRE(cells_one.first == cells_two.first);
  REQUIRE(cells_one.second == cells_two.second);
  CHECK(std::memcmp(cells_one.area.data(), cells_two.area.data(), cells_one.area.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(cells_one.volume.data(), cells_two.volume.data(), cells_one.volume.size() * sizeof(double)) == 0);
  const Laguerre laguerre(packed, cells_one);
  const Domain& d = laguerre.faces;
  const SurfaceFields a = laguerre.surfaces.compute(d);
  const VoronoiStatistics& st = laguerre.surfaces.statistics();
  // The cylinder wall is cut by five tangent planes per boundary element:
  // the cells overlap the outside a little, never fall short (tangent planes
  // of a convex wall lie outside it).
  INFO("cells / container = " << st.cell_volume / d.container_volume);
  CHECK(st.cell_volume >= d.container_volume * (1 - 1e-12));
  CHECK(st.cell_volume <= d.container_volume * 1.001);
  // Elements in contact share a face (almost always); most of the face area
  // lies between elements that do not touch.
  INFO("contact bonds: " << packed.bond_count() << ", faces: " << d.bond_count());
  CHECK(st.contact_bonds_without_face <= packed.bond_count() / 100);
  CHECK(d.bond_count() > packed.bond_count());
  for (std::size_t k = 0; k < d.bond_count(); ++k) {
    REQUIRE(a.bond[k] > 0);
    REQUIRE(a.first_fraction[k] > 0.3);
    REQUIRE(a.first_fraction[k] < 0.7);
  }
}

TEST_CASE("Laguerre surfaces are refused without a container shape, and for another domain", "[voronoi]") {
  Domain d = test::cubic_block(3, 3, 3);
  const Laguerre laguerre(d);
  const Domain other = test::cubic_block(3, 3, 4);
  CHECK_THROWS_WITH(laguerre.surfaces.compute(other), Contains("made for a domain of 27 elements"));
  d.container = nullptr;  // as loaded from a state file
  CHECK_THROWS_WITH(laguerre_cells(d), Contains("no container shape"));
}

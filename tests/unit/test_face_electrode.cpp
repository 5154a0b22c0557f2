// Face electrodes: the potential imposed on a face of the container, each
// element joined to it by the half-cell between its centre and the face.
// On a simple-cubic block the resistance between two faces is then exactly
// rho L / A (the held centres give rho (L - s) / A); the Joule power still
// sums to V I; conditions that cannot hold are named.
#include <catch2/catch.hpp>
#include <numeric>

#include "core/error.h"
#include "electric/electric_solve.h"
#include "electric/face_electrode.h"
#include "electric/joule_heating.h"
#include "electric/voronoi_surfaces.h"
#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {
constexpr double s = 1e-4, rho = 2e-6;

ElectricSolution solve_between_faces(const Domain& d, const SurfaceModel& surfaces, double volts = 1.0) {
  ElectricalConditions bc;
  bc.potentials.push_back(face_electrode(d, surfaces, face_elements(d, Face::zmin).elements, Face::zmin, volts, "top"));
  bc.potentials.push_back(face_electrode(d, surfaces, face_elements(d, Face::zmax).elements, Face::zmax, 0.0, "bottom"));
  ElectricSettings settings;
  settings.solver = {"cg", 1e-13, 0};
  return solve_electric(d, build_network(d, surfaces), bc, settings);
}
}  // namespace

TEST_CASE("face electrodes on a simple-cubic block: R = rho L / A exactly, table and Laguerre", "[face]") {
  const int nx = 3, ny = 4, nz = 7;
  const Domain d = test::cubic_block(nx, ny, nz, s, rho);
  const double exact = rho * (nz * s) / (nx * s * ny * s);
  const TableSurfaces table(terreros_table());
  const ElectricSolution a = solve_between_faces(d, table);
  // Each column: nz - 1 bonds of rho / s and two half-cells of rho / (2 s).
  CHECK_THAT(a.resistance, WithinRel(exact, 1e-10));
  CHECK(a.kirchhoff_residual < 1e-9);
  CHECK_THAT(-a.electrode_current[1], WithinRel(a.electrode_current[0], 1e-10));

  const LaguerreCells cells = laguerre_cells(d);
  const Domain faces = face_bonded(d, cells);
  const VoronoiSurfaces voronoi(faces, cells);
  CHECK_THAT(solve_between_faces(faces, voronoi).resistance, WithinRel(exact, 1e-10));
}

TEST_CASE("face electrodes: the Joule power, contacts included, sums to V I", "[face]") {
  const Domain d = test::packed_cylinder(600);
  const TableSurfaces table(terreros_table());
  const ElectricalNetwork net = build_network(d, table);
  const ElectricSolution r = solve_between_faces(d, table, 2.0);
  REQUIRE(!r.contact_power.empty());
  const std::vector<double> P = joule_power(d, net, r, 1.0);
  const double total = std::accumulate(P.begin(), P.end(), 0.0);
  CHECK_THAT(total, WithinRel(2.0 * r.electrode_current[0], 1e-9));
  CHECK_THAT(2.0 / r.electrode_current[0], WithinRel(r.resistance, 1e-9));
}

TEST_CASE("face electrodes refuse what cannot hold", "[face]") {
  Domain d = test::cubic_block(3, 3, 3, s, rho);
  const TableSurfaces table(terreros_table());
  // An element on the far side of the block has its centre 2.5 s inside zmin: allowed, it is just far.
  // One whose centre lies on the face is not.
  d.z[0] = 0.0;
  CHECK_THROWS_WITH(face_electrode(d, table, {0}, Face::zmin, 1.0, "top"), Contains("on or beyond the zmin face"));
  ElectricalConditions bc;
  bc.potentials.push_back({"top", {1, 2}, 1.0, {1e-4}});  // one section for two elements
  bc.potentials.push_back({"bottom", {20}, 0.0, {}});
  CHECK_THROWS_WITH(solve_electric(d, build_network(d, table), bc, {}), Contains("1 contact sections for 2 elements"));
}

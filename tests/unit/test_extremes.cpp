// Numerical stability at the extremes (issue 8, point 3): resistivity
// contrasts up to 1e12 in one domain, domains from 1 um to 1 m and
// voltages from 1 uV to 1 kV, an isolated element and an open circuit,
// nearly coincident elements (and exactly coincident ones refused),
// elements with one bond, explicit heat steps just under the stable limit,
// and a million heat steps that must conserve energy to round-off.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.h"
#include "electric/electric_solve.h"
#include "thermal/heat_conduction.h"
#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {
const TableSurfaces terreros(terreros_table());

ElectricSettings with_solver(const char* name, double tolerance = 1e-12) {
  ElectricSettings s;
  s.solver.name = name;
  s.solver.tolerance = tolerance;
  return s;
}

ElectricalConditions between(const Domain& d, Face a, Face b, double va = 1.0, double vb = 0.0) {
  ElectricalConditions bc;
  bc.potentials.push_back({"a", face_elements(d, a).elements, va});
  bc.potentials.push_back({"b", face_elements(d, b).elements, vb});
  return bc;
}

// Four equal spheres (radius s/2) on the x axis at 0, s, s + gap, 2 s + gap,
// bonded as a chain by hand. Each has 1 or 2 bonds, so alpha = 4 and
// S = 4 r^2 = s^2: R = rho (2 s + gap) / s^2.
Domain chain_with_gap(double s, double gap, double rho) {
  Domain d;
  const double x[] = {0, s, s + gap, 2 * s + gap};
  for (double xi : x) {
    d.x.push_back(xi);
    d.y.push_back(0);
    d.z.push_back(0);
    d.radius.push_back(s / 2);
    d.material.push_back(0);
  }
  Material m;
  m.resistivity = rho;
  d.materials = {m};
  d.bonds.first = {0, 1, 2};
  d.bonds.second = {1, 2, 3};
  d.bonds.length = {s, gap, s};
  d.bonds.build_adjacency(4);
  d.container_bounds.min = Vec3(-s / 2, -s / 2, -s / 2);
  d.container_bounds.max = Vec3(2.5 * s + gap, s / 2, s / 2);
  return d;
}

ElectricalConditions ends_of_chain(double v = 1.0) {
  ElectricalConditions bc;
  bc.potentials.push_back({"left", {0}, v});
  bc.potentials.push_back({"right", {3}, 0.0});
  return bc;
}

// A simple-cubic block of AISI 304L (spacing 0.1 mm).
Domain steel_block(int nx, int ny, int nz) {
  Domain d = test::cubic_block(nx, ny, nz, 1e-4, 0.73e-6);
  d.materials[0].density = 7900;
  d.materials[0].specific_heat = 500;
  d.materials[0].conductivity = 15;
  return d;
}

Domain scaled(const Domain& d, double f) {
  Domain out = d;
  for (std::size_t i = 0; i < d.count(); ++i) {
    out.x[i] *= f;
    out.y[i] *= f;
    out.z[i] *= f;
    out.radius[i] *= f;
  }
  for (double& l : out.bonds.length) l *= f;
  out.container_bounds.min *= f;
  out.container_bounds.max *= f;
  out.container_volume *= f * f * f;
  return out;
}
}  // namespace

TEST_CASE("resistivity contrasts up to 1e12 in one domain: R follows the series and parallel formulas") {
  // A 3 x 3 x 8 block: rho1 below z = 4 s, rho2 above (series), or rho2 in
  // the 3 columns at x = 2.5 s and rho1 in the 6 others (parallel: every
  // column has the same linear potential, so the bonds between columns
  // carry nothing).
  const double s = 1e-4, rho1 = 1e-6;
  for (double contrast : {1e3, 1e6, 1e9, 1e12}) {
    const double rho2 = rho1 * contrast;
    for (bool series : {true, false}) {
      Domain d = test::cubic_block(3, 3, 8, s, rho1);
      Material other = d.materials[0];
      other.resistivity = rho2;
      d.materials.push_back(other);
      for (std::size_t i = 0; i < d.count(); ++i)
        d.material[i] = (series ? d.z[i] > 4 * s : d.x[i] > 2 * s) ? 1 : 0;
      const ElectricalNetwork net = build_network(d, terreros);
      // Series: each of the 9 columns is 3 rho1/s + (rho1 + rho2)/(2 s) + 3 rho2/s.
      // Parallel: 6 columns of 7 rho1/s beside 3 columns of 7 rho2/s.
      const double expected =
          series ? (3 * rho1 / s + 0.5 * (rho1 + rho2) / s + 3 * rho2 / s) / 9
                 : 1.0 / (6.0 / (7 * rho1 / s) + 3.0 / (7 * rho2 / s));
      for (const char* solver : {"cg", "amg-cg", "ssor-cg", "ldlt"}) {
        INFO("contrast " << contrast << (series ? " series " : " parallel ") << solver);
        const auto r = solve_electric(d, net, between(d, Face::zmin, Face::zmax), with_solver(solver));
        CHECK(r.report.converged);
        if (std::string(solver) != "ldlt") CHECK(r.report.residual <= 1e-12);
        CHECK_THAT(r.resistance, WithinRel(expected, 1e-9));
        // Current conservation between the electrodes, to the round-off of
        // the low-resistance side: its drops are 1/contrast of the
        // potentials, so its current is good to ~eps x contrast.
        const double balance = std::abs(r.electrode_current[0] + r.electrode_current[1]) / std::abs(r.electrode_current[0]);
        CHECK(balance <= std::max(1e-9, 1e3 * 2.2e-16 * contrast));
      }
    }
  }
}

TEST_CASE("a domain scaled from 1 um to 1 m and voltages from 1 uV to 1 kV: results scale exactly") {
  // R = rho l / S scales as 1 / size; currents as the voltage.
  static const Domain base = test::packed_cylinder(603);
  const ElectricalNetwork net = build_network(base, terreros);
  const auto reference = solve_electric(base, net, between(base, Face::zmin, Face::zmax), with_solver("cg"));
  const double size = 5e-3;  // the cylinder's length
  for (double length : {1e-6, 1e-4, 1e-2, 1.0}) {
    INFO("length " << length << " m");
    const double f = length / size;
    const Domain d = scaled(base, f);
    const auto r = solve_electric(d, build_network(d, terreros), between(d, Face::zmin, Face::zmax), with_solver("cg"));
    CHECK_THAT(r.resistance * f, WithinRel(reference.resistance, 1e-9));
  }
  for (double volts : {1e-6, 1e-3, 1.0, 1e3}) {
    INFO("voltage " << volts << " V");
    const auto r = solve_electric(base, net, between(base, Face::zmin, Face::zmax, volts), with_solver("cg"));
    CHECK_THAT(r.electrode_current[0] / volts, WithinRel(reference.electrode_current[0], 1e-9));
    CHECK_THAT(r.resistance, WithinRel(reference.resistance, 1e-9));
    for (std::size_t i = 0; i < base.count(); ++i)
      if (std::isfinite(reference.potential[i]))
        CHECK(std::abs(r.potential[i] / volts - reference.potential[i]) < 1e-9);
  }
}

TEST_CASE("an isolated element and an open circuit: no current, infinite resistance, no failure") {
  // One element, held: nothing to solve.
  Domain one = chain_with_gap(1e-4, 1e-4, 1e-6);
  one.x.resize(1), one.y.resize(1), one.z.resize(1), one.radius.resize(1), one.material.resize(1);
  one.bonds = BondGraph{};
  one.bonds.build_adjacency(1);
  ElectricalConditions held;
  held.potentials.push_back({"only", {0}, 1.0});
  const auto r1 = solve_electric(one, build_network(one, terreros), held, with_solver("cg"));
  CHECK(r1.potential[0] == 1.0);
  CHECK(r1.electrode_current[0] == 0.0);
  CHECK(std::isnan(r1.resistance));  // one electrode: no resistance to speak of
  // The chain cut in the middle (bond 1 removed): the two halves each touch
  // an electrode, no current flows, R = V / 0 = infinity.
  Domain cut = chain_with_gap(1e-4, 1e-4, 1e-6);
  cut.bonds.first = {0, 2};
  cut.bonds.second = {1, 3};
  cut.bonds.length = {1e-4, 1e-4};
  cut.bonds.build_adjacency(4);
  for (const char* solver : {"cg", "amg-cg", "ssor-cg", "ldlt"}) {
    INFO(solver);
    const auto r = solve_electric(cut, build_network(cut, terreros), ends_of_chain(), with_solver(solver));
    // Found from the graph: R is +infinity, not V over a round-off current.
    CHECK(r.open_circuit);
    CHECK(r.resistance == std::numeric_limits<double>::infinity());
    // Each half sits at its electrode's potential; a bond of c = 100 S
    // carries at most round-off (1 ulp of 1 V across it: 1e-14 A).
    CHECK(std::abs(r.potential[1] - 1.0) < 1e-15);
    CHECK(std::abs(r.potential[2]) < 1e-15);
    CHECK(std::abs(r.electrode_current[0]) < 1e-13);
  }
  // A closed circuit is not reported open.
  const Domain whole = chain_with_gap(1e-4, 1e-4, 1e-6);
  CHECK_FALSE(solve_electric(whole, build_network(whole, terreros), ends_of_chain(), with_solver("cg")).open_circuit);
}

TEST_CASE("nearly coincident elements: the bond's resistance tends to zero, exactly coincident ones are refused") {
  // The middle bond's conductance grows as s / gap: K's condition number
  // does too. A direct solver keeps R to 1e-10 down to gap = 1e-14 s; an
  // iterative one to 1e-10 or to about 100 eps s / gap, whichever is larger
  // (round-off in a Krylov method scales with the condition number).
  const double s = 1e-4, rho = 1e-6;
  for (double gap : {1e-2 * s, 1e-6 * s, 1e-10 * s, 1e-14 * s}) {
    INFO("gap " << gap / s << " s");
    const Domain d = chain_with_gap(s, gap, rho);
    const double exact = rho * (2 * s + gap) / (s * s);
    for (const char* solver : {"lu", "cg", "amg-cg", "ssor-cg"}) {
      INFO(solver);
      const bool direct = std::string(solver) == "lu";
      if (!direct && gap < 1e-12 * s) continue;  // the bound is no longer a statement
      const auto r = solve_electric(d, build_network(d, terreros), ends_of_chain(), with_solver(solver));
      const double bound = direct ? 1e-10 : std::max(1e-10, 100 * 2.2e-16 * s / gap);
      CHECK(std::abs(r.resistance - exact) <= bound * exact);
      // The middle pair sits at one potential, to the gap's share.
      CHECK(std::abs(r.potential[1] - r.potential[2]) <= 1.01 * gap / (2 * s + gap) + 1e-12);
    }
  }
  const Domain coincident = chain_with_gap(s, 0.0, rho);
  CHECK_THROWS_WITH(build_network(coincident, terreros),
                    Contains("bond 1 between elements 1 and 2 has length 0") && Contains("coincident centres"));
}

TEST_CASE("an element with one bond hangs at its neighbour's potential and carries no current") {
  // A 3 x 3 x 6 block, then one more element bonded to a side element only.
  const double s = 1e-4;
  Domain d = test::cubic_block(3, 3, 6, s, 1e-6);
  std::size_t side = 0;
  for (std::size_t i = 0; i < d.count(); ++i)
    if (d.x[i] > 2 * s && d.z[i] > 2 * s && d.z[i] < 3 * s && std::abs(d.y[i] - 1.5 * s) < 0.1 * s) side = i;
  const index_t extra = static_cast<index_t>(d.count());
  d.x.push_back(d.x[side] + s);
  d.y.push_back(d.y[side]);
  d.z.push_back(d.z[side]);
  d.radius.push_back(s / 2);
  d.material.push_back(0);
  d.bonds.first.push_back(static_cast<index_t>(side));
  d.bonds.second.push_back(extra);
  d.bonds.length.push_back(s);
  // Keep the bonds sorted by (first, second), as build_adjacency requires.
  std::vector<std::size_t> order(d.bonds.bond_count());
  for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::pair(d.bonds.first[a], d.bonds.second[a]) < std::pair(d.bonds.first[b], d.bonds.second[b]);
  });
  BondGraph sorted;
  for (std::size_t b : order) {
    sorted.first.push_back(d.bonds.first[b]);
    sorted.second.push_back(d.bonds.second[b]);
    sorted.length.push_back(d.bonds.length[b]);
  }
  sorted.build_adjacency(d.count());
  d.bonds = std::move(sorted);
  const auto r = solve_electric(d, build_network(d, terreros), between(d, Face::zmin, Face::zmax), with_solver("cg"));
  CHECK(std::abs(r.potential[extra] - r.potential[side]) < 1e-12);
  CHECK(std::abs(r.current[d.bonds.bond[d.bonds.offset[extra]]]) < 1e-12 * std::abs(r.electrode_current[0]));
  CHECK_THAT(r.resistance, WithinRel(5 * 1e-6 / s / 9, 1e-10));  // the block's own R: the extra element adds nothing
}

TEST_CASE("explicit heat steps at 0.99 of the stable limit keep every temperature within the initial range") {
  // Adiabatic, no source: at or below dt_max each new temperature is a
  // weighted mean of old ones, so the range can only shrink.
  const Domain d = steel_block(4, 4, 6);
  const ThermalConditions none;
  const HeatConduction heat(d, build_thermal_network(d, terreros), none);
  std::vector<double> T(d.count());
  for (std::size_t i = 0; i < d.count(); ++i) T[i] = i % 2 ? 400.0 : 300.0;  // the roughest field there is
  const std::vector<double> Q(d.count(), 0.0);
  const double dt = 0.99 * heat.explicit_step_limit();
  for (int k = 0; k < 2000; ++k) {
    heat.step_explicit(T, Q, dt);
    for (double t : T) REQUIRE((t >= 300.0 - 1e-9 && t <= 400.0 + 1e-9));
  }
  // And it has relaxed to the uniform mean.
  for (double t : T) CHECK(std::abs(t - 350.0) < 1e-6);
}

TEST_CASE("a million explicit heat steps conserve the stored heat to round-off") {
  // 3 x 3 x 4 steel elements, adiabatic, a heat source on one element.
  // sum C T must equal its start plus Q t; round-off is unbiased, so it
  // drifts as a random walk: ~sqrt(10^6) x 36 x 1e-16 ~ 1e-13 relative.
  const Domain d = steel_block(3, 3, 4);
  const ThermalConditions none;
  const HeatConduction heat(d, build_thermal_network(d, terreros), none);
  std::vector<double> T(d.count(), 300.0), Q(d.count(), 0.0);
  Q[0] = 1e-3;  // W
  const double dt = heat.explicit_step_limit();
  const double start = heat.stored_heat(T);
  const long steps = 1'000'000;
  for (long k = 0; k < steps; ++k) heat.step_explicit(T, Q, dt);
  const double expected = start + Q[0] * dt * static_cast<double>(steps);
  CHECK_THAT(heat.stored_heat(T), WithinRel(expected, 1e-11));
}

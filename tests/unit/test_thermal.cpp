// Joule heating and heat conduction on simple-cubic blocks, where the
// network is known by hand (S = s^2, l = s, f_v = pi/6: g = lambda s,
// C = rho_c c s^3): the split of the Joule power, energy conservation, the
// adiabatic heating rate, the steady parabola, explicit against implicit,
// the explicit step limit, fixed temperatures, and what the time loop runs.
#include <cstring>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "electric/joule_heating.h"
#include "io/hdf5_file.h"
#include "io/state_file.h"
#include "scene/time_loop.h"
#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {
// AISI 304L (DESIGN 2.2): rho_e, rho, c, lambda.
constexpr double rho_e = 0.73e-6, density = 7900, heat = 500, lambda = 15, spacing = 1e-4;

std::shared_ptr<Domain> steel_block(int nx, int ny, int nz, double conductivity = lambda) {
  auto d = std::make_shared<Domain>(test::cubic_block(nx, ny, nz, spacing, rho_e));
  d->materials[0].density = density;
  d->materials[0].specific_heat = heat;
  d->materials[0].conductivity = conductivity;
  return d;
}

// Both z faces held at `volts` and 0 V, thermal on and adiabatic.
Scene heated(std::shared_ptr<Domain> d, double volts, Stepping stepping = Stepping::explicit_euler) {
  Scene s;
  s.domain = std::move(d);
  s.electric.emplace();
  s.electric->settings.solver = {"lu", 1e-12, 0};
  s.electric->surfaces = std::make_shared<TableSurfaces>(terreros_table());
  s.electric->conditions.potentials.push_back({"top", face_elements(*s.domain, Face::zmin).elements, volts});
  s.electric->conditions.potentials.push_back({"bottom", face_elements(*s.domain, Face::zmax).elements, 0.0});
  s.thermal.emplace();
  s.thermal->settings.stepping = stepping;
  s.thermal->settings.solver = {"cg", 1e-14, 0};
  s.thermal->surfaces = s.electric->surfaces;
  return s;
}

RunSettings quiet(double duration, double dt = 0.0) {
  RunSettings r;
  r.duration = duration;
  r.dt = dt;
  r.progress = false;
  return r;
}

// The z layer of an element of a block (0-based).
int layer(const Domain& d, std::size_t i) { return static_cast<int>(std::floor(d.z[i] / spacing)); }
}  // namespace

TEST_CASE("thermal network of a cubic block: g = lambda s, C = rho c s^3, step limit C / (6 g)") {
  Scene s = heated(steel_block(4, 4, 4), 1.0);
  const HeatConduction h = s.heat_conduction();
  for (double g : h.network().conductance) CHECK_THAT(g, WithinRel(lambda * spacing, 1e-12));
  for (double c : h.network().capacity) CHECK_THAT(c, WithinRel(density * heat * std::pow(spacing, 3), 1e-12));
  // The interior elements have 6 bonds: the smallest C / sum g.
  CHECK_THAT(h.explicit_step_limit(), WithinRel(density * heat * spacing * spacing / (6 * lambda), 1e-12));
}

TEST_CASE("Joule power: the heat handed to the elements sums to eta V I, with two materials too") {
  Scene s = heated(steel_block(3, 3, 6), 2.0);
  // The upper half five times as resistive: half-bonds split unequally.
  Material other = s.domain->materials[0];
  other.name = "resistive";
  other.resistivity = 5 * rho_e;
  s.domain->materials.push_back(other);
  for (std::size_t i = 0; i < s.domain->count(); ++i)
    if (layer(*s.domain, i) >= 3) s.domain->material[i] = 1;
  s.thermal->settings.eta = 0.7;
  const std::vector<double> P = s.joule_power();
  const ElectricSolution& r = *s.electric->solution;
  double total = 0;
  for (double p : P) total += p;
  CHECK_THAT(total, WithinRel(0.7 * 2.0 * r.electrode_current[0], 1e-12));
  // The bond across the materials: its halves in the ratio rho : 5 rho.
  const BondGraph& g = s.domain->bonds;
  for (std::size_t b = 0; b < g.bond_count(); ++b)
    if (layer(*s.domain, g.first[b]) == 2 && layer(*s.domain, g.second[b]) == 3)
      CHECK_THAT(s.electric->network->first_share[b], WithinRel(1.0 / 6.0, 1e-12));
}

TEST_CASE("adiabatic heating: stored heat rises by exactly the heat put in, explicit and implicit") {
  // Implicit steps with cg, with ssor-cg (whose diagonal carries C / dt) and
  // deflated-ssor-cg (whose coarse matrix carries it too).
  const std::pair<Stepping, const char*> ways[] = {{Stepping::explicit_euler, "cg"},
                                                   {Stepping::implicit_euler, "cg"},
                                                   {Stepping::implicit_euler, "ssor-cg"},
                                                   {Stepping::implicit_euler, "deflated-ssor-cg"}};
  for (const auto& [stepping, solver] : ways) {
    INFO(stepping_name(stepping) << " " << solver);
    Scene s = heated(steel_block(3, 3, 8), 1e-3, stepping);
    s.thermal->settings.solver.name = solver;
    const HeatConduction h = s.heat_conduction();
    const double before = h.stored_heat(s.temperature());
    const double limit = h.explicit_step_limit();
    const RunReport r = run(s, quiet(40 * limit, stepping == Stepping::explicit_euler ? 0.0 : 4 * limit));
    const double added = h.stored_heat(s.temperature()) - before;
    const double V = 1e-3, I = s.electric->solution->electrode_current[0];
    CHECK_THAT(added, WithinRel(V * I * s.time, 1e-9));
    CHECK_THAT(s.thermal->heat_in, WithinRel(V * I * s.time, 1e-12));
    CHECK(r.thermal_steps == (stepping == Stepping::explicit_euler ? 40u : 10u));
  }
}

TEST_CASE("implicit steps keep their solver's set-up: the same bits as a solver set up afresh at each step") {
  // step_implicit keeps C/dt + K and its solver (the SSOR split, the
  // multigrid hierarchy) between steps of one dt; a HeatConduction made
  // anew for every step sets everything up again. Both must agree.
  for (const char* solver : {"cg", "ssor-cg", "deflated-ssor-cg", "amg-cg"}) {
    INFO(solver);
    Scene s = heated(steel_block(3, 3, 8), 1e-3, Stepping::implicit_euler);
    SolverSettings settings;
    settings.name = solver;
    settings.tolerance = 1e-12;
    const HeatConduction kept = s.heat_conduction();
    const std::vector<double> Q = kept.sources(s.joule_power());
    const double dt = 4 * kept.explicit_step_limit();
    std::vector<double> T_kept = s.temperature(), T_fresh = s.temperature();
    for (int step = 0; step < 4; ++step) {
      // (the last step deflates on cubes of 8 elements, 9 of them, where the
      // automatic size makes one: the kept cells must follow)
      if (step == 3) settings.aggregate_rows = 8;
      kept.step_implicit(T_kept, Q, dt, settings);
      s.heat_conduction().step_implicit(T_fresh, Q, dt, settings);
    }
    CHECK(std::memcmp(T_kept.data(), T_fresh.data(), T_kept.size() * sizeof(double)) == 0);
    CHECK(T_kept != s.temperature());  // it heated
  }
}

TEST_CASE("adiabatic heating without conduction: each element between the electrodes rises at (V/l)^2 / (rho_e rho c)") {
  // A conductivity 10^-20 of steel's: no heat moves in the time simulated,
  // so every interior element shows the local rate of DESIGN 1.4.
  Scene s = heated(steel_block(3, 3, 7, lambda * 1e-20), 0.5);
  const RunReport r = run(s, quiet(1e-3, 1e-4));
  CHECK(r.thermal_steps == 10);
  const double l = 6 * spacing;  // between the electrode layers' centres
  const double rate = (0.5 / l) * (0.5 / l) / (rho_e * density * heat);
  const std::vector<double>& T = s.temperature();
  for (std::size_t i = 0; i < s.domain->count(); ++i) {
    const int k = layer(*s.domain, i);
    // Electrode layers hold one half-bond each: half the rate.
    const double expected = 293.15 + (k == 0 || k == 6 ? 0.5 : 1.0) * rate * 1e-3;
    CHECK_THAT(T[i] - 293.15, WithinRel(expected - 293.15, 1e-10));
  }
}

TEST_CASE("steady state between two held faces: the parabola theta0 + (V/l)^2 z (l - z) / (2 rho_e lambda), exact at the nodes") {
  Scene s = heated(steel_block(2, 2, 11), 0.01);
  s.thermal->conditions.fixed.push_back({"top", face_elements(*s.domain, Face::zmin).elements, 293.15});
  s.thermal->conditions.fixed.push_back({"bottom", face_elements(*s.domain, Face::zmax).elements, 293.15});
  const HeatConduction h = s.heat_conduction();
  const double l = 10 * spacing, V = 0.01;
  const double peak = (V / l) * (V / l) * (l / 2) * (l / 2) / (2 * rho_e * lambda);
  for (const char* solver : {"cg", "ssor-cg"}) {
    INFO(solver);
    std::vector<double> T(s.domain->count(), 293.15);
    SolverSettings settings = s.thermal->settings.solver;
    settings.name = solver;
    h.steady(T, h.sources(s.joule_power()), settings);
    for (std::size_t i = 0; i < s.domain->count(); ++i) {
      const double z = layer(*s.domain, i) * spacing;
      const double expected = (V / l) * (V / l) * z * (l - z) / (2 * rho_e * lambda);
      CHECK(std::abs(T[i] - 293.15 - expected) < 1e-10 * peak);
    }
  }
  // No fixed temperature and a heat source: no steady state, said so.
  Scene adiabatic = heated(steel_block(2, 2, 5), 0.01);
  const HeatConduction ha = adiabatic.heat_conduction();
  CHECK_THROWS_WITH(ha.steady(adiabatic.temperature(), ha.sources(adiabatic.joule_power()), {}),
                    Contains("no fixed temperature"));
}

TEST_CASE("explicit and implicit steps converge to each other as dt shrinks (first order)") {
  auto difference = [](double dt_over_limit) {
    std::vector<double> T[2];
    int k = 0;
    for (Stepping stepping : {Stepping::explicit_euler, Stepping::implicit_euler}) {
      Scene s = heated(steel_block(2, 2, 12), 0.0, stepping);
      s.electric.reset();  // heated through a flux, cooled through a held face
      s.thermal->conditions.fixed.push_back({"cold", face_elements(*s.domain, Face::zmin).elements, 293.15});
      s.thermal->conditions.fluxes.push_back({"hot", face_elements(*s.domain, Face::zmax).elements, 0.5});
      const double limit = s.heat_conduction().explicit_step_limit();
      run(s, quiet(64 * limit, dt_over_limit * limit));
      T[k++] = s.temperature();
    }
    double worst = 0;
    for (std::size_t i = 0; i < T[0].size(); ++i) worst = std::max(worst, std::abs(T[0][i] - T[1][i]));
    return worst;
  };
  // Below half the limit every mode decays in both schemes: the asymptotic regime.
  const double d1 = difference(0.5), d2 = difference(0.25), d4 = difference(0.125);
  CHECK(d1 > 0);
  CHECK(d1 / d2 > 1.6);
  CHECK(d1 / d2 < 2.4);
  CHECK(d2 / d4 > 1.6);
  CHECK(d2 / d4 < 2.4);
}

TEST_CASE("an explicit step above the limit is refused unless forced; fixed temperatures stay fixed") {
  Scene s = heated(steel_block(3, 3, 5), 0.01);
  const std::vector<index_t> held = face_elements(*s.domain, Face::zmin).elements;
  s.thermal->conditions.fixed.push_back({"held", held, 300.0});
  const double limit = s.heat_conduction().explicit_step_limit();
  CHECK_THROWS_WITH(run(s, quiet(10 * limit, 1.01 * limit)), Contains("exceeds the explicit step limit"));
  CHECK(s.time == 0.0);
  RunSettings forced = quiet(4 * limit, 1.01 * limit);
  forced.force_step = true;
  CHECK(run(s, forced).thermal_steps == 4);
  run(s, quiet(10 * limit));
  s.thermal->settings.stepping = Stepping::implicit_euler;
  run(s, quiet(10 * limit, 5 * limit));
  for (index_t i : held) CHECK(s.temperature()[i] == 300.0);
  CHECK_THROWS_WITH(run(s, quiet(1e-3)), Contains("implicit stepping needs dt"));
  CHECK_THROWS_WITH(run(s, quiet(-1.0)), Contains("duration must be positive"));
}

TEST_CASE("the time loop runs only what the scene models") {
  Scene s = heated(steel_block(3, 3, 5), 0.01);
  const RunReport r = run(s, quiet(1e-3));
  CHECK(r.electric_solves == 1);  // solved once: nothing changes the network
  CHECK(r.mechanical_steps == 0);
  CHECK(r.thermal_steps == static_cast<std::size_t>(std::ceil(1e-3 / r.step_limit * (1 - 1e-12))));
  CHECK_THAT(s.time, WithinRel(1e-3, 1e-12));
  CHECK_THAT(r.plan, Contains("explicit thermal steps") && Contains("mechanics not modelled"));
  const RunReport again = run(s, quiet(1e-3));
  CHECK(again.electric_solves == 0);
  Scene electric_only = s;
  electric_only.thermal.reset();
  CHECK_THROWS_WITH(run(electric_only, quiet(1e-3)), Contains("no model that evolves in time"));
  // The state file holds the temperatures and the time reached.
  const std::string path = (std::filesystem::temp_directory_path() / "ohmdem-test-thermal.h5").string();
  save_scene(s, path);
  const h5::File f = h5::File::open_read(path);
  std::vector<hsize_t> dims;
  CHECK(f.read_double("/elements/temperature", dims) == s.temperature());
  CHECK(f.read_attribute_double("/", "time") == s.time);
  std::filesystem::remove(path);
  std::filesystem::remove(xdmf_path_for(path));
}

TEST_CASE("temperature-dependent resistivity: R follows rho_0 (1 + beta (theta - theta_0)), re-solved as it heats") {
  auto d = steel_block(3, 3, 6, lambda * 1e-20);  // no conduction: each element heats at its own rate
  d->materials[0].resistivity_coefficient = 2e-3;
  d->materials[0].reference_temperature = 293.15;
  d->materials[0].validate();
  Scene s = heated(d, 0.3);
  // At a uniform 393.15 K every resistor is 1.2 times its 293.15 K value.
  s.thermal->settings.initial = 393.15;
  const double hot = s.solve_electric().resistance;
  const double cold = 5 * rho_e / (9 * spacing);  // 5 bonds in series, 9 columns, by hand
  CHECK_THAT(hot, WithinRel(1.2 * cold, 1e-12));
  // Heating by about 25 K in 400 steps, resistivity up about 4 %: solved
  // again whenever an element's resistivity has moved by 1e-3 (some 30
  // times), and never in between.
  s.electric->resolve_tolerance = 1e-3;
  const RunReport r = run(s, quiet(2e-4, 5e-7));
  INFO(r.plan);
  CHECK(r.thermal_steps == 400);
  CHECK(r.electric_solves > 20);
  CHECK(r.electric_solves < 400);
  CHECK_THAT(r.plan, Contains("resistivity follows temperature"));
  const double last = s.electric->solution->resistance;
  const double fresh = s.solve_electric().resistance;
  CHECK(std::abs(last - fresh) <= 1e-3 * fresh);
  CHECK(fresh > hot);  // steel's resistivity rises with temperature
  // A coefficient without its reference temperature is refused.
  Material m = d->materials[0];
  m.reference_temperature = Material::unset;
  CHECK_THROWS_WITH(m.validate(), Contains("needs reference_temperature"));
  m.reference_temperature = 293.15;
  m.resistivity_coefficient = -1e-2;  // allowed: carbon-like
  CHECK_NOTHROW(m.validate());
  CHECK_THROWS_WITH(m.resistivity_at(400), Contains("not positive"));
}

TEST_CASE("a run writes its time series: the first step, every N-th and the last, with a temporal XDMF") {
  Scene s = heated(steel_block(3, 3, 5), 0.01);
  const std::string path = (std::filesystem::temp_directory_path() / "ohmdem-test-series.h5").string();
  const double limit = s.heat_conduction().explicit_step_limit();
  RunSettings r = quiet(22 * limit);
  r.output = path;
  r.every = 5;
  const RunReport report = run(s, r);
  CHECK(report.outputs == 6);  // t = 0, steps 5, 10, 15, 20 and the last (22)
  {
    const h5::File f = h5::File::open_read(path);
    std::vector<hsize_t> dims;
    CHECK(f.read_attribute_double("/steps/0", "time") == 0.0);
    CHECK_THAT(f.read_attribute_double("/steps/1", "time"), WithinRel(5 * report.dt, 1e-12));
    CHECK(f.read_attribute_double("/steps/5", "time") == s.time);
    CHECK(f.read_double("/steps/5/temperature", dims) == s.temperature());
    CHECK(f.read_double("/steps/0/temperature", dims) == std::vector<double>(s.domain->count(), 293.15));
    CHECK(f.read_double("/steps/5/potential", dims) == s.electric->solution->potential);
    CHECK(f.exists("/elements/position"));
  }
  std::ifstream x(xdmf_path_for(path));
  const std::string xml((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
  CHECK_THAT(xml, Contains("CollectionType=\"Temporal\"") && Contains("ohmdem-test-series.h5:/steps/5/temperature"));
  std::size_t grids = 0;
  for (std::size_t at = xml.find("Name=\"step "); at != std::string::npos; at = xml.find("Name=\"step ", at + 1)) ++grids;
  CHECK(grids == 12);  // 6 steps, elements and bonds
  std::filesystem::remove(path);
  std::filesystem::remove(xdmf_path_for(path));
}

TEST_CASE("ssor-cg sweeps heat conduction in slabs from the hottest held face to the coldest, in fewer iterations") {
  // As the electric solve across its field (electric/sweep_order.h): the
  // slowest error varies from one held face to the other, and slabs
  // across that axis carry a correction through in one sweep, where the
  // Morton curve turns back at every cell. Levels the settings name are
  // kept: one level for every element is the element order (the curve).
  Domain d = test::packed_cylinder(2000);
  for (Material& m : d.materials) m.density = density, m.specific_heat = heat, m.conductivity = lambda;
  ThermalConditions bc;
  bc.fixed.push_back({"hot", face_elements(d, Face::zmin).elements, 400.0});
  bc.fixed.push_back({"cold", face_elements(d, Face::zmax).elements, 300.0});
  const HeatConduction h(d, build_thermal_network(d, TableSurfaces(terreros_table())), bc);
  const std::vector<std::int32_t> one_level(d.count(), 0);
  SolverSettings slabs{"ssor-cg", 1e-12, 0}, curve = slabs;
  curve.sweep_levels = &one_level;
  const std::vector<double> Q(d.count(), 0.0);
  std::vector<double> Ts(d.count(), 300.0), Tc = Ts;
  const SolveReport rs = h.steady(Ts, Q, slabs), rc = h.steady(Tc, Q, curve);
  INFO("steady: slabs " << rs.iterations << ", curve " << rc.iterations << " iterations");
  CHECK(rs.iterations < 0.95 * rc.iterations);  // 37 against 42 (5000 elements: 39 against 48)
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(Ts[i] - Tc[i]) <= 1e-8 * 100.0);
  // Implicit steps, where C / dt on the diagonal shortens the reach of an
  // error: still fewer (five steps of 0.01 s: 61 against 67; 5000 elements: 62 against 72).
  const HeatConduction h2(d, build_thermal_network(d, TableSurfaces(terreros_table())), bc);
  std::vector<double> Ts2(d.count(), 300.0), Tc2 = Ts2;
  h.impose(Ts2);
  h.impose(Tc2);
  int slab_steps = 0, curve_steps = 0;
  for (int step = 0; step < 5; ++step) {
    slab_steps += h.step_implicit(Ts2, Q, 0.01, slabs).iterations;
    curve_steps += h2.step_implicit(Tc2, Q, 0.01, curve).iterations;
  }
  INFO("five implicit steps: slabs " << slab_steps << ", curve " << curve_steps << " iterations");
  CHECK(slab_steps < curve_steps);
  for (std::size_t i = 0; i < d.count(); ++i) CHECK(std::abs(Ts2[i] - Tc2[i]) <= 1e-8 * 100.0);
}

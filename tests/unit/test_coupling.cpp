// The coupled loop (scene/mechanics_model.h, scene/time_loop.h) on
// simple-cubic bars, whose answers are known by hand: thermal expansion
// against the beams' axial stiffness, the resistance against the bond
// lengths, fracture against the electrical and thermal networks, and the
// sensors and time series against the loop's own state.
#include <catch2/catch.hpp>
#include <omp.h>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/parallel_for.h"
#include "core/error.h"
#include "io/hdf5_file.h"
#include "io/checkpoint.h"
#include "io/state_file.h"
#include "scene/time_loop.h"
#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::Contains;

namespace {
// AISI 304L; beams as for a simple-cubic lattice (E = E_mu pi r_mu^2 / s^2).
constexpr double spacing = 1e-4, rho_e = 0.73e-6, density = 7900, alpha = 17.3e-6;

std::shared_ptr<Domain> steel_bar(int nx, int ny, int nz) {
  auto d = std::make_shared<Domain>(test::cubic_block(nx, ny, nz, spacing, rho_e));
  Material& m = d->materials[0];
  m.density = density, m.specific_heat = 500, m.conductivity = 15, m.expansion = alpha;
  return d;
}

MechanicsSettings beams(double strength = HUGE_VAL, double damping = 0.0) {
  MechanicsSettings m;
  m.beams.young = 1.07e12;
  m.beams.radius_ratio = 0.5;
  m.beams.strength = strength;
  m.damping = damping;
  return m;
}

std::vector<index_t> face(const Scene& s, Face f) { return face_elements(*s.domain, f).elements; }

Scene bonded(std::shared_ptr<Domain> d, const MechanicsSettings& m, bool electric, bool thermal) {
  Scene s;
  s.domain = std::move(d);
  s.mechanics.emplace(*s.domain, m);
  auto surfaces = std::make_shared<TableSurfaces>(terreros_table());
  if (electric) {
    s.electric.emplace();
    s.electric->settings.solver = {"cg", 1e-12, 0};
    s.electric->surfaces = surfaces;
    s.electric->conditions.potentials.push_back({"bottom", face(s, Face::zmin), 1.0});
    s.electric->conditions.potentials.push_back({"top", face(s, Face::zmax), 0.0});
  }
  if (thermal) {
    s.thermal.emplace();
    s.thermal->surfaces = surfaces;
  }
  return s;
}

RunSettings quiet(double duration) {
  RunSettings r;
  r.duration = duration;
  r.progress = false;
  return r;
}

// k_a L0 = E_mu pi r_mu^2: the axial force per unit strain of one beam (L0
// of the domain: the loop's rest length includes the thermal strain).
double axial_rigidity(const Scene& s) { return s.mechanics->loop->stiffness(0).axial * s.domain->bonds.length[0]; }
// A 3 x 3 x 12 bar with everything on (beams that break, contacts, Holm
// contacts, Joule heating), held at zmin and pulled at zmax at 0.2 m/s.
Scene breaking_bar() {
  MechanicsSettings m = beams(5e8, 3e7);
  m.contacts = true;
  Scene s = bonded(steel_bar(3, 3, 12), m, true, true);
  s.electric->contact_resistance = true;
  s.mechanics->add({"base", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
  s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, 0.2)});
  s.mechanics->sensors.push_back({"grip", face(s, Face::zmax)});
  return s;
}

// The loop's state, temperatures and potentials, end to end (bitwise comparisons).
std::vector<double> state_of(Scene& s) {
  std::vector<double> v = s.mechanics->loop->x;
  for (const auto* w : {&s.mechanics->loop->z, &s.mechanics->loop->vz, &s.mechanics->loop->qx, &s.mechanics->loop->fz,
                        &s.temperature(), &s.electric->solution->potential})
    v.insert(v.end(), w->begin(), w->end());
  v.push_back(static_cast<double>(s.mechanics->loop->broken_count()));
  v.push_back(static_cast<double>(s.electric->contacts));
  v.push_back(s.time);
  v.push_back(s.thermal->heat_in);
  return v;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
}  // namespace

TEST_CASE("a heated bar held at both ends bears N = E_mu A alpha dT per chain; a free one grows stress-free",
          "[coupling]") {
  const double heating = 80.0, strain = alpha * heating;
  SECTION("held ends: the reaction is exact, the inside is in axial balance") {
    Scene s = bonded(steel_bar(2, 2, 8), beams(), false, false);
    s.mechanics->add({"ends", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
    s.mechanics->add({"top", face(s, Face::zmax), MechanicalLoad::Kind::fixed, Vec3::Zero()});
    const double EA = axial_rigidity(s);
    s.mechanics->expand(*s.domain, std::vector<double>(s.domain->count(), 293.15 + heating), 293.15);
    s.mechanics->loop->compute_forces();
    // Four chains push on each held end: the supports push back by 4 E A strain.
    const SensorReading top = s.mechanics->read({"top", face(s, Face::zmax)});
    const SensorReading bottom = s.mechanics->read({"bottom", face(s, Face::zmin)});
    CHECK(std::abs(top.reaction.z() + 4 * EA * strain) < 1e-12 * 4 * EA * strain);
    CHECK(std::abs(bottom.reaction.z() - 4 * EA * strain) < 1e-12 * 4 * EA * strain);
    // (Across the bar the free layers are still to expand: only z is in balance.)
    for (std::size_t i = 0; i < s.domain->count(); ++i)
      if (!s.mechanics->loop->driven(i)) CHECK(std::abs(s.mechanics->loop->force(i).z()) < 1e-12 * EA * strain);
  }
  SECTION("free: the scaled bar carries nothing, and the damped loop reaches it") {
    Scene s = bonded(steel_bar(3, 3, 6), beams(HUGE_VAL, 3e7), false, false);
    BondedMechanics& loop = *s.mechanics->loop;
    const double EA = axial_rigidity(s);
    s.mechanics->expand(*s.domain, std::vector<double>(s.domain->count(), 293.15 + heating), 293.15);
    BondedMechanics scaled = loop;
    for (std::size_t i = 0; i < scaled.count(); ++i)
      scaled.x[i] *= 1 + strain, scaled.y[i] *= 1 + strain, scaled.z[i] *= 1 + strain;
    scaled.compute_forces();
    for (std::size_t i = 0; i < scaled.count(); ++i) CHECK(scaled.force(i).norm() < 1e-9 * EA * strain);
    // From the rest state: every bond settles at L0 (1 + strain).
    loop.compute_forces();
    const double dt = loop.stable_time_step();
    for (int k = 0; k < 4000; ++k) loop.step(dt);
    double worst = 0.0;
    for (std::size_t b = 0; b < s.domain->bond_count(); ++b)
      worst = std::max(worst, std::abs(loop.bond_length(b) / s.domain->bonds.length[b] - 1 - strain));
    INFO("largest bond strain error " << worst << " of " << strain);
    CHECK(worst < 1e-6 * strain);
  }
}

TEST_CASE("the scene's resistance follows the bond lengths, re-solved only beyond the tolerance", "[coupling]") {
  Scene s = bonded(steel_bar(3, 3, 10), beams(), true, false);
  const double R0 = s.solve_electric().resistance;
  BondedMechanics& loop = *s.mechanics->loop;
  const std::vector<double> z0 = loop.z;
  auto stretch = [&](double e) {
    for (std::size_t i = 0; i < loop.count(); ++i) loop.z[i] = z0[i] * (1 + e);
  };
  // Every chain along z is a series of equal resistors rho l / S: R grows as l.
  stretch(5e-4);  // under length_tolerance = 1e-3: not solved again
  CHECK_FALSE(s.electric_stale());
  stretch(5e-3);
  REQUIRE(s.electric_stale());
  const double R = s.solve_electric().resistance;
  CHECK(std::abs(R / (R0 * (1 + 5e-3)) - 1) < 1e-9);
  CHECK_FALSE(s.electric_stale());
}

TEST_CASE("a bar pulled apart in a scene: broken bonds conduct nothing, the circuit opens, re-solves follow breaks",
          "[coupling]") {
  Scene s = bonded(steel_bar(2, 2, 10), beams(1e9), true, true);
  s.mechanics->add({"base", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
  s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, 0.5)});
  s.mechanics->sensors.push_back({"grip", face(s, Face::zmax)});
  const std::string path = (std::filesystem::temp_directory_path() / "ohmdem_test_pull.h5").string();
  RunSettings r = quiet(6e-6);
  r.output = path;
  r.every = 100;
  const RunReport report = run(s, r);
  INFO(report.plan);
  const BondedMechanics& loop = *s.mechanics->loop;
  REQUIRE(loop.broken_count() > 0);
  const ElectricSolution& e = *s.electric->solution;
  CHECK(e.open_circuit);
  CHECK(e.resistance == HUGE_VAL);
  const ThermalNetwork heat = s.thermal_network();
  for (std::size_t b = 0; b < s.domain->bond_count(); ++b)
    if (!loop.intact(b)) {
      CHECK(e.current[b] == 0.0);
      CHECK(s.electric->network->conductance[b] == 0.0);
      CHECK(heat.conductance[b] == 0.0);
    }
  // Solved again only when the network changed: far fewer solves than steps,
  // and the resistance is finite until the first break, infinite after.
  CHECK(report.electric_solves >= 2);
  CHECK(report.electric_solves < report.mechanical_steps / 2);
  CHECK(report.thermal_steps == report.mechanical_steps / 10);  // every 10 steps, none forced at the end
  const RunRecord& rec = report.record;
  REQUIRE(rec.rows() >= 3);
  CHECK(std::isfinite(rec.resistance.front()));
  CHECK(rec.resistance.back() == HUGE_VAL);
  for (std::size_t k = 1; k < rec.rows(); ++k) {
    CHECK(rec.broken_bonds[k] >= rec.broken_bonds[k - 1]);
    if (rec.broken_bonds[k] == 0) CHECK(std::isfinite(rec.resistance[k]));
  }

  // The file holds the same record, and each step's displacements and intact bonds.
  const h5::File f = h5::File::open_read(path);
  std::vector<hsize_t> dims;
  CHECK(f.read_double("/series/time", dims) == rec.time);
  CHECK(f.read_double("/series/sensors/grip/reaction", dims) == rec.reaction[0]);
  CHECK(dims == std::vector<hsize_t>{rec.rows(), 3});
  CHECK(f.read_double("/series/resistance", dims) == rec.resistance);
  const std::string last = "/steps/" + std::to_string(report.outputs - 1);
  const std::vector<double> u = f.read_double(last + "/displacement", dims);
  CHECK(dims == std::vector<hsize_t>{s.domain->count(), 3});
  CHECK(u[3 * face(s, Face::zmax).front() + 2] == loop.displacement(face(s, Face::zmax).front()).z());
  const std::vector<double> intact = f.read_double(last + "/intact", dims);
  double count = 0;
  for (double v : intact) count += v;
  CHECK(count == static_cast<double>(s.domain->bond_count() - loop.broken_count()));
  std::filesystem::remove(path);
  std::filesystem::remove(xdmf_path_for(path));
}

TEST_CASE("sensors read the supports' forces: a pulled bar at rest reads F = n E A u / L at both ends", "[coupling]") {
  const int nz = 10;
  Scene s = bonded(steel_bar(3, 3, nz), beams(HUGE_VAL, 3e7), false, false);
  s.mechanics->add({"base", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
  s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, 0.2)});
  s.mechanics->sensors = {{"grip", face(s, Face::zmax)}, {"base", face(s, Face::zmin)}};
  run(s, quiet(2e-6));
  // The grip stops (a load of the same name replaces the earlier one) and the bar settles.
  s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::fixed, Vec3::Zero()});
  run(s, quiet(30e-6));
  const SensorReading grip = s.mechanics->read(s.mechanics->sensors[0]);
  const SensorReading base = s.mechanics->read(s.mechanics->sensors[1]);
  const double u = grip.displacement.z(), length = (nz - 1) * spacing;
  CHECK(std::abs(u - 0.2 * 2e-6) < 1e-9 * u);  // round-off of x - x0 over ~200 steps
  // Nine chains of nz - 1 beams in series; the simple-cubic bar has nu = 0.
  const double expected = 9 * axial_rigidity(s) * u / length;
  INFO("grip " << grip.reaction.z() << " N, base " << base.reaction.z() << " N, expected " << expected);
  CHECK(std::abs(grip.reaction.z() / expected - 1) < 1e-6);
  CHECK(std::abs(base.reaction.z() / expected + 1) < 1e-6);
}

TEST_CASE("Joule heating expands a held chain through the time loop: N = -E A mean(eps_b) once settled",
          "[coupling]") {
  // Conduction slowed 15 000 times: once the current is off the
  // temperatures then stand still, and the settled chain does not lag them.
  auto chain = steel_bar(1, 1, 8);
  chain->materials[0].conductivity = 1e-3;
  Scene s = bonded(chain, beams(HUGE_VAL, 3e7), true, true);
  s.mechanics->add({"base", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
  s.mechanics->add({"top", face(s, Face::zmax), MechanicalLoad::Kind::fixed, Vec3::Zero()});
  const RunReport heating = run(s, quiet(20e-6));
  INFO(heating.plan);
  CHECK_THAT(heating.plan, Contains("one every 10 mechanical steps"));
  CHECK(heating.electric_solves == 1);  // held ends: the lengths barely move
  // Heating off (0 V), then the chain settles at its temperatures.
  s.electric->conditions.potentials[0].value = 0.0;
  s.electric->solution.reset();
  run(s, quiet(20e-6));
  const std::vector<double>& T = s.temperature();
  const double rise = T[3] - 293.15;
  REQUIRE(rise > 5.0);
  // A series chain with fixed ends: sum of stretches = 0, so N = -E A x the mean free strain.
  const Domain& d = *s.domain;
  double mean = 0.0;
  for (std::size_t b = 0; b < d.bond_count(); ++b)
    mean += alpha * (T[d.bonds.first[b]] + T[d.bonds.second[b]] - 2 * 293.15) / 2 / d.bond_count();
  const SensorReading top = s.mechanics->read({"top", face(s, Face::zmax)});
  INFO("rise " << rise << " K, reaction " << top.reaction.z() << " N");
  CHECK(std::abs(top.reaction.z() / (-axial_rigidity(s) * mean) - 1) < 1e-9);
}

TEST_CASE("bad mechanical input is refused by name", "[coupling]") {
  Scene s = bonded(steel_bar(2, 2, 4), beams(), true, false);
  const std::vector<index_t> bottom = face(s, Face::zmin);
  s.mechanics->add({"base", bottom, MechanicalLoad::Kind::fixed, Vec3::Zero()});
  CHECK_THROWS_WITH(s.mechanics->add({"push", bottom, MechanicalLoad::Kind::force, Vec3(0, 0, 1)}),
                    Contains("already has an imposed velocity"));
  CHECK(s.mechanics->loop->applied_fz[bottom.front()] == 0.0);
  CHECK_THROWS_WITH(s.mechanics->add({"far", {100000}, MechanicalLoad::Kind::fixed, Vec3::Zero()}),
                    Contains("element 100000 is not in the domain"));
  RunSettings r = quiet(1e-6);
  r.dt = 2 * s.mechanics->loop->stable_time_step();
  CHECK_THROWS_WITH(run(s, r), Contains("exceeds the beam network's stable step"));
  Domain no_density = *steel_bar(2, 2, 2);
  no_density.materials[0].density = Material::unset;
  CHECK_THROWS_WITH(MechanicsModel(no_density, beams()), Contains("has no density"));
}

TEST_CASE("contacts: two free spheres bounce elastically, a closed crack bears compression as the bonds did",
          "[coupling]") {
  SECTION("head-on collision of two unbonded spheres") {
    Domain d;
    Material steel;
    steel.density = density;
    d.materials = {steel};
    const double r = 5e-5;
    d.add_element(Vec3::Zero(), r, 0);
    d.add_element(Vec3(0, 0, 2.01 * r), r, 0);
    d.bonds.build_adjacency(2);
    BeamModel model = beams().beams;
    BondedMechanics m(d, model);
    m.enable_contacts();
    const double v = 0.5, mass = m.mass[0];
    m.vz[0] = v, m.vz[1] = -v;
    const double k = model.young * M_PI * std::pow(model.radius_ratio * r, 2) / (2 * r);
    const double dt = 0.02 * std::sqrt(mass / 2 / k);  // 1/157 of the contact's duration pi sqrt(m_red / k)
    REQUIRE(dt < m.stable_time_step());
    double closest = HUGE_VAL;
    for (int s = 0; s < 50000 && !(m.vz[0] < 0 && m.z[1] - m.z[0] > 2.01 * r); ++s) {
      m.step(dt);
      closest = std::min(closest, m.z[1] - m.z[0]);
    }
    // Elastic: the speeds come back (to O(dt^2)); the deepest overlap is v sqrt(2 m_red / k) ... for
    // each sphere closing at v: 2 v sqrt(m_red / k), m_red = m / 2.
    CHECK(std::abs(m.vz[0] / -v - 1) < 1e-3);
    CHECK(std::abs(m.vz[1] / v - 1) < 1e-3);
    CHECK(std::abs((2 * r - closest) / (2 * v * std::sqrt(mass / 2 / k)) - 1) < 1e-3);
  }
  SECTION("a bar pulled apart, then pushed back past its rest length") {
    for (bool contacts : {true, false}) {
      MechanicsSettings settings = beams(5e8, 3e7);
      settings.contacts = contacts;
      Scene s = bonded(steel_bar(2, 2, 10), settings, false, false);
      s.mechanics->add({"base", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
      s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, 0.2)});
      const Sensor grip{"grip", face(s, Face::zmax)};
      const double rest = 1e-5;
      run(s, quiet(rest));  // pulled to 2e-6 m: broken
      REQUIRE(s.mechanics->loop->broken_count() > 0);
      s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, -0.2)});
      run(s, quiet(1.5 * rest));  // back to -1e-6 m: the crack closed
      s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::fixed, Vec3::Zero()});
      run(s, quiet(30e-6));
      const SensorReading r = s.mechanics->read(grip);
      const double u = r.displacement.z();
      REQUIRE(u < 0);
      INFO((contacts ? "contacts: " : "no contacts: ") << "u = " << u << " m, grip reaction " << r.reaction.z() << " N");
      if (contacts) {
        // Four columns of nz - 1 beams and contacts, each contact as stiff as its broken beam.
        CHECK(std::abs(r.reaction.z() / (4 * axial_rigidity(s) * u / (9 * spacing)) - 1) < 1e-6);
        CHECK(!s.mechanics->loop->touching().empty());
      } else {
        CHECK(std::abs(r.reaction.z()) < 1e-9);  // the pieces pass through each other
      }
    }
  }
}

TEST_CASE("touching pieces conduct through Holm's constriction resistance (rho_i + rho_j) / 4a, a = sqrt(r* delta)",
          "[coupling]") {
  SECTION("two unbonded spheres pressed together") {
    auto d = std::make_shared<Domain>();
    Material steel;
    steel.density = density, steel.resistivity = rho_e;
    Material copper = steel;
    copper.resistivity = 1.7e-8;
    d->materials = {steel, copper};
    const double r1 = 5e-5, r2 = 3e-5;
    d->add_element(Vec3::Zero(), r1, 0);
    d->add_element(Vec3(0, 0, r1 + r2 + 1e-6), r2, 1);  // 1 um apart: no bond
    d->bonds.build_adjacency(2);
    MechanicsSettings m = beams();
    m.contacts = true;
    Scene s = bonded(d, m, true, false);
    s.electric->contact_resistance = true;
    s.electric->conditions.potentials = {{"a", {0}, 1.0}, {"b", {1}, 0.0}};
    CHECK(s.solve_electric().open_circuit);  // apart: nothing conducts
    const double overlap = 2e-7;
    s.mechanics->loop->z[1] = r1 + r2 - overlap;
    REQUIRE(s.electric_stale());  // a contact closed
    const ElectricSolution& e = s.solve_electric();
    const double a = std::sqrt(r1 * r2 / (r1 + r2) * overlap);
    CHECK(s.electric->contacts == 1);
    CHECK(std::abs(e.resistance / ((rho_e + 1.7e-8) / (4 * a)) - 1) < 1e-12);
    CHECK(e.current.empty());  // the domain has no bonds: the contact is not one of them
    // Its heat, V^2 / R_c, goes to the two spheres as rho_i : rho_j.
    const std::vector<double> q = s.joule_power();
    CHECK(std::abs((q[0] + q[1]) * e.resistance - 1.0) < 1e-12);
    CHECK(std::abs(q[0] / q[1] - rho_e / 1.7e-8) < 1e-9 * rho_e / 1.7e-8);
  }
  SECTION("a broken bar conducts again once its crack is pushed shut") {
    Scene s = bonded(steel_bar(2, 2, 10), beams(5e8, 3e7), true, false);
    s.mechanics->loop->enable_contacts();
    s.electric->contact_resistance = true;
    s.mechanics->add({"base", face(s, Face::zmin), MechanicalLoad::Kind::fixed, Vec3::Zero()});
    s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, 0.2)});
    const double R0 = s.solve_electric().resistance;
    run(s, quiet(1e-5));
    REQUIRE(s.solve_electric().open_circuit);
    s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, -0.2)});
    run(s, quiet(1.5e-5));
    s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::fixed, Vec3::Zero()});
    run(s, quiet(30e-6));
    const ElectricSolution& e = s.solve_electric();
    INFO("R0 = " << R0 << ", closed crack R = " << e.resistance << " through " << s.electric->contacts << " contacts");
    CHECK_FALSE(e.open_circuit);
    CHECK(s.electric->contacts > 0);
    CHECK(e.resistance > R0);  // a spot of radius a << r: more resistance than the bond's face
    CHECK(e.kirchhoff_residual < 1e-9);
  }
}

TEST_CASE("a coupled run with fracture and contacts is the same bit for bit on 1 and 2 threads", "[coupling]") {
  const ShareEveryLoop share;  // short loops too run on both threads
  auto pulled_apart_and_back = [](int threads) {
    omp_set_num_threads(threads);
    Scene s = breaking_bar();
    run(s, quiet(1e-5));
    s.mechanics->add({"grip", face(s, Face::zmax), MechanicalLoad::Kind::velocity, Vec3(0, 0, -0.2)});
    run(s, quiet(1.5e-5));
    return state_of(s);
  };
  const std::vector<double> one = pulled_apart_and_back(1), two = pulled_apart_and_back(2);
  omp_set_num_threads(2);
  REQUIRE(one.size() == two.size());
  CHECK(one[one.size() - 4] > 0);  // bonds broke
  CHECK(one[one.size() - 3] > 0);  // and the crack closed on conducting contacts
  CHECK(same_bits(one, two));
}

TEST_CASE("a coupled run continues from a checkpoint with the same bits, and cut in pieces takes the same steps",
          "[coupling]") {
  const double dt = breaking_bar().mechanics->loop->stable_time_step();
  auto steps = [&](int k) {
    RunSettings r = quiet(k * dt);
    r.dt = dt;
    return r;
  };
  Scene whole = breaking_bar();
  run(whole, steps(2003));  // through the break
  REQUIRE(whole.mechanics->loop->broken_count() > 0);

  Scene pieces = breaking_bar();
  run(pieces, steps(1001));
  const std::string path = (std::filesystem::temp_directory_path() / "ohmdem_test_mechanics_checkpoint.h5").string();
  save_checkpoint(pieces, path);
  Scene restarted = load_checkpoint(path);
  run(pieces, steps(1002));
  run(restarted, steps(1002));
  CHECK(same_bits(state_of(pieces), state_of(whole)));
  CHECK(same_bits(state_of(restarted), state_of(whole)));
  CHECK(restarted.mechanics->loads.size() == 2);
  CHECK(restarted.mechanics->sensors.front().name == "grip");
  std::filesystem::remove(path);
  std::filesystem::remove(xdmf_path_for(path));
}

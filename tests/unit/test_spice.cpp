// SPICE netlists and the ngspice cross-check: the netlist reader (values,
// continuations, errors with line numbers), the exporter's round trip, the
// hand-drawn ladder against its node equations, and ngspice against ohmdem
// on whole packings and on windows of a 20000-element packing, with imposed
// potentials, imposed currents, EMFs and mixed conditions.
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "io/ngspice_runner.h"
#include "io/spice_check.h"
#include "io/spice_export.h"
#include "io/spice_netlist.h"
#include "io/spice_solve.h"
#include "test_domains.h"

using namespace ohm;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {
const std::string netlists = std::string(OHMDEM_TEST_DIR) + "/../netlists";

std::shared_ptr<Domain> packed(std::size_t count, std::uint64_t seed) {
  return std::make_shared<Domain>(test::packed_cylinder(count, seed));
}

Scene scene_between_faces(std::shared_ptr<Domain> d) {
  Scene s;
  s.domain = std::move(d);
  s.electric.emplace();
  s.electric->settings.solver.tolerance = 1e-13;
  s.electric->surfaces = std::make_shared<TableSurfaces>(terreros_table());
  s.electric->conditions.potentials.push_back({"top", face_elements(*s.domain, Face::zmin).elements, 1.0});
  s.electric->conditions.potentials.push_back({"bottom", face_elements(*s.domain, Face::zmax).elements, 0.0});
  return s;
}

// Elements within `radius` of a point.
std::vector<index_t> ball(const Domain& d, const Vec3& c, double radius) {
  std::vector<index_t> out;
  for (std::size_t i = 0; i < d.count(); ++i)
    if ((d.position(i) - c).norm() < radius) out.push_back(static_cast<index_t>(i));
  return out;
}

std::string temp_file(const std::string& name) {
  const auto folder = std::filesystem::temp_directory_path() / ("ohmdem-test-spice-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  return (folder / name).string();
}

SpiceCheckOptions against_reference(const std::string& raw) {
  SpiceCheckOptions o;
  o.reference = raw;
  return o;
}

SpiceCheckOptions in_region(const SpiceRegion& region) {
  SpiceCheckOptions o;
  o.region = &region;
  return o;
}

void require_agreement(const SpiceCheck& c) {
  INFO(c.summary());
  CHECK(c.potential_error < 1e-9);
  CHECK(c.current_error < 1e-7);
  CHECK(c.passed);
}
}  // namespace

TEST_CASE("SPICE values: SI suffixes, unit letters, and what is not a number") {
  CHECK(parse_spice_value("1k", "v") == 1e3);
  CHECK(parse_spice_value("2.2meg", "v") == 2.2e6);
  CHECK(parse_spice_value("2.2MEG", "v") == 2.2e6);
  CHECK(parse_spice_value("10u", "v") == 10e-6);
  CHECK(parse_spice_value("3.3kohm", "v") == 3.3e3);
  CHECK(parse_spice_value("1mA", "v") == 1e-3);  // m is milli; "A" a unit
  CHECK(parse_spice_value("4.7n", "v") == 4.7e-9);
  CHECK(parse_spice_value("1e-3", "v") == 1e-3);
  CHECK(parse_spice_value("-5V", "v") == -5.0);
  CHECK(parse_spice_value("1mil", "v") == 25.4e-6);
  CHECK(parse_spice_value("0.1234567890123456789", "v") == 0.1234567890123456789);
  CHECK_THROWS_WITH(parse_spice_value("1k2", "value of r1"), Contains("value of r1") && Contains("'1k2'"));
  CHECK_THROWS_WITH(parse_spice_value("abc", "value"), Contains("not a number"));
  CHECK_THROWS_WITH(parse_spice_value("1.5.2", "value"), Contains("not a number"));
  CHECK_THROWS_WITH(parse_spice_value("1e999", "value"), Contains("out of range"));
  CHECK_THROWS_WITH(parse_spice_value("1e300t", "value"), Contains("out of range"));
  CHECK(parse_spice_value("1.5e-3k", "v") == 1.5);
}

TEST_CASE("netlist reader: title, comments, continuations, case and ground names") {
  const Netlist n = parse_spice(
      "My Title\n"
      "* a comment\n"
      "R1 A b 1k ; trailing comment\n"
      "r2 B GND\n"
      "+ 2k\n"
      "V1 a 0 DC 5\n"
      "I1 0 b 1m\n"
      ".options reltol=1e-6\n"
      ".op\n"
      ".control\nrun\nwhatever\n.endc\n"
      ".end\n",
      "x.cir");
  CHECK(n.title == "My Title");
  REQUIRE(n.resistors.size() == 2);
  CHECK(n.resistors[0].name == "r1");
  CHECK(n.nodes[n.resistors[0].a] == "a");
  CHECK(n.resistors[1].b == 0);  // gnd is ground
  CHECK(n.resistors[1].ohms == 2e3);
  CHECK(n.resistors[1].line == 4);
  REQUIRE(n.voltage_sources.size() == 1);
  CHECK(n.voltage_sources[0].value == 5.0);
  REQUIRE(n.current_sources.size() == 1);
  CHECK(n.current_sources[0].value == 1e-3);
  CHECK(n.nodes.size() == 3);  // 0, a, b
}

TEST_CASE("netlist reader: a mangled card is refused with its line number") {
  const std::string head = "title\nR1 a 0 1k\n";
  auto refuses = [&](const std::string& card, const std::string& message) {
    CHECK_THROWS_WITH(parse_spice(head + card + "\n.end\n", "bad.cir"), Contains("bad.cir:3:") && Contains(message));
  };
  refuses("R2 a@ 0 1k", "bad node name 'a@'");
  refuses("R2 a 0 1k2", "'1k2' is not a number");
  refuses("R2 a 0 -5", "positive value");
  refuses("R2 a 0", "needs two nodes and a value");
  refuses("R2 a 0 1k 2k", "got 4 fields");
  refuses("R1 a b 5", "already defined at line 2");
  refuses("C1 a 0 1u", "'c1' is not a resistor");
  refuses(".tran 1n 1u", "'.tran' is not in the subset");
  refuses("R2 a a 1k", "both ends on node a");
  refuses("V1 a 0 DC x", "'x' is not a number");
  CHECK_THROWS_WITH(parse_spice("title\n+ 1k\n", "c.cir"), Contains("c.cir:2: a continuation line"));
  CHECK_THROWS_WITH(parse_spice("title\n* nothing\n", "e.cir"), Contains("no resistors"));
  CHECK_THROWS_WITH(parse_spice("t\nR1 a 0 1\n.end\nR2 a 0 1\n", "f.cir"), Contains("f.cir:4: text after .end"));
  CHECK_THROWS_AS(read_spice_file("/nonexistent/x.cir"), FileError);
}

TEST_CASE("exported netlists read back with every value bit for bit") {
  Scene s = scene_between_faces(std::make_shared<Domain>(test::cubic_block(3, 3, 5, 1e-4, 1.7e-8)));
  s.electric->conditions.currents.push_back({"in", {20, 22}, 0.3});
  s.electric->conditions.emfs.push_back({{5, 7}, 2e-3});
  const SceneNetlist exported = scene_netlist(s);
  const Netlist back = parse_spice(format_spice(exported.netlist, {}), "round-trip");
  REQUIRE(back.resistors.size() == s.domain->bond_count());
  for (std::size_t r = 0; r < back.resistors.size(); ++r) {
    CHECK(back.resistors[r].ohms == exported.netlist.resistors[r].ohms);
    CHECK(back.resistors[r].ohms == 1.0 / s.electric->network->conductance[exported.resistor_bond[r]]);
  }
  REQUIRE(back.current_sources.size() == 2);
  CHECK(back.current_sources[0].value == 0.15);  // I / n per element
  // ohmdem's own solve of the read-back netlist reproduces the scene.
  const NetlistSolution sol = solve_netlist(back, {"cg", 1e-13, 0});
  const ElectricSolution& scene = *s.electric->solution;
  for (std::size_t k = 1; k < back.nodes.size(); ++k) {
    if (back.nodes[k][0] != 'e') continue;  // internal EMF nodes
    const index_t i = static_cast<index_t>(std::stol(back.nodes[k].substr(1)));
    CHECK(std::abs(sol.potential[k] - scene.potential[i]) < 1e-11);
  }
  for (std::size_t r = 0; r < back.resistors.size(); ++r)
    CHECK(std::abs(sol.resistor_current[r] - scene.current[exported.resistor_bond[r]]) <
          1e-10 * std::abs(scene.electrode_current[0]));
}

TEST_CASE("hand-drawn ladder: ohmdem and ngspice against the node equations solved by hand") {
  const Netlist n = read_spice_file(netlists + "/series_parallel.cir");
  // (10 - m)/1k = m/2.2k + m/3.3k + (m - o)/470
  // (m - o)/470 = o/1meg + 1m + (o + 0.5)/100
  const double a11 = 1 / 1e3 + 1 / 2.2e3 + 1 / 3.3e3 + 1 / 470.0, a12 = -1 / 470.0, b1 = 10 / 1e3;
  const double a21 = 1 / 470.0, a22 = -(1 / 470.0 + 1 / 1e6 + 1 / 100.0), b2 = 1e-3 + 0.5 / 100;
  const double det = a11 * a22 - a12 * a21;
  const double mid = (b1 * a22 - a12 * b2) / det, out = (a11 * b2 - a21 * b1) / det;
  const NetlistSolution sol = solve_netlist(n, {"cg", 1e-14, 0});
  CHECK_THAT(sol.potential[n.find_node("mid")], WithinRel(mid, 1e-12));
  CHECK_THAT(sol.potential[n.find_node("out")], WithinRel(out, 1e-12));
  CHECK_THAT(sol.potential[n.find_node("emf")], WithinRel(out + 0.5, 1e-12));
  // V1 supplies what R1 carries; SPICE counts it from + through the source.
  CHECK_THAT(sol.source_current[0], WithinRel(-(10 - mid) / 1e3, 1e-12));
  const SpiceCheck c = spice_check(n, {"lu", 0, 0}, against_reference(netlists + "/series_parallel.raw"));
  require_agreement(c);
  CHECK(c.reference_passed);
  CHECK(c.nodes == 4);
  CHECK(c.resistors == 6);
}

TEST_CASE("every netlist in netlists/: ohmdem, a fresh ngspice run and the committed output agree") {
  for (const char* name : {"two_spheres", "series_parallel", "lattice_3x3x5", "packing_200", "two_materials"}) {
    INFO(name);
    const Netlist n = read_spice_file(netlists + "/" + name + ".cir");
    const SpiceCheck c = spice_check(n, {"cg", 1e-13, 0}, against_reference(netlists + "/" + name + ".raw"));
    require_agreement(c);
    CHECK(c.reference_passed);
  }
}

TEST_CASE("a whole 1000-element packing: ngspice agrees with imposed potentials and with imposed currents") {
  static const auto d = packed(1000, 3);  // static: Catch re-enters the case once per section
  SECTION("two electrodes at 1 V and 0 V") {
    Scene s = scene_between_faces(d);
    require_agreement(spice_check(s, {}));
  }
  SECTION("mixed: 1 V, 0 V, 20 A injected inside and an EMF on ten bonds") {
    Scene s = scene_between_faces(d);
    s.electric->conditions.currents.push_back({"inside", ball(*d, Vec3(0, 0, 2.5e-3), 3e-4), 20.0});
    std::vector<index_t> bonds;
    for (index_t b = 0; b < 1000; b += 100) bonds.push_back(b);
    s.electric->conditions.emfs.push_back({bonds, 5e-3});
    require_agreement(spice_check(s, {}));
  }
  SECTION("an imposed current of 5 A through the top face, the bottom grounded") {
    Scene s = scene_between_faces(d);
    s.electric->conditions.currents.push_back({"top", s.electric->conditions.potentials[0].elements, 5.0});
    s.electric->conditions.potentials.erase(s.electric->conditions.potentials.begin());
    const SpiceCheck c = spice_check(s, {});
    require_agreement(c);
    CHECK_THAT(c.current_scale, WithinRel(5.0, 1e-9));  // the imposed 5 A (the ground returns it to round-off)
  }
}

TEST_CASE("windows of a 20000-element packing: ngspice agrees inside each window") {
  static const auto d = packed(20000, 1);  // static: Catch re-enters the case once per section
  const Vec3 centre(0, 0, 2.5e-3);
  std::vector<index_t> bonds;  // for the EMFs: every 997th bond
  for (index_t b = 0; b < static_cast<index_t>(d->bond_count()); b += 997) bonds.push_back(b);
  struct Window {
    const char* what;
    Vec3 centre;
  };
  const Window windows[] = {{"at the top electrode", Vec3(0, 0, 0)},
                            {"in the middle", centre},
                            {"at the side wall", Vec3(8e-4, 0, 3.5e-3)}};
  auto check_windows = [&](Scene& s) {
    s.solve_electric();
    for (const Window& w : windows) {
      INFO(w.what);
      const SpiceRegion region{ball(*d, w.centre, 5e-4), w.what};
      REQUIRE(region.elements.size() > 200);
      const SceneNetlist n = scene_netlist(s, &region);
      std::size_t pins = 0;
      for (const auto& v : n.netlist.voltage_sources) pins += v.name.rfind("vcut_", 0) == 0;
      CHECK(pins > 0);  // a true window: cut bonds pinned
      const SpiceCheck c = spice_check(s, in_region(region));
      require_agreement(c);
      std::size_t solved = 0;  // the window's elements less rattlers (no bond: no node) and floating ones
      for (index_t i : region.elements)
        solved += d->bonds.offset[i + 1] > d->bonds.offset[i] && std::isfinite(s.electric->solution->potential[i]);
      CHECK(c.nodes == solved);
    }
  };
  SECTION("imposed potentials: 1 V and 0 V on the end faces") {
    Scene s = scene_between_faces(d);
    check_windows(s);
  }
  SECTION("imposed currents: 50 A into the top face and 30 A out of the middle, the bottom grounded") {
    Scene s = scene_between_faces(d);
    auto& bc = s.electric->conditions;
    // The face less its rattlers: a current into an element with no bond has
    // nowhere to go (an error, tested in test_electric).
    std::vector<index_t> top;
    for (index_t i : bc.potentials[0].elements)
      if (d->bonds.offset[i + 1] > d->bonds.offset[i]) top.push_back(i);
    bc.currents.push_back({"top", top, 50.0});
    bc.currents.push_back({"drain", ball(*d, centre, 2e-4), -30.0});
    bc.potentials.erase(bc.potentials.begin());
    check_windows(s);
  }
  SECTION("mixed: both faces held, 100 A injected in the middle, EMFs of 1 mV") {
    Scene s = scene_between_faces(d);
    s.electric->conditions.currents.push_back({"inside", ball(*d, centre, 2e-4), 100.0});
    s.electric->conditions.emfs.push_back({bonds, 1e-3});
    check_windows(s);
  }
}

TEST_CASE("ngspice missing, failing or writing nonsense is an error, not a pass") {
  Netlist n;
  n.title = "dangling";
  const int a = n.node("a"), b = n.node("b");
  n.resistors.push_back({"r1", a, b, 1.0, 0});
  n.current_sources.push_back({"i1", 0, a, 1.0, 0});  // no DC path to ground: singular
  CHECK_THROWS_WITH(run_ngspice(n, temp_file("singular.cir")), Contains("ngspice"));
  CHECK_THROWS_WITH(solve_netlist(n, {}), Contains("no path to ground"));

  const std::string garbage = temp_file("garbage.raw");
  std::ofstream(garbage) << "Title: x\nPlotname: Transient Analysis\nNo. Variables: 1\n";
  CHECK_THROWS_WITH(read_ngspice_raw(garbage), Contains("not the raw file of one operating point"));

  const char* old_path = std::getenv("PATH");
  const std::string saved = old_path ? old_path : "";
  ::setenv("PATH", "/nonexistent", 1);
  Netlist fine = parse_spice("t\nR1 a 0 1\nV1 a 0 1\n", "fine.cir");
  CHECK_THROWS_WITH(spice_check(fine, {}, {}), Contains("no ngspice on PATH"));
  ::setenv("PATH", saved.c_str(), 1);
  CHECK(spice_check(fine, {}, {}).passed);
}

TEST_CASE("export writes whole or not at all; an empty region is refused") {
  Scene s = scene_between_faces(std::make_shared<Domain>(test::cubic_block(2, 2, 4)));
  const std::string path = temp_file("good.cir");
  write_spice_file(scene_netlist(s).netlist, path);
  const Netlist good = read_spice_file(path);
  const SpiceRegion empty{{}, "select()"};
  CHECK_THROWS_WITH(scene_netlist(s, &empty), Contains("region (select()) is empty"));
  CHECK_THROWS_AS(write_spice_file(good, "/nonexistent/folder/x.cir"), FileError);
  CHECK(read_spice_file(path).resistors.size() == good.resistors.size());
}

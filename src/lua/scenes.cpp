#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/fingerprint.h"
#include "electric/face_electrode.h"
#include "electric/voronoi_surfaces.h"
#include "io/checkpoint.h"
#include "lua/api.h"
#include "parallel/communicator.h"
#include "scene/scene.h"
#include "scene/scene_heat.h"
#include "scene/time_loop.h"

namespace ohm::lua {

namespace {

ElectricModel& electric_of(Scene& s, const char* what) {
  if (!s.electric) throw InputError(std::string(what) + ": the scene has no electric model (add electric = {...})");
  return *s.electric;
}

// The Laguerre model of a scene, made on first use and shared by its
// models: they conduct through the faces of the tessellation, so the scene
// works on the face-bonded copy of its domain (electric/voronoi_surfaces.h).
struct LaguerreScene {
  std::shared_ptr<Domain> domain;
  std::shared_ptr<const SurfaceModel> surfaces;
};

// surfaces = "table" (default), "voronoi", or a list of rows {n =, alpha =, fv =}.
std::shared_ptr<const SurfaceModel> read_surfaces(lua_State* L, TableReader& t, DistributedDomain& held,
                                                  LaguerreScene& voronoi) {
  t.push("surfaces");
  std::vector<SurfaceRow> rows = terreros_table();
  if (lua_type(L, -1) == LUA_TSTRING) {
    const std::string name = lua_tostring(L, -1);
    if (name == "voronoi") {
      lua_pop(L, 1);
      try {
        if (!voronoi.surfaces) {
          // The tessellation is made on the whole domain, on every rank.
          const Domain& d = *held.make_whole();
          const LaguerreCells cells = laguerre_cells(d);
          voronoi.domain = std::make_shared<Domain>(face_bonded(d, cells));
          voronoi.surfaces = std::make_shared<VoronoiSurfaces>(*voronoi.domain, cells);
        }
      } catch (const InputError& error) {
        throw InputError(t.context("surfaces") + ": " + error.what());
      }
      return voronoi.surfaces;
    }
    if (name != "table")
      throw InputError(t.context("surfaces") + ": unknown surface model '" + name + "' (models: table, voronoi)");
  } else if (lua_type(L, -1) == LUA_TTABLE) {
    rows.clear();
    const int table = lua_gettop(L);
    for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, table)); ++k) {
      lua_rawgeti(L, table, k);
      TableReader row(L, -1, t.context("surfaces") + " row " + std::to_string(k));
      rows.push_back({row.required_number("n"), row.required_positive("alpha"), row.required_positive("fv")});
      row.finish();
      lua_pop(L, 1);
    }
  } else if (!lua_isnil(L, -1)) {
    throw InputError(t.context("surfaces") + " must be \"table\", \"voronoi\" or a list of {n =, alpha =, fv =} rows");
  }
  lua_pop(L, 1);
  return std::make_shared<TableSurfaces>(std::move(rows));
}

// Scenes solve on every rank of the job (mpirun): binds the solver to them
// (InputError for an unknown solver or one that runs on one rank only).
void run_on_all_ranks(SolverSettings& solver) {
  check_solver_name(solver.name);
  const Communicator& world = Communicator::world();
  check_runs_on(solver.name, world);
  solver.communicator = &world;
}

// relaxation = omega of "ssor-cg" and "deflated-ssor-cg" (electric and
// thermal tables); refused with any other solver, where it would do nothing.
double read_relaxation(TableReader& t, const std::string& solver) {
  const double fallback = SolverSettings{}.relaxation;  // chosen from the size
  if (!t.has("relaxation")) return fallback;
  if (!uses_sweep_levels(solver))
    throw InputError(t.context("relaxation") + " applies to solver = \"ssor-cg\" or \"deflated-ssor-cg\" only (solver is \"" +
                     solver + "\")");
  const double omega = t.number("relaxation", fallback);
  if (!(omega > 0 && omega < 2))
    throw InputError(t.context("relaxation") + " must be in (0, 2), where SSOR converges, got " + number_text(omega));
  return omega;
}

// A count of at least 1 under `key` for the solvers it applies to (named
// by `which`), refused with any other solver; 0 where absent.
std::size_t read_solver_count(lua_State* L, TableReader& t, const char* key, const std::string& solver, bool applies,
                              const char* which) {
  if (!t.has(key)) return 0;
  if (!applies)
    throw InputError(t.context(key) + " applies to solver = " + which + " only (solver is \"" + solver + "\")");
  t.push(key);
  const auto count = static_cast<std::size_t>(check_integer(L, -1, t.context(key), 1, 1'000'000'000));
  lua_pop(L, 1);
  return count;
}

// aggregate_rows = rows per aggregate of "deflated-ssor-cg" (deflation.h;
// electric and thermal tables).
std::size_t read_aggregate_rows(lua_State* L, TableReader& t, const std::string& solver) {
  return read_solver_count(L, t, "aggregate_rows", solver, uses_coarse_cells(solver), "\"deflated-ssor-cg\"");
}

// sweep_parts = the most parts each rank's sweeps of "ssor-cg" and
// "deflated-ssor-cg" are cut into (ssor_cg.h; electric and thermal
// tables). Absent: chosen from the rows.
std::size_t read_sweep_parts(lua_State* L, TableReader& t, const std::string& solver) {
  return read_solver_count(L, t, "sweep_parts", solver, uses_sweep_levels(solver),
                           "\"ssor-cg\" or \"deflated-ssor-cg\"");
}

// electric = { solver =, tolerance =, relaxation =, aggregate_rows =, sweep_parts =, max_iterations =, floating =, surfaces =,
//              resolve_tolerance =,
//              contact_resistance = "none" | "holm" }
ElectricModel read_electric(lua_State* L, int index, DistributedDomain& d, LaguerreScene& voronoi) {
  TableReader t(L, index, "ohm.scene: electric");
  ElectricModel e;
  e.settings.solver.name = t.string("solver", default_solver);
  e.settings.solver.tolerance = t.positive("tolerance", 1e-10);
  e.settings.solver.relaxation = read_relaxation(t, e.settings.solver.name);
  e.settings.solver.aggregate_rows = read_aggregate_rows(L, t, e.settings.solver.name);
  e.settings.solver.sweep_parts = read_sweep_parts(L, t, e.settings.solver.name);
  t.push("max_iterations");
  if (!lua_isnil(L, -1))
    e.settings.solver.max_iterations =
        static_cast<int>(check_integer(L, -1, t.context("max_iterations"), 1, 1'000'000'000));
  lua_pop(L, 1);
  e.settings.floating = parse_floating_policy(t.string("floating", "drop"));
  e.resolve_tolerance = t.positive("resolve_tolerance", 1e-3);
  const std::string contacts = t.string("contact_resistance", "none");
  if (contacts != "none" && contacts != "holm")
    throw InputError(t.context("contact_resistance") + " must be \"none\" or \"holm\", got \"" + contacts + "\"");
  e.contact_resistance = contacts == "holm";
  e.surfaces = read_surfaces(L, t, d, voronoi);
  t.finish();
  try {
    run_on_all_ranks(e.settings.solver);
  } catch (const InputError& error) {
    throw InputError(std::string("ohm.scene: electric: ") + error.what());
  }
  return e;
}

// thermal = { initial =, eta =, stepping =, solver =, tolerance =, relaxation =, aggregate_rows =, sweep_parts =,
//             surfaces = }
ThermalModel read_thermal(lua_State* L, int index, DistributedDomain& d, LaguerreScene& voronoi) {
  TableReader t(L, index, "ohm.scene: thermal");
  ThermalModel m;
  m.settings.initial = t.positive("initial", 293.15);
  m.settings.eta = t.number("eta", 1.0);
  if (!(m.settings.eta >= 0 && m.settings.eta <= 1))
    throw InputError(t.context("eta") + " must be in [0, 1], got " + number_text(m.settings.eta));
  m.settings.stepping = parse_stepping(t.string("stepping", "explicit"));
  m.settings.solver.name = t.string("solver", default_solver);
  m.settings.solver.tolerance = t.positive("tolerance", 1e-12);
  m.settings.solver.relaxation = read_relaxation(t, m.settings.solver.name);
  m.settings.solver.aggregate_rows = read_aggregate_rows(L, t, m.settings.solver.name);
  m.settings.solver.sweep_parts = read_sweep_parts(L, t, m.settings.solver.name);
  m.surfaces = read_surfaces(L, t, d, voronoi);
  t.finish();
  try {
    run_on_all_ranks(m.settings.solver);
  } catch (const InputError& error) {
    throw InputError(std::string("ohm.scene: thermal: ") + error.what());
  }
  return m;
}

// The domain's calibrated beam value (ohm.calibrate_beams), or NaN.
double calibrated(const Domain& d, const char* name) {
  for (const auto& [key, value] : d.figures)
    if (key == name) return value;
  return std::nan("");
}

// mechanics = { young =, radius_ratio =, poisson =, strength =, damping =, length_tolerance =, contacts = }:
// the beams default to the domain's calibration (ohm.calibrate_beams);
// contacts between fragments default to on when bonds can break.
MechanicsModel read_mechanics(lua_State* L, int index, const Domain& d) {
  TableReader t(L, index, "ohm.scene: mechanics");
  MechanicsSettings m;
  const double young = calibrated(d, "beam_young"), ratio = calibrated(d, "beam_radius_ratio");
  const double poisson = calibrated(d, "beam_poisson");
  if ((std::isnan(young) || std::isnan(ratio)) && (!t.has("young") || !t.has("radius_ratio")))
    throw InputError("ohm.scene: mechanics: give young = (E_mu, Pa) and radius_ratio = (r_mu / mean radius) of the "
                     "beam bonds, or calibrate them on the domain first with ohm.calibrate_beams(d, {young =, "
                     "poisson =})");
  m.beams.young = t.positive("young", young);
  m.beams.radius_ratio = t.positive("radius_ratio", ratio);
  m.beams.poisson = t.number("poisson", std::isnan(poisson) ? m.beams.poisson : poisson);
  m.beams.strength = t.positive("strength", HUGE_VAL);
  m.damping = t.number("damping", 0.0);
  m.length_tolerance = t.positive("length_tolerance", m.length_tolerance);
  m.contacts = t.boolean("contacts", std::isfinite(m.beams.strength));
  t.finish();
  try {
    m.beams.validate();
    return MechanicsModel(d, m);
  } catch (const InputError& error) {
    throw InputError(std::string("ohm.scene: mechanics: ") + error.what());
  }
}

MechanicsModel& mechanics_of(Scene& s, const char* what) {
  if (!s.mechanics) throw InputError(std::string(what) + ": the scene has no mechanics model (add mechanics = {...})");
  return *s.mechanics;
}

ThermalModel& thermal_of(Scene& s, const char* what) {
  if (!s.thermal) throw InputError(std::string(what) + ": the scene has no thermal model (add thermal = {...})");
  return *s.thermal;
}

std::shared_ptr<Scene> check_scene(lua_State* L, int index, const std::string& what) {
  return check_object<Scene>(L, index, what);
}

// {elements = set, value = V, name = "..."}: shared by potential and current.
// With `faces` (sim:potential), also face = "zmin" | ...: the elements then
// default to faces->face(...).
struct SetCondition {
  std::vector<index_t> elements;
  double value;
  std::string name;
  std::optional<Face> face;
};
SetCondition read_set_condition(lua_State* L, const char* what, std::size_t existing,
                                const Scene* faces = nullptr) {
  TableReader t(L, 2, what);
  SetCondition c;
  if (faces && t.has("face")) c.face = parse_face(t.string("face", ""));
  ElementSet set;
  t.push("elements");
  if (c.face && lua_isnil(L, -1)) {
    const Face face = *c.face;
    set.elements = faces->answer<index_t>(what, static_cast<std::uint64_t>(face),
                                          [&](const Domain& d) { return face_elements(d, face).elements; });
    set.origin = std::string("face ") + face_name(face);
  } else {
    set = *check_set(L, -1, t.context("elements"));
  }
  lua_pop(L, 1);
  c.elements = std::move(set.elements);
  c.value = t.required_number("value");
  c.name = t.string("name", "");
  t.finish();
  if (c.elements.empty()) throw InputError(std::string(what) + ": the element set (" + set.origin + ") is empty");
  if (c.name.empty()) c.name = std::string(what + 4) + std::to_string(existing + 1);
  return c;
}

// sim:potential{elements = set, value = V, name =}: held at the elements'
// centres; with face = "zmin" (elements then default to domain:face(face)):
// a face electrode (electric/face_electrode.h).
int scene_potential(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:potential");
  ElectricModel& e = electric_of(s, "sim:potential");
  SetCondition c = read_set_condition(L, "sim:potential", e.conditions.potentials.size(), &s);
  if (!c.face) {
    e.conditions.potentials.push_back({c.name, std::move(c.elements), c.value});
    return 0;
  }
  // Made on the whole domain (on rank 0 when it is held as shares).
  PotentialCondition p{c.name, {}, c.value};
  auto electrode = [&](const Domain& d) {
    return face_electrode(d, *e.surfaces, c.elements, *c.face, c.value, c.name);
  };
  Fingerprint question;
  question.mix(static_cast<std::uint64_t>(*c.face));
  question.set(c.elements);
  p.elements = s.answer<index_t>("sim:potential's face electrode", question.value(),
                                 [&](const Domain& d) { return electrode(d).elements; });
  p.contact = s.answer<double>("sim:potential's face electrode", question.value(),
                               [&](const Domain& d) { return electrode(d).contact; });
  e.conditions.potentials.push_back(std::move(p));
  return 0;
}

int scene_current(lua_State* L) {
  ElectricModel& e = electric_of(*check_scene(L, 1, "sim:current"), "sim:current");
  SetCondition c = read_set_condition(L, "sim:current", e.conditions.currents.size());
  e.conditions.currents.push_back({c.name, std::move(c.elements), c.value});
  return 0;
}

// sim:emf{bonds = {b0, b1, ...}, value = V}: 0-based bond indices.
int scene_emf(lua_State* L) {
  ElectricModel& e = electric_of(*check_scene(L, 1, "sim:emf"), "sim:emf");
  TableReader t(L, 2, "sim:emf");
  EmfCondition c;
  c.value = t.required_number("value");
  t.push("bonds");
  if (lua_type(L, -1) != LUA_TTABLE) throw InputError(t.context("bonds") + " must be a list of bond indices");
  for (lua_Integer k = 1; k <= static_cast<lua_Integer>(lua_rawlen(L, -1)); ++k) {
    lua_rawgeti(L, -1, k);
    c.bonds.push_back(static_cast<index_t>(check_integer(L, -1, t.context("bonds"), 0, (1LL << 31) - 1)));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  t.finish();
  e.conditions.emfs.push_back(std::move(c));
  return 0;
}

// sim:temperature{elements = set, value = K, name = "..."}: held fixed.
int scene_temperature(lua_State* L) {
  ThermalModel& m = thermal_of(*check_scene(L, 1, "sim:temperature"), "sim:temperature");
  SetCondition c = read_set_condition(L, "sim:temperature", m.conditions.fixed.size());
  if (!(c.value > 0)) throw InputError("sim:temperature: value must be a positive temperature in K");
  m.conditions.fixed.push_back({c.name, std::move(c.elements), c.value});
  m.temperature.clear();  // re-imposed on next use
  return 0;
}

// sim:heat_flux{elements = set, value = W, name = "..."}: into the set, shared equally.
int scene_heat_flux(lua_State* L) {
  ThermalModel& m = thermal_of(*check_scene(L, 1, "sim:heat_flux"), "sim:heat_flux");
  SetCondition c = read_set_condition(L, "sim:heat_flux", m.conditions.fluxes.size());
  m.conditions.fluxes.push_back({c.name, std::move(c.elements), c.value});
  return 0;
}

// The table's elements = set, which must not be empty.
std::vector<index_t> nonempty_elements(lua_State* L, TableReader& t, const char* what) {
  t.push("elements");
  const ElementSet set = *check_set(L, -1, t.context("elements"));
  lua_pop(L, 1);
  if (set.elements.empty()) throw InputError(std::string(what) + ": the element set (" + set.origin + ") is empty");
  return set.elements;
}

// {elements = set, name =} and, with `vector_key`, that key as {x, y, z}.
MechanicalLoad read_load(lua_State* L, const char* what, MechanicalLoad::Kind kind, const char* vector_key,
                         std::size_t existing) {
  TableReader t(L, 2, what);
  MechanicalLoad load;
  load.kind = kind;
  load.elements = nonempty_elements(L, t, what);
  if (vector_key) load.value = t.required_vec3(vector_key);
  load.name = t.string("name", std::string(what + 4) + std::to_string(existing + 1));
  t.finish();
  return load;
}

void add_load(lua_State* L, const char* what, MechanicalLoad::Kind kind, const char* vector_key) {
  MechanicsModel& m = mechanics_of(*check_scene(L, 1, what), what);
  MechanicalLoad load = read_load(L, what, kind, vector_key, m.loads.size());
  try {
    m.add(std::move(load));
  } catch (const InputError& error) {
    throw InputError(std::string(what) + ": " + error.what());
  }
}

// sim:fix{elements = set, name =}: held where they are, not rotating.
int scene_fix(lua_State* L) {
  add_load(L, "sim:fix", MechanicalLoad::Kind::fixed, nullptr);
  return 0;
}

// sim:velocity{elements = set, value = {vx, vy, vz}, name =}: each element moves at it (m/s).
int scene_velocity(lua_State* L) {
  add_load(L, "sim:velocity", MechanicalLoad::Kind::velocity, "value");
  return 0;
}

// sim:force{elements = set, value = {fx, fy, fz}, name =}: N in all, shared equally.
int scene_force(lua_State* L) {
  add_load(L, "sim:force", MechanicalLoad::Kind::force, "value");
  return 0;
}

// sim:sensor{elements = set, name =}: its reaction and mean displacement are recorded by runs.
int scene_sensor(lua_State* L) {
  MechanicsModel& m = mechanics_of(*check_scene(L, 1, "sim:sensor"), "sim:sensor");
  TableReader t(L, 2, "sim:sensor");
  Sensor sensor;
  sensor.elements = nonempty_elements(L, t, "sim:sensor");
  sensor.name = t.string("name", "sensor" + std::to_string(m.sensors.size() + 1));
  t.finish();
  for (const Sensor& other : m.sensors)
    if (other.name == sensor.name) throw InputError("sim:sensor: a sensor named '" + sensor.name + "' exists already");
  m.sensors.push_back(std::move(sensor));
  return 0;
}

void push_vec3(lua_State* L, const char* key, const Vec3& v) {
  lua_createtable(L, 3, 0);
  for (int c = 0; c < 3; ++c) {
    lua_pushnumber(L, v[c]);
    lua_rawseti(L, -2, c + 1);
  }
  lua_setfield(L, -2, key);
}

// sim:sensor_reading(name) -> {reaction = {x, y, z} (N), displacement = {x, y, z} (m)}
int scene_sensor_reading(lua_State* L) {
  MechanicsModel& m = mechanics_of(*check_scene(L, 1, "sim:sensor_reading"), "sim:sensor_reading");
  const std::string name = check_string(L, 2, "sim:sensor_reading: name");
  for (const Sensor& sensor : m.sensors)
    if (sensor.name == name) {
      const SensorReading r = m.read(sensor);
      lua_createtable(L, 0, 2);
      push_vec3(L, "reaction", r.reaction);
      push_vec3(L, "displacement", r.displacement);
      return 1;
    }
  throw InputError("sim:sensor_reading: no sensor named '" + name + "'");
}

// sim:mechanics_state() -> {broken_bonds =, intact_bonds =, stable_step =,
//   kinetic_energy =, strain_energy =, time =, young =, radius_ratio =, poisson =, strength =}
int scene_mechanics_state(lua_State* L) {
  MechanicsModel& m = mechanics_of(*check_scene(L, 1, "sim:mechanics_state"), "sim:mechanics_state");
  const MechanicalEnergy e = m.loop->energy();
  lua_createtable(L, 0, 10);
  set_number(L, "young", m.settings.beams.young);
  set_number(L, "radius_ratio", m.settings.beams.radius_ratio);
  set_number(L, "poisson", m.settings.beams.poisson);
  set_number(L, "strength", m.settings.beams.strength);
  set_boolean(L, "contacts", m.loop->contacts());
  set_integer(L, "touching", static_cast<long long>(m.loop->touching_count()));
  set_integer(L, "broken_bonds", static_cast<long long>(m.loop->broken_count()));
  set_integer(L, "intact_bonds", static_cast<long long>(m.loop->bonds().bond_count() - m.loop->broken_count()));
  set_number(L, "stable_step", m.loop->stable_time_step());
  set_number(L, "kinetic_energy", e.translation + e.rotation);
  set_number(L, "strain_energy", e.strain);
  set_number(L, "time", m.loop->time());
  return 1;
}

// The run's record as Lua columns: time, broken_bonds, resistance,
// electrodes = {name = {current}}, sensors = {name = {reaction = {{x, y, z}}, displacement = ...}}.
void push_record(lua_State* L, const RunRecord& r) {
  auto column = [&](const char* key, const std::vector<double>& v) {
    lua_createtable(L, static_cast<int>(v.size()), 0);
    for (std::size_t k = 0; k < v.size(); ++k) {
      lua_pushnumber(L, v[k]);
      lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
    }
    lua_setfield(L, -2, key);
  };
  auto triples = [&](const char* key, const std::vector<double>& v) {
    lua_createtable(L, static_cast<int>(v.size() / 3), 0);
    for (std::size_t k = 0; 3 * k < v.size(); ++k) {
      lua_createtable(L, 3, 0);
      for (int c = 0; c < 3; ++c) {
        lua_pushnumber(L, v[3 * k + c]);
        lua_rawseti(L, -2, c + 1);
      }
      lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
    }
    lua_setfield(L, -2, key);
  };
  lua_createtable(L, 0, 5);
  column("time", r.time);
  column("broken_bonds", r.broken_bonds);
  if (!r.resistance.empty()) column("resistance", r.resistance);
  lua_createtable(L, 0, static_cast<int>(r.electrode_names.size()));
  for (std::size_t e = 0; e < r.electrode_names.size(); ++e) {
    lua_createtable(L, 0, 1);
    column("current", r.electrode_current[e]);
    lua_setfield(L, -2, r.electrode_names[e].c_str());
  }
  lua_setfield(L, -2, "electrodes");
  lua_createtable(L, 0, static_cast<int>(r.sensor_names.size()));
  for (std::size_t q = 0; q < r.sensor_names.size(); ++q) {
    lua_createtable(L, 0, 2);
    triples("reaction", r.reaction[q]);
    triples("displacement", r.displacement[q]);
    lua_setfield(L, -2, r.sensor_names[q].c_str());
  }
  lua_setfield(L, -2, "sensors");
  lua_setfield(L, -2, "record");
}

// sim:run{duration = | end_time =, dt =, force_step =, progress =, output =, every =,
//         checkpoint =, checkpoint_every =, record_every =, thermal_every =} -> report
int scene_run(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:run");
  TableReader t(L, 2, "sim:run");
  RunSettings r;
  r.duration = t.positive("duration", 0.0);
  r.end_time = t.positive("end_time", 0.0);
  if ((r.duration == 0) == (r.end_time == 0))
    throw InputError("sim:run: give exactly one of duration = (s) and end_time = (s)");
  r.dt = t.positive("dt", 0.0);
  r.force_step = t.boolean("force_step", false);
  r.progress = t.boolean("progress", true);
  r.output = t.string("output", "");
  t.push("every");
  if (!lua_isnil(L, -1)) r.every = static_cast<std::size_t>(check_integer(L, -1, t.context("every"), 0, 1'000'000'000));
  lua_pop(L, 1);
  r.checkpoint = t.string("checkpoint", "");
  t.push("checkpoint_every");
  if (!lua_isnil(L, -1)) {
    if (r.checkpoint.empty()) throw InputError(t.context("checkpoint_every") + " needs checkpoint = path");
    r.checkpoint_every =
        static_cast<std::size_t>(check_integer(L, -1, t.context("checkpoint_every"), 1, 1'000'000'000));
  }
  lua_pop(L, 1);
  t.push("record_every");
  if (!lua_isnil(L, -1))
    r.record_every = static_cast<std::size_t>(check_integer(L, -1, t.context("record_every"), 1, 1'000'000'000));
  lua_pop(L, 1);
  t.push("thermal_every");
  if (!lua_isnil(L, -1))
    r.thermal_every = static_cast<std::size_t>(check_integer(L, -1, t.context("thermal_every"), 1, 1'000'000'000));
  lua_pop(L, 1);
  t.finish();
  const RunReport report = run(s, r);
  lua_createtable(L, 0, 14);
  set_integer(L, "steps", static_cast<long long>(report.thermal_steps));
  set_integer(L, "mechanical_steps", static_cast<long long>(report.mechanical_steps));
  set_integer(L, "electric_solves", static_cast<long long>(report.electric_solves));
  set_integer(L, "outputs", static_cast<long long>(report.outputs));
  set_integer(L, "checkpoints", static_cast<long long>(report.checkpoints));
  set_number(L, "dt", report.dt);
  set_number(L, "step_limit", report.step_limit);
  set_number(L, "seconds", report.seconds);
  set_number(L, "time", s.time);
  set_string(L, "plan", report.plan);
  set_number(L, "mechanical_seconds", report.mechanical_seconds);
  set_number(L, "electric_seconds", report.electric_seconds);
  set_number(L, "thermal_seconds", report.thermal_seconds);
  if (s.mechanics) push_record(L, report.record);
  return 1;
}

// sim:steady() -> {iterations =, residual =, residual_floor =, restarts =,
// seconds =}: the thermal steady state (the residual measured as for
// sim:solve(), electric/residual_check.h).
int scene_steady(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:steady");
  thermal_of(s, "sim:steady");
  const SolveReport r = SceneHeat(s).steady();
  lua_createtable(L, 0, 5);
  set_integer(L, "iterations", r.iterations);
  set_number(L, "residual", r.residual);
  set_number(L, "residual_floor", r.residual_floor);
  set_integer(L, "restarts", r.restarts);
  set_number(L, "seconds", r.seconds);
  return 1;
}

int scene_temperature_at(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:temperature_at");
  thermal_of(s, "sim:temperature_at");
  const std::vector<double>& T = s.temperature();
  const auto k = check_integer(L, 2, "sim:temperature_at: element index", 0, static_cast<long long>(T.size()) - 1);
  lua_pushnumber(L, T[k]);
  return 1;
}

// sim:thermal_state() -> {mean =, min =, max =, stored_heat =, heat_in =, time =}
// (mean: weighted by heat capacity, so that stored heat = capacity x mean)
int scene_thermal_state(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:thermal_state");
  const ThermalModel& m = thermal_of(s, "sim:thermal_state");
  const SceneHeat heat(s);
  const std::vector<double>& T = s.temperature();
  const auto [lo, hi] = T.empty() ? std::pair{0.0, 0.0} : std::pair{*std::min_element(T.begin(), T.end()),
                                                                     *std::max_element(T.begin(), T.end())};
  const double stored = heat.stored_heat(), capacity = heat.capacity();
  lua_createtable(L, 0, 7);
  set_number(L, "mean", stored / capacity);
  set_number(L, "min", lo);
  set_number(L, "max", hi);
  set_number(L, "stored_heat", stored);
  set_number(L, "capacity", capacity);
  set_number(L, "heat_in", m.heat_in);
  set_number(L, "time", s.time);
  return 1;
}

int scene_solve(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:solve");
  const ElectricSolution& r = s.solve_electric();
  note_solved(L, 1);
  if (!r.floating_message.empty()) {
    std::string ids;
    for (std::size_t k = 0; k < std::min<std::size_t>(10, r.floating_ids.size()); ++k)
      ids += (k ? ", " : "") + std::to_string(r.floating_ids[k]);
    if (r.floating_ids.size() > 10) ids += ", ...";
    std::fprintf(stderr, "%s electric: %s; dropped from the solve (elements %s): potential NaN, no current\n",
                 where(L).c_str(), r.floating_message.c_str(), ids.c_str());
  }
  lua_createtable(L, 0, 15);
  set_number(L, "resistance", r.resistance);
  set_boolean(L, "open_circuit", r.open_circuit);
  set_number(L, "current", r.electrode_current.empty() ? 0.0 : r.electrode_current[0]);
  set_integer(L, "iterations", r.report.iterations);
  set_number(L, "residual", r.report.residual);
  set_number(L, "residual_floor", r.report.residual_floor);
  set_integer(L, "restarts", r.report.restarts);
  set_number(L, "kirchhoff_residual", r.kirchhoff_residual);
  set_number(L, "seconds", r.report.seconds);
  set_string(L, "solver", r.report.solver);
  set_boolean(L, "converged", r.report.converged);
  if (r.report.relaxation > 0) set_number(L, "relaxation", r.report.relaxation);  // ssor-cg's omega
  if (r.report.aggregates > 0) set_integer(L, "aggregates", static_cast<long long>(r.report.aggregates));
  if (r.report.sweep_parts > 0) set_integer(L, "sweep_parts", static_cast<long long>(r.report.sweep_parts));  // this rank's
  set_integer(L, "floating_elements", r.floating_elements);
  set_integer(L, "floating_components", r.floating_components);
  set_integer(L, "contacts", static_cast<long long>(s.electric->contacts));
  set_string(L, "surfaces", s.electric->surfaces->describe());
  return 1;
}

const ElectricSolution& solution_of(Scene& s, const char* what) {
  ElectricModel& e = electric_of(s, what);
  if (!e.solution) throw InputError(std::string(what) + ": nothing solved yet (call sim:solve() first)");
  return *e.solution;
}

int scene_potential_at(lua_State* L) {
  const Scene& s = *check_scene(L, 1, "sim:potential_at");
  lua_pushnumber(L, s.potential_at(static_cast<index_t>(
                        check_integer(L, 2, "sim:potential_at: element index", 0, static_cast<long long>(s.element_count()) - 1))));
  return 1;
}

int scene_bond_current(lua_State* L) {
  const Scene& s = *check_scene(L, 1, "sim:bond_current");
  lua_pushnumber(L, s.bond_current(static_cast<index_t>(check_integer(
                        L, 2, "sim:bond_current: bond index", 0, static_cast<long long>(s.bond_count()) - 1))));
  return 1;
}

int push_electrode(lua_State* L, double potential, double current, std::size_t count) {
  lua_createtable(L, 0, 3);
  set_number(L, "potential", potential);
  set_number(L, "current", current);
  set_integer(L, "count", count);
  return 1;
}

// sim:electrode(name) -> {potential =, current =, count =}
int scene_electrode(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:electrode");
  const ElectricSolution& r = solution_of(s, "sim:electrode");
  const std::string name = check_string(L, 2, "sim:electrode: name");
  const auto& potentials = s.electric->conditions.potentials;
  for (std::size_t k = 0; k < potentials.size(); ++k)
    if (potentials[k].name == name)
      return push_electrode(L, potentials[k].value, r.electrode_current[k], potentials[k].elements.size());
  const auto& currents = s.electric->conditions.currents;
  for (std::size_t k = 0; k < currents.size(); ++k)
    if (currents[k].name == name)
      return push_electrode(L, r.injected_potential[k], currents[k].value, currents[k].elements.size());
  throw InputError("sim:electrode: no electrode named '" + name + "'");
}

// sim:checkpoint(path): everything a run needs to continue (io/checkpoint.h).
int scene_checkpoint(lua_State* L) {
  Scene& s = *check_scene(L, 1, "sim:checkpoint");
  save_checkpoint(s, check_string(L, 2, "sim:checkpoint: path"));
  return 0;
}

// sim:time() -> s, the time the scene's runs have reached
int scene_time(lua_State* L) {
  lua_pushnumber(L, check_scene(L, 1, "sim:time")->time);
  return 1;
}

int scene_domain(lua_State* L) {
  const auto s = check_scene(L, 1, "sim:domain");
  if (s->held) push_object(L, s->held);
  else push_domain(L, s->domain);
  return 1;
}

int scene_tostring(lua_State* L) {
  const auto s = check_scene(L, 1, "scene");
  lua_pushfstring(L, "ohm.scene (%I elements, electric %s, thermal %s, mechanics %s)",
                  static_cast<lua_Integer>(s->element_count()), s->electric ? "on" : "off", s->thermal ? "on" : "off",
                  s->mechanics ? "on" : "off");
  return 1;
}
}  // namespace

int scene(lua_State* L) {
  TableReader t(L, 1, "ohm.scene");
  auto s = std::make_shared<Scene>();
  t.push("domain");
  // The script's domain; under mpirun held as shares, whole on rank 0.
  s->held = check_held_domain(L, -1, t.context("domain"));
  s->domain = s->held->whole();
  lua_pop(L, 1);
  LaguerreScene voronoi;
  t.push("electric");
  if (!lua_isnil(L, -1)) s->electric = read_electric(L, -1, *s->held, voronoi);
  lua_pop(L, 1);
  t.push("thermal");
  if (!lua_isnil(L, -1)) s->thermal = read_thermal(L, -1, *s->held, voronoi);
  lua_pop(L, 1);
  if (voronoi.surfaces) {
    if ((s->electric && s->electric->surfaces != voronoi.surfaces) ||
        (s->thermal && s->thermal->surfaces != voronoi.surfaces))
      throw InputError("ohm.scene: surfaces = \"voronoi\" must be given to both electric and thermal (the "
                       "Laguerre model conducts through the faces of the tessellation, which become the scene's "
                       "bonds, shared by both networks)");
    s->domain = voronoi.domain;  // the face-bonded copy, whole on every rank
    s->held = nullptr;
  }
  t.push("mechanics");
  if (!lua_isnil(L, -1)) {
    if (voronoi.surfaces)
      throw InputError("ohm.scene: mechanics with surfaces = \"voronoi\" is not available: the Laguerre faces are "
                       "those of the rest state, and their bonds join cells that do not touch as spheres");
    // The scene's own copy is the rest state: the script's domain stays as it is.
    // Its loop runs on the whole domain on every rank.
    s->domain = std::make_shared<Domain>(*s->held->make_whole());
    s->held = nullptr;
    s->mechanics = read_mechanics(L, -1, *s->domain);
  }
  lua_pop(L, 1);
  if (s->electric && s->electric->contact_resistance && !(s->mechanics && s->mechanics->loop->contacts()))
    throw InputError("ohm.scene: electric: contact_resistance = \"holm\" needs mechanics with contacts (mechanics = "
                     "{..., contacts = true}, the default when bonds can break)");
  t.finish();
  push_object(L, std::move(s));
  return 1;
}

// ohm.restart(path) -> scene, as sim:checkpoint(path) wrote it, solving on
// every rank of this job.
int restart(lua_State* L) {
  const std::string path = check_string(L, 1, "ohm.restart: path");
  auto s = std::make_shared<Scene>(load_checkpoint(path));
  try {
    if (s->electric) run_on_all_ranks(s->electric->settings.solver);
    if (s->thermal) run_on_all_ranks(s->thermal->settings.solver);
  } catch (const InputError& error) {
    throw InputError("ohm.restart: " + path + ": " + error.what());
  }
  push_object(L, std::move(s));
  return 1;
}

std::shared_ptr<Scene> to_scene(lua_State* L, int index) { return to_object<Scene>(L, index); }

void register_scene_type(lua_State* L) {
  static const luaL_Reg methods[] = {{"potential", guarded<scene_potential>},
                                     {"current", guarded<scene_current>},
                                     {"emf", guarded<scene_emf>},
                                     {"solve", guarded<scene_solve>},
                                     {"potential_at", guarded<scene_potential_at>},
                                     {"bond_current", guarded<scene_bond_current>},
                                     {"electrode", guarded<scene_electrode>},
                                     {"domain", guarded<scene_domain>},
                                     {"checkpoint", guarded<scene_checkpoint>},
                                     {"time", guarded<scene_time>},
                                     {"temperature", guarded<scene_temperature>},
                                     {"heat_flux", guarded<scene_heat_flux>},
                                     {"run", guarded<scene_run>},
                                     {"steady", guarded<scene_steady>},
                                     {"temperature_at", guarded<scene_temperature_at>},
                                     {"thermal_state", guarded<scene_thermal_state>},
                                     {"fix", guarded<scene_fix>},
                                     {"velocity", guarded<scene_velocity>},
                                     {"force", guarded<scene_force>},
                                     {"sensor", guarded<scene_sensor>},
                                     {"sensor_reading", guarded<scene_sensor_reading>},
                                     {"mechanics_state", guarded<scene_mechanics_state>},
                                     {nullptr, nullptr}};
  static const luaL_Reg meta[] = {{"__tostring", guarded<scene_tostring>}, {nullptr, nullptr}};
  register_type<Scene>(L, methods, meta);
}

}  // namespace ohm::lua

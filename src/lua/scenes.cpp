#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lua/api.h"
#include "scene/scene.h"

namespace ohm::lua {

namespace {

ElectricModel& electric_of(Scene& s, const char* what) {
  if (!s.electric) throw InputError(std::string(what) + ": the scene has no electric model (add electric = {...})");
  return *s.electric;
}

// electric = { solver =, tolerance =, max_iterations =, floating =, surfaces = }
ElectricModel read_electric(lua_State* L, int index) {
  TableReader t(L, index, "ohm.scene: electric");
  ElectricModel e;
  e.settings.solver.name = t.string("solver", "cg");
  e.settings.solver.tolerance = t.positive("tolerance", 1e-10);
  t.push("max_iterations");
  if (!lua_isnil(L, -1))
    e.settings.solver.max_iterations =
        static_cast<int>(check_integer(L, -1, t.context("max_iterations"), 1, 1'000'000'000));
  lua_pop(L, 1);
  e.settings.floating = parse_floating_policy(t.string("floating", "drop"));
  // surfaces = "table" (default) or a list of rows {n =, alpha =, fv =}.
  t.push("surfaces");
  std::vector<SurfaceRow> rows = terreros_table();
  if (lua_type(L, -1) == LUA_TSTRING) {
    const std::string name = lua_tostring(L, -1);
    if (name != "table") throw InputError(t.context("surfaces") + ": unknown surface model '" + name + "' (models: table)");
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
    throw InputError(t.context("surfaces") + " must be \"table\" or a list of {n =, alpha =, fv =} rows");
  }
  lua_pop(L, 1);
  t.finish();
  try {
    check_solver_name(e.settings.solver.name);
  } catch (const InputError& error) {
    throw InputError(std::string("ohm.scene: electric: ") + error.what());
  }
  e.surfaces = std::make_shared<TableSurfaces>(std::move(rows));
  return e;
}

std::shared_ptr<Scene> check_scene(lua_State* L, int index, const std::string& what) {
  return check_object<Scene>(L, index, what);
}

// {elements = set, value = V, name = "..."}: shared by potential and current.
struct SetCondition {
  std::vector<index_t> elements;
  double value;
  std::string name;
};
SetCondition read_set_condition(lua_State* L, const char* what, std::size_t existing) {
  TableReader t(L, 2, what);
  t.push("elements");
  const auto set = check_set(L, -1, t.context("elements"));
  lua_pop(L, 1);
  SetCondition c{set->elements, t.required_number("value"), t.string("name", "")};
  t.finish();
  if (!std::isfinite(c.value)) throw InputError(t.context("value") + " must be finite");
  if (c.elements.empty()) throw InputError(std::string(what) + ": the element set (" + set->origin + ") is empty");
  if (c.name.empty()) c.name = std::string(what + 4) + std::to_string(existing + 1);
  return c;
}

int scene_potential(lua_State* L) {
  ElectricModel& e = electric_of(*check_scene(L, 1, "sim:potential"), "sim:potential");
  SetCondition c = read_set_condition(L, "sim:potential", e.conditions.potentials.size());
  e.conditions.potentials.push_back({c.name, std::move(c.elements), c.value});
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
  lua_createtable(L, 0, 10);
  set_number(L, "resistance", r.resistance);
  set_number(L, "current", r.electrode_current.empty() ? 0.0 : r.electrode_current[0]);
  set_integer(L, "iterations", r.report.iterations);
  set_number(L, "residual", r.report.residual);
  set_number(L, "kirchhoff_residual", r.kirchhoff_residual);
  set_number(L, "seconds", r.report.seconds);
  set_string(L, "solver", r.report.solver);
  set_boolean(L, "converged", r.report.converged);
  set_integer(L, "floating_elements", r.floating_elements);
  set_integer(L, "floating_components", r.floating_components);
  return 1;
}

const ElectricSolution& solution_of(Scene& s, const char* what) {
  ElectricModel& e = electric_of(s, what);
  if (!e.solution) throw InputError(std::string(what) + ": nothing solved yet (call sim:solve() first)");
  return *e.solution;
}

// values[index] of the last solution, the index checked against its size.
int push_solution_value(lua_State* L, const char* what, const std::vector<double> ElectricSolution::*values,
                        const char* index_name) {
  Scene& s = *check_scene(L, 1, what);
  const std::vector<double>& v = solution_of(s, what).*values;
  const auto k = check_integer(L, 2, std::string(what) + ": " + index_name, 0, static_cast<long long>(v.size()) - 1);
  lua_pushnumber(L, v[k]);
  return 1;
}

int scene_potential_at(lua_State* L) {
  return push_solution_value(L, "sim:potential_at", &ElectricSolution::potential, "element index");
}

int scene_bond_current(lua_State* L) {
  return push_solution_value(L, "sim:bond_current", &ElectricSolution::current, "bond index");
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

int scene_domain(lua_State* L) {
  push_object(L, check_scene(L, 1, "sim:domain")->domain);
  return 1;
}

int scene_tostring(lua_State* L) {
  const auto s = check_scene(L, 1, "scene");
  lua_pushfstring(L, "ohm.scene (%I elements, electric %s)", static_cast<lua_Integer>(s->domain->count()),
                  s->electric ? "on" : "off");
  return 1;
}
}  // namespace

int scene(lua_State* L) {
  TableReader t(L, 1, "ohm.scene");
  auto s = std::make_shared<Scene>();
  t.push("domain");
  s->domain = check_domain(L, -1, t.context("domain"));
  lua_pop(L, 1);
  t.push("electric");
  if (!lua_isnil(L, -1)) s->electric = read_electric(L, -1);
  lua_pop(L, 1);
  for (const char* later : {"thermal", "mechanics"})
    if (t.has(later))
      throw InputError(std::string("ohm.scene: the ") + later + " model is not available in this version of ohmdem");
  t.finish();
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
                                     {nullptr, nullptr}};
  static const luaL_Reg meta[] = {{"__tostring", guarded<scene_tostring>}, {nullptr, nullptr}};
  register_type<Scene>(L, methods, meta);
}

}  // namespace ohm::lua

#include <cstdio>

#include "io/spice_check.h"
#include "io/spice_export.h"
#include "io/spice_solve.h"
#include "lua/api.h"
#include "parallel/communicator.h"

namespace ohm::lua {

namespace {

const char* const solved_scenes_key = "ohmdem.spice_check.scenes";

std::shared_ptr<const Netlist> to_netlist(lua_State* L, int index) { return to_object<const Netlist>(L, index); }

// {region = set} of export_spice and spice_check; `set` keeps the set alive.
SpiceRegion read_region(lua_State* L, TableReader& t, std::shared_ptr<const ElementSet>& set) {
  t.push("region");
  SpiceRegion region;
  if (!lua_isnil(L, -1)) {
    set = check_set(L, -1, t.context("region"));
    region.elements = set->elements;
    region.origin = set->origin;
  }
  lua_pop(L, 1);
  return region;
}

SolverSettings read_solver(TableReader& t) {
  SolverSettings s;
  s.name = t.string("solver", default_solver);
  s.tolerance = t.positive("tolerance", 1e-12);
  check_solver_name(s.name);
  return s;
}

void push_check(lua_State* L, const SpiceCheck& c) {
  lua_createtable(L, 0, 14);
  set_boolean(L, "passed", c.passed);
  set_number(L, "potential_error", c.potential_error);
  set_number(L, "current_error", c.current_error);
  set_number(L, "potential_scale", c.potential_scale);
  set_number(L, "current_scale", c.current_scale);
  set_number(L, "ngspice_seconds", c.ngspice_seconds);
  set_number(L, "ohmdem_seconds", c.ohmdem_seconds);
  set_integer(L, "nodes", c.nodes);
  set_integer(L, "resistors", c.resistors);
  set_string(L, "worst_node", c.worst_node);
  set_string(L, "worst_resistor", c.worst_resistor);
  set_string(L, "ngspice_solver", c.ngspice_solver);
  set_string(L, "deck", c.deck);
  set_string(L, "summary", c.summary());
  if (c.has_reference) {
    set_boolean(L, "reference_passed", c.reference_passed);
    set_number(L, "reference_potential_error", c.reference_potential_error);
    set_number(L, "reference_current_error", c.reference_current_error);
  }
}

int netlist_solve(lua_State* L) {
  const auto n = check_object<const Netlist>(L, 1, "netlist:solve");
  SolverSettings solver;
  solver.tolerance = 1e-12;
  if (!lua_isnoneornil(L, 2)) {
    TableReader t(L, 2, "netlist:solve");
    solver = read_solver(t);
    t.finish();
  }
  const NetlistSolution s = solve_netlist(*n, solver);
  lua_createtable(L, 0, 7);
  lua_createtable(L, 0, static_cast<int>(n->nodes.size()));
  for (std::size_t k = 0; k < n->nodes.size(); ++k) {
    lua_pushnumber(L, s.potential[k]);
    lua_setfield(L, -2, n->nodes[k].c_str());
  }
  lua_setfield(L, -2, "potential");
  lua_createtable(L, 0, static_cast<int>(n->resistors.size() + n->voltage_sources.size()));
  for (std::size_t k = 0; k < n->resistors.size(); ++k) {
    lua_pushnumber(L, s.resistor_current[k]);
    lua_setfield(L, -2, n->resistors[k].name.c_str());
  }
  for (std::size_t k = 0; k < n->voltage_sources.size(); ++k) {
    lua_pushnumber(L, s.source_current[k]);
    lua_setfield(L, -2, n->voltage_sources[k].name.c_str());
  }
  lua_setfield(L, -2, "current");
  set_integer(L, "iterations", s.report.iterations);
  set_number(L, "residual", s.report.residual);
  set_number(L, "seconds", s.seconds);
  set_string(L, "solver", s.report.solver);
  return 1;
}

int netlist_nodes(lua_State* L) {
  // Ground not counted.
  lua_pushinteger(L, static_cast<lua_Integer>(check_object<const Netlist>(L, 1, "netlist:nodes")->nodes.size() - 1));
  return 1;
}

int netlist_resistors(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(check_object<const Netlist>(L, 1, "netlist:resistors")->resistors.size()));
  return 1;
}

int netlist_tostring(lua_State* L) {
  const auto n = check_object<const Netlist>(L, 1, "netlist");
  lua_pushfstring(L, "ohm.netlist '%s' (%I nodes, %I resistors, %I voltage and %I current sources)", n->title.c_str(),
                  static_cast<lua_Integer>(n->nodes.size() - 1), static_cast<lua_Integer>(n->resistors.size()),
                  static_cast<lua_Integer>(n->voltage_sources.size()),
                  static_cast<lua_Integer>(n->current_sources.size()));
  return 1;
}

}  // namespace

// ohm.export_spice(sim, path [, {region = set}]): the netlist, ready for
// ngspice -b (its .control block runs .op and writes NAME.raw)
int export_spice(lua_State* L) {
  const auto s = to_scene(L, 1);
  if (!s) throw InputError("ohm.export_spice: argument 1 must be a scene, got " + type_of(L, 1));
  const std::string path = check_string(L, 2, "ohm.export_spice: path");
  std::shared_ptr<const ElementSet> set;
  SpiceRegion region;
  if (!lua_isnoneornil(L, 3)) {
    TableReader t(L, 3, "ohm.export_spice");
    region = read_region(L, t, set);
    t.finish();
  }
  export_scene_spice(*s, path, set ? &region : nullptr);
  return 0;
}

// ohm.spice_check(sim or netlist [, {path =, keep =, region =, solver =,
//   tolerance =, potential_tolerance =, current_tolerance =, reference =}]) -> report
int spice_check(lua_State* L) {
  const auto scene = to_scene(L, 1);
  const auto netlist = to_netlist(L, 1);
  if (!scene && !netlist)
    throw InputError("ohm.spice_check: argument 1 must be a scene or a netlist (ohm.read_spice), got " + type_of(L, 1));
  if (Communicator::world().distributed())
    throw InputError("ohm.spice_check runs on one rank (ngspice checks small networks): run the script without mpirun");
  SpiceCheckOptions o;
  std::shared_ptr<const ElementSet> set;
  SpiceRegion region;
  SolverSettings solver;
  solver.tolerance = 1e-12;
  if (!lua_isnoneornil(L, 2)) {
    TableReader t(L, 2, "ohm.spice_check");
    o.path = t.string("path", "");
    o.keep = t.boolean("keep", false);
    o.reference = t.string("reference", "");
    o.potential_tolerance = t.positive("potential_tolerance", o.potential_tolerance);
    o.current_tolerance = t.positive("current_tolerance", o.current_tolerance);
    region = read_region(L, t, set);
    if (netlist) solver = read_solver(t);
    t.finish();
  }
  if (set) o.region = &region;
  push_check(L, scene ? ohm::spice_check(*scene, o) : ohm::spice_check(*netlist, solver, o));
  return 1;
}

// ohm.read_spice(path) -> netlist
int read_spice(lua_State* L) {
  push_object(L, std::make_shared<const Netlist>(read_spice_file(check_string(L, 1, "ohm.read_spice: path"))));
  return 1;
}

void register_netlist_type(lua_State* L) {
  static const luaL_Reg methods[] = {{"solve", guarded<netlist_solve>},
                                     {"nodes", guarded<netlist_nodes>},
                                     {"resistors", guarded<netlist_resistors>},
                                     {nullptr, nullptr}};
  static const luaL_Reg meta[] = {{"__tostring", guarded<netlist_tostring>}, {nullptr, nullptr}};
  register_type<const Netlist>(L, methods, meta);
}

void record_solved_scenes(lua_State* L) {
  lua_newtable(L);
  lua_setfield(L, LUA_REGISTRYINDEX, solved_scenes_key);
}

void note_solved(lua_State* L, int scene_index) {
  scene_index = lua_absindex(L, scene_index);
  if (lua_getfield(L, LUA_REGISTRYINDEX, solved_scenes_key) != LUA_TTABLE) {
    lua_pop(L, 1);  // not recording
    return;
  }
  const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, -1));
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, -1, k);
    const bool same = lua_rawequal(L, -1, scene_index);
    lua_pop(L, 1);
    if (same) {
      lua_pop(L, 1);
      return;
    }
  }
  lua_pushvalue(L, scene_index);
  lua_rawseti(L, -2, n + 1);
  lua_pop(L, 1);
}

int check_solved_scenes(lua_State* L) {
  int failures = 0, count = 0;
  lua_getfield(L, LUA_REGISTRYINDEX, solved_scenes_key);
  const lua_Integer n = lua_istable(L, -1) ? static_cast<lua_Integer>(lua_rawlen(L, -1)) : 0;
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, -1, k);
    const auto s = to_scene(L, -1);
    lua_pop(L, 1);
    ++count;
    try {
      const SpiceCheck c = ohm::spice_check(*s, SpiceCheckOptions{});
      std::printf("scene %d: %s\n", static_cast<int>(k), c.summary().c_str());
      failures += !c.passed;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scene %d: ngspice check failed: %s\n", static_cast<int>(k), e.what());
      ++failures;
    }
  }
  lua_pop(L, 1);
  if (count == 0) {
    std::fprintf(stderr, "ohmdem --spice-check: the script solved no scene, so there is nothing to check\n");
    return 1;
  }
  return failures > 0 ? 1 : 0;
}

}  // namespace ohm::lua

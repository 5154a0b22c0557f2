#pragma once
// The functions behind the `ohm` table, one per script keyword; each lives in
// the file of its area. They translate arguments and call the library: no
// physics here.
#include <lua.hpp>

#include <functional>
#include <memory>

#include "core/domain.h"
#include "core/element_set.h"
#include "core/material.h"
#include "geometry/shape.h"
#include "io/spice_netlist.h"
#include "lua/binding.h"
#include "parallel/distributed_domain.h"
#include "scene/scene.h"

namespace ohm::lua {

// materials.cpp
int material(lua_State* L);
void register_material_type(lua_State* L);
std::shared_ptr<const Material> check_material(lua_State* L, int index, const std::string& what);

// shapes.cpp
int box(lua_State* L);
int cylinder(lua_State* L);
int sphere(lua_State* L);
int torus(lua_State* L);
int shape_union(lua_State* L);
int shape_intersection(lua_State* L);
int shape_difference(lua_State* L);
void register_shape_type(lua_State* L);
ShapePtr check_shape(lua_State* L, int index, const std::string& what);

// domains.cpp
int lattice(lua_State* L);
int pack(lua_State* L);
void register_domain_types(lua_State* L);
// A domain `make` makes from `source` (a file): under mpirun on rank 0
// alone, which sends every rank its share (parallel/distributed_domain.h);
// refused, naming `what`, if the ranks name different sources.
void push_domain(lua_State* L, const char* what, const std::string& source, std::function<Domain()> make);
// A domain held whole on every rank (a scene's own copy).
void push_domain(lua_State* L, std::shared_ptr<Domain> whole);
std::shared_ptr<const ElementSet> check_set(lua_State* L, int index, const std::string& what);
std::shared_ptr<DistributedDomain> check_held_domain(lua_State* L, int index, const std::string& what);
// The whole domain, made whole on every rank first if it is held as shares
// (collective): for what works on the whole domain (mechanics, calibration).
std::shared_ptr<Domain> check_domain(lua_State* L, int index, const std::string& what);

// scenes.cpp
int scene(lua_State* L);
int restart(lua_State* L);
void register_scene_type(lua_State* L);
std::shared_ptr<Scene> to_scene(lua_State* L, int index);  // null if not a scene

// mechanics.cpp
int tension_test(lua_State* L);
int calibrate_beams(lua_State* L);

// files.cpp
int save(lua_State* L);
int load(lua_State* L);

// spice.cpp
int export_spice(lua_State* L);
int spice_check(lua_State* L);
int read_spice(lua_State* L);
void register_netlist_type(lua_State* L);
// ohmdem --spice-check: record every scene sim:solve() solves, then check
// each against ngspice after the script (prints one line each; returns the
// exit code: 1 if any failed or none was solved).
void record_solved_scenes(lua_State* L);
void note_solved(lua_State* L, int scene_index);  // no-op unless recording
int check_solved_scenes(lua_State* L);

// module.cpp: creates the `ohm` table and every metatable.
void open_ohm(lua_State* L);

}  // namespace ohm::lua

namespace ohm::lua {
template <>
struct TypeName<const Material> {
  static constexpr const char* value = "ohm.material";
};
template <>
struct TypeName<const Shape> {
  static constexpr const char* value = "ohm.shape";
};
template <>
struct TypeName<DistributedDomain> {
  static constexpr const char* value = "ohm.domain";
};
template <>
struct TypeName<Scene> {
  static constexpr const char* value = "ohm.scene";
};
template <>
struct TypeName<const Netlist> {
  static constexpr const char* value = "ohm.netlist";
};
template <>
struct TypeName<const ElementSet> {
  static constexpr const char* value = "ohm.element_set";
};
}  // namespace ohm::lua

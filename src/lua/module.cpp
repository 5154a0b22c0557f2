#include "lua/api.h"
#include "parallel/communicator.h"

namespace ohm::lua {

namespace {
// The script keywords: one row each.
const luaL_Reg ohm_functions[] = {
    {"material", guarded<material>},
    {"box", guarded<box>},
    {"cylinder", guarded<cylinder>},
    {"sphere", guarded<sphere>},
    {"torus", guarded<torus>},
    {"union", guarded<shape_union>},
    {"intersection", guarded<shape_intersection>},
    {"difference", guarded<shape_difference>},
    {"lattice", guarded<lattice>},
    {"pack", guarded<pack>},
    {"scene", guarded<scene>},
    {"tension_test", guarded<tension_test>},
    {"calibrate_beams", guarded<calibrate_beams>},
    {"save", guarded<save>},
    {"load", guarded<load>},
    {"restart", guarded<restart>},
    {"export_spice", guarded<export_spice>},
    {"spice_check", guarded<spice_check>},
    {"read_spice", guarded<read_spice>},
    {nullptr, nullptr},
};
}  // namespace

void open_ohm(lua_State* L) {
  register_material_type(L);
  register_shape_type(L);
  register_domain_types(L);
  register_scene_type(L);
  register_netlist_type(L);
  luaL_newlib(L, ohm_functions);
  lua_pushstring(L, OHMDEM_VERSION);
  lua_setfield(L, -2, "version");
  // ohm.rank (0 ..) and ohm.ranks: where this copy of the script runs under
  // mpirun; every rank runs the whole script.
  lua_pushinteger(L, Communicator::world().rank());
  lua_setfield(L, -2, "rank");
  lua_pushinteger(L, Communicator::world().size());
  lua_setfield(L, -2, "ranks");
  lua_pushvalue(L, -1);
  lua_setglobal(L, "ohm");
  luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
  lua_pushvalue(L, -2);
  lua_setfield(L, -2, "ohm");
  lua_pop(L, 2);
}

}  // namespace ohm::lua

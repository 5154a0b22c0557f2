#include <cmath>

#include "lua/api.h"

namespace ohm::lua {

namespace {
int material_index(lua_State* L) {
  const auto m = check_material(L, 1, "material");
  const std::string key = check_string(L, 2, "material field");
  if (key == "name") {
    lua_pushstring(L, m->name.c_str());
    return 1;
  }
  for (const auto& p : material_properties)
    if (key == p.key) {
      if (std::isnan((*m).*p.member)) lua_pushnil(L);
      else lua_pushnumber(L, (*m).*p.member);
      return 1;
    }
  throw InputError("material has no field '" + key + "'");
}

int material_tostring(lua_State* L) {
  const auto m = check_material(L, 1, "material");
  lua_pushfstring(L, "ohm.material '%s'", m->name.c_str());
  return 1;
}
}  // namespace

int material(lua_State* L) {
  TableReader t(L, 1, "ohm.material");
  Material m;
  m.name = t.string("name", m.name);
  for (const auto& p : material_properties) m.*p.member = t.number(p.key, Material::unset);
  t.finish();
  try {
    m.validate();
  } catch (const InputError& e) {
    throw InputError(std::string("ohm.material: ") + e.what());
  }
  push_object(L, std::make_shared<const Material>(m));
  return 1;
}

std::shared_ptr<const Material> check_material(lua_State* L, int index, const std::string& what) {
  return check_object<const Material>(L, index, what);
}

void register_material_type(lua_State* L) {
  luaL_newmetatable(L, TypeName<const Material>::value);
  lua_pushcfunction(L, collect<const Material>);
  lua_setfield(L, -2, "__gc");
  lua_pushcfunction(L, guarded<material_index>);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, guarded<material_tostring>);
  lua_setfield(L, -2, "__tostring");
  lua_pop(L, 1);
}

}  // namespace ohm::lua

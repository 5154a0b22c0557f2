#include "geometry/box.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "geometry/sphere.h"
#include "geometry/torus.h"
#include "lua/api.h"

namespace ohm::lua {

namespace {
void push_shape(lua_State* L, ShapePtr s) { push_object<const Shape>(L, std::move(s)); }

Vec3 point_argument(lua_State* L, const char* what) {
  return {check_number(L, 2, std::string(what) + ": x"), check_number(L, 3, std::string(what) + ": y"),
          check_number(L, 4, std::string(what) + ": z")};
}

void push_vec3(lua_State* L, const Vec3& v) {
  lua_createtable(L, 3, 0);
  for (int k = 0; k < 3; ++k) {
    lua_pushnumber(L, v[k]);
    lua_rawseti(L, -2, k + 1);
  }
}

int shape_contains(lua_State* L) {
  const ShapePtr s = check_shape(L, 1, "shape:contains");
  lua_pushboolean(L, s->contains(point_argument(L, "shape:contains")));
  return 1;
}

int shape_distance(lua_State* L) {
  const ShapePtr s = check_shape(L, 1, "shape:distance");
  lua_pushnumber(L, s->distance(point_argument(L, "shape:distance")));
  return 1;
}

int shape_bounds(lua_State* L) {
  const Aabb b = check_shape(L, 1, "shape:bounds")->bounds();
  lua_createtable(L, 0, 2);
  push_vec3(L, b.min);
  lua_setfield(L, -2, "min");
  push_vec3(L, b.max);
  lua_setfield(L, -2, "max");
  return 1;
}

int shape_volume(lua_State* L) {
  lua_pushnumber(L, check_shape(L, 1, "shape:volume")->volume());
  return 1;
}

int shape_tostring(lua_State* L) {
  const std::string s = "ohm.shape: " + check_shape(L, 1, "shape")->describe();
  lua_pushstring(L, s.c_str());
  return 1;
}

std::vector<ShapePtr> shape_arguments(lua_State* L, const char* who) {
  std::vector<ShapePtr> parts;
  for (int i = 1; i <= lua_gettop(L); ++i)
    parts.push_back(check_shape(L, i, std::string(who) + ": argument " + std::to_string(i)));
  return parts;
}
}  // namespace

int box(lua_State* L) {
  TableReader t(L, 1, "ohm.box");
  const Vec3 min = t.required_vec3("min"), max = t.required_vec3("max");
  t.finish();
  push_shape(L, std::make_shared<Box>(min, max));
  return 1;
}

int cylinder(lua_State* L) {
  TableReader t(L, 1, "ohm.cylinder");
  const double radius = t.required_positive("radius"), length = t.required_positive("length");
  const Axis axis = parse_axis(t.string("axis", "z"), "ohm.cylinder");
  const bool has_origin = t.has("origin"), has_center = t.has("center");
  Vec3 origin = t.vec3("origin", Vec3::Zero());
  const Vec3 center = t.vec3("center", Vec3::Zero());
  t.finish();
  if (has_origin && has_center) throw InputError("ohm.cylinder: give origin or center, not both");
  if (has_center) {
    origin = center;
    origin[axis] -= 0.5 * length;
  }
  push_shape(L, std::make_shared<Cylinder>(origin, axis, radius, length));
  return 1;
}

int sphere(lua_State* L) {
  TableReader t(L, 1, "ohm.sphere");
  const Vec3 centre = t.vec3("center", Vec3::Zero());
  const double radius = t.required_positive("radius");
  t.finish();
  push_shape(L, std::make_shared<Sphere>(centre, radius));
  return 1;
}

int torus(lua_State* L) {
  TableReader t(L, 1, "ohm.torus");
  const Vec3 centre = t.vec3("center", Vec3::Zero());
  const double major = t.required_positive("major"), minor = t.required_positive("minor");
  const Axis axis = parse_axis(t.string("axis", "z"), "ohm.torus");
  t.finish();
  push_shape(L, std::make_shared<Torus>(centre, axis, major, minor));
  return 1;
}

int shape_union(lua_State* L) {
  push_shape(L, std::make_shared<Union>(shape_arguments(L, "ohm.union")));
  return 1;
}

int shape_intersection(lua_State* L) {
  push_shape(L, std::make_shared<Intersection>(shape_arguments(L, "ohm.intersection")));
  return 1;
}

int shape_difference(lua_State* L) {
  if (lua_gettop(L) != 2) throw InputError("ohm.difference: expects two shapes (kept, removed)");
  push_shape(L, std::make_shared<Difference>(check_shape(L, 1, "ohm.difference: argument 1"),
                                             check_shape(L, 2, "ohm.difference: argument 2")));
  return 1;
}

ShapePtr check_shape(lua_State* L, int index, const std::string& what) {
  return check_object<const Shape>(L, index, what);
}

void register_shape_type(lua_State* L) {
  static const luaL_Reg methods[] = {{"contains", guarded<shape_contains>},
                                     {"distance", guarded<shape_distance>},
                                     {"bounds", guarded<shape_bounds>},
                                     {"volume", guarded<shape_volume>},
                                     {nullptr, nullptr}};
  static const luaL_Reg meta[] = {{"__tostring", guarded<shape_tostring>}, {nullptr, nullptr}};
  register_type<const Shape>(L, methods, meta);
}

}  // namespace ohm::lua

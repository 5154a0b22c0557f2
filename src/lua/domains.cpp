#include <algorithm>
#include <cstdio>

#include "lua/api.h"
#include "packing/compaction.h"
#include "packing/lattice.h"

namespace ohm::lua {

std::shared_ptr<const ElementSet> check_set(lua_State* L, int index, const std::string& what) {
  return check_object<const ElementSet>(L, index, what);
}

namespace {

index_t check_element(lua_State* L, int index, const Domain& d, const char* what) {
  return static_cast<index_t>(check_integer(L, index, std::string(what) + ": element index (0-based)", 0,
                                            static_cast<long long>(d.count()) - 1));
}

// The `shape` and `material` keys every domain generator takes.
void read_shape_and_material(lua_State* L, TableReader& t, ShapePtr& shape, Material& material) {
  t.push("shape");
  shape = check_shape(L, -1, t.context("shape"));
  lua_pop(L, 1);
  t.push("material");
  material = *check_material(L, -1, t.context("material"));
  lua_pop(L, 1);
}

int domain_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(check_domain(L, 1, "domain:count")->count()));
  return 1;
}

int domain_bond_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(check_domain(L, 1, "domain:bond_count")->bond_count()));
  return 1;
}

int domain_packing_fraction(lua_State* L) {
  lua_pushnumber(L, check_domain(L, 1, "domain:packing_fraction")->packing_fraction());
  return 1;
}

int domain_coordination(lua_State* L) {
  lua_pushnumber(L, check_domain(L, 1, "domain:coordination")->coordination());
  return 1;
}

// {[n] = number of elements with n bonds}, for n = 0 .. max.
int domain_coordination_histogram(lua_State* L) {
  const auto h = check_domain(L, 1, "domain:coordination_histogram")->coordination_histogram();
  lua_createtable(L, 0, static_cast<int>(h.size()));
  for (std::size_t n = 0; n < h.size(); ++n) {
    lua_pushinteger(L, h[n]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(n));
  }
  return 1;
}

int domain_face(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:face");
  const Face face = parse_face(check_string(L, 2, "domain:face: face name"));
  double tolerance = 0.05;
  if (!lua_isnoneornil(L, 3)) {
    TableReader t(L, 3, "domain:face");
    tolerance = t.number("tolerance", tolerance);
    t.finish();
    if (!(tolerance >= 0.0)) throw InputError("domain:face: tolerance must be zero or positive");
  }
  push_object(L, std::make_shared<const ElementSet>(face_elements(*d, face, tolerance)));
  return 1;
}

int domain_select(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:select");
  if (lua_type(L, 2) != LUA_TFUNCTION)
    throw InputError("domain:select expects a function(x, y, z, r), got " + type_of(L, 2));
  ElementSet s;
  s.origin = "select() at " + where(L);
  for (std::size_t i = 0; i < d->count(); ++i) {
    lua_pushvalue(L, 2);
    lua_pushnumber(L, d->x[i]);
    lua_pushnumber(L, d->y[i]);
    lua_pushnumber(L, d->z[i]);
    lua_pushnumber(L, d->radius[i]);
    if (lua_pcall(L, 4, 1, 0) != LUA_OK) {
      std::string message = lua_tostring(L, -1) ? lua_tostring(L, -1) : "(error object is not a string)";
      lua_pop(L, 1);
      throw InputError("domain:select: the function failed at element " + std::to_string(i) + ": " + message);
    }
    if (lua_toboolean(L, -1)) s.elements.push_back(static_cast<index_t>(i));
    lua_pop(L, 1);
  }
  push_object(L, std::make_shared<const ElementSet>(std::move(s)));
  return 1;
}

int domain_position(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:position");
  const index_t i = check_element(L, 2, *d, "domain:position");
  lua_pushnumber(L, d->x[i]);
  lua_pushnumber(L, d->y[i]);
  lua_pushnumber(L, d->z[i]);
  return 3;
}

int domain_radius(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:radius");
  lua_pushnumber(L, d->radius[check_element(L, 2, *d, "domain:radius")]);
  return 1;
}

int domain_neighbors(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:neighbors");
  const index_t i = check_element(L, 2, *d, "domain:neighbors");
  lua_createtable(L, d->bonds.degree(i), 0);
  for (std::int64_t k = d->bonds.offset[i]; k < d->bonds.offset[i + 1]; ++k) {
    lua_pushinteger(L, d->bonds.neighbor[k]);
    lua_rawseti(L, -2, k - d->bonds.offset[i] + 1);
  }
  return 1;
}

// d:set_material(elements, material): those elements are made of another
// material (two-material domains; bonds across become two half-bonds).
int domain_set_material(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:set_material");
  const auto set = check_set(L, 2, "domain:set_material: elements");
  const auto m = check_material(L, 3, "domain:set_material: material");
  std::int32_t id = -1;
  for (std::size_t k = 0; k < d->materials.size(); ++k)
    if (d->materials[k].name == m->name) id = static_cast<std::int32_t>(k);
  if (id < 0) {
    d->materials.push_back(*m);
    id = static_cast<std::int32_t>(d->materials.size() - 1);
  } else {
    d->materials[id] = *m;
  }
  for (index_t i : set->elements) {
    if (static_cast<std::size_t>(i) >= d->count())
      throw InputError("domain:set_material: element " + std::to_string(i) + " is not in this domain");
    d->material[i] = id;
  }
  return 0;
}

int domain_report(lua_State* L) {
  const auto d = check_domain(L, 1, "domain:report");
  const auto h = d->coordination_histogram();
  std::printf("domain: %zu elements, %zu bonds, mean coordination %.4f, packing fraction %.4f\n",
              d->count(), d->bond_count(), d->coordination(), d->packing_fraction());
  std::printf("  container [%g %g %g] - [%g %g %g], volume %.6g m^3, bond tolerance %g\n",
              d->container_bounds.min.x(), d->container_bounds.min.y(), d->container_bounds.min.z(),
              d->container_bounds.max.x(), d->container_bounds.max.y(), d->container_bounds.max.z(),
              d->container_volume, d->bond_tolerance);
  std::printf("  bonds per element:");
  for (std::size_t n = 0; n < h.size(); ++n)
    if (h[n]) std::printf(" %zu:%lld", n, static_cast<long long>(h[n]));
  std::printf("\n");
  for (const auto& [name, value] : d->figures) std::printf("  %-26s %.6g\n", name.c_str(), value);
  std::fflush(stdout);
  return 0;
}

int domain_tostring(lua_State* L) {
  const auto d = check_domain(L, 1, "domain");
  lua_pushfstring(L, "ohm.domain (%I elements, %I bonds)", static_cast<lua_Integer>(d->count()),
                  static_cast<lua_Integer>(d->bond_count()));
  return 1;
}

int set_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(check_set(L, 1, "element set")->elements.size()));
  return 1;
}

// The 0-based element indices as a Lua array.
int set_ids(lua_State* L) {
  const auto s = check_set(L, 1, "element_set:ids");
  lua_createtable(L, static_cast<int>(s->elements.size()), 0);
  for (std::size_t k = 0; k < s->elements.size(); ++k) {
    lua_pushinteger(L, s->elements[k]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

int set_contains(lua_State* L) {
  const auto s = check_set(L, 1, "element_set:contains");
  const auto i = check_integer(L, 2, "element_set:contains: element index", 0, std::numeric_limits<index_t>::max());
  lua_pushboolean(L, std::binary_search(s->elements.begin(), s->elements.end(), static_cast<index_t>(i)));
  return 1;
}

int set_tostring(lua_State* L) {
  const auto s = check_set(L, 1, "element set");
  lua_pushfstring(L, "ohm.element_set (%I elements, %s)", static_cast<lua_Integer>(s->elements.size()),
                  s->origin.c_str());
  return 1;
}
}  // namespace

int lattice(lua_State* L) {
  TableReader t(L, 1, "ohm.lattice");
  LatticeParameters p;
  read_shape_and_material(L, t, p.shape, p.material);
  p.spacing = t.required_positive("spacing");
  p.arrangement = parse_arrangement(t.string("arrangement", "cubic"));
  p.bond_tolerance = t.number("bond_tolerance", p.bond_tolerance);
  if (!(p.bond_tolerance >= 0.0 && p.bond_tolerance < 0.5))
    throw InputError("ohm.lattice: bond_tolerance must lie in [0, 0.5)");
  t.finish();
  push_domain(L, make_lattice(p));
  return 1;
}

int pack(lua_State* L) {
  TableReader t(L, 1, "ohm.pack");
  PackParameters p;
  read_shape_and_material(L, t, p.shape, p.material);
  const bool has_count = t.has("count"), has_radius = t.has("mean_radius");
  if (has_count) {
    t.push("count");
    p.count = static_cast<std::size_t>(check_integer(L, -1, t.context("count"), 1, 2'000'000'000));
    lua_pop(L, 1);
  }
  p.mean_radius = t.positive("mean_radius", 0.0);
  t.push("seed");
  if (!lua_isnil(L, -1)) p.seed = static_cast<std::uint64_t>(check_integer(L, -1, t.context("seed"), 0, 1LL << 53));
  lua_pop(L, 1);
  p.radius_spread = t.number("radius_spread", p.radius_spread);
  p.bond_tolerance = t.number("bond_tolerance", p.bond_tolerance);
  p.target_overlap = t.number("target_overlap", p.target_overlap);
  t.push("max_steps");
  if (!lua_isnil(L, -1)) p.max_steps = static_cast<std::size_t>(check_integer(L, -1, t.context("max_steps"), 1, 1LL << 40));
  lua_pop(L, 1);
  t.push("progress");
  if (!lua_isnil(L, -1)) p.progress = lua_toboolean(L, -1);
  lua_pop(L, 1);
  t.finish();
  if (has_count == has_radius) throw InputError("ohm.pack: give either count or mean_radius");
  PackResult r = ohm::pack(p);
  if (p.progress)
    std::fprintf(stderr, "ohm.pack: %zu elements, %zu bonds, packing fraction %.4f, %zu steps, %.2f s\n",
                 r.domain.count(), r.domain.bond_count(), r.domain.packing_fraction(), r.steps, r.seconds);
  push_domain(L, std::move(r.domain));
  return 1;
}

void push_domain(lua_State* L, Domain domain) { push_object(L, std::make_shared<Domain>(std::move(domain))); }

std::shared_ptr<Domain> check_domain(lua_State* L, int index, const std::string& what) {
  return check_object<Domain>(L, index, what);
}

void register_domain_types(lua_State* L) {
  static const luaL_Reg domain_methods[] = {
      {"count", guarded<domain_count>},
      {"bond_count", guarded<domain_bond_count>},
      {"packing_fraction", guarded<domain_packing_fraction>},
      {"coordination", guarded<domain_coordination>},
      {"coordination_histogram", guarded<domain_coordination_histogram>},
      {"face", guarded<domain_face>},
      {"select", guarded<domain_select>},
      {"position", guarded<domain_position>},
      {"radius", guarded<domain_radius>},
      {"neighbors", guarded<domain_neighbors>},
      {"report", guarded<domain_report>},
      {"set_material", guarded<domain_set_material>},
      {nullptr, nullptr}};
  static const luaL_Reg domain_meta[] = {{"__tostring", guarded<domain_tostring>}, {nullptr, nullptr}};
  register_type<Domain>(L, domain_methods, domain_meta);

  static const luaL_Reg set_methods[] = {{"count", guarded<set_count>},
                                         {"ids", guarded<set_ids>},
                                         {"contains", guarded<set_contains>},
                                         {nullptr, nullptr}};
  static const luaL_Reg set_meta[] = {
      {"__len", guarded<set_count>}, {"__tostring", guarded<set_tostring>}, {nullptr, nullptr}};
  register_type<const ElementSet>(L, set_methods, set_meta);
}

}  // namespace ohm::lua

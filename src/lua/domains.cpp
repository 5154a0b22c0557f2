#include <algorithm>
#include <cstdio>
#include <functional>

#include "core/fingerprint.h"
#include "lua/api.h"
#include "packing/compaction.h"
#include "packing/lattice.h"

namespace ohm::lua {

std::shared_ptr<const ElementSet> check_set(lua_State* L, int index, const std::string& what) {
  return check_object<const ElementSet>(L, index, what);
}

namespace {

// A question's arguments, for the ranks to compare (DistributedDomain::answer).
std::uint64_t question(std::initializer_list<double> arguments) {
  Fingerprint f;
  for (double a : arguments) f.number(a);
  return f.value();
}

// A Lua function's bytecode (not its upvalues), for the ranks to compare.
std::uint64_t function_fingerprint(lua_State* L, int index) {
  Fingerprint f;
  lua_pushvalue(L, index);
  lua_dump(
      L,
      [](lua_State*, const void* p, std::size_t n, void* into) {
        for (std::size_t k = 0; k < n; ++k)
          static_cast<Fingerprint*>(into)->mix(static_cast<const unsigned char*>(p)[k]);
        return 0;
      },
      &f, 1);
  lua_pop(L, 1);
  return f.value();
}

index_t check_element(lua_State* L, int index, const DistributedDomain& d, const char* what) {
  return static_cast<index_t>(check_integer(L, index, std::string(what) + ": element index (0-based)", 0,
                                            static_cast<long long>(d.count()) - 1));
}

// The shape and material a generator was given, for the ranks to compare.
Fingerprint generator_question(const ShapePtr& shape, const Material& m) {
  Fingerprint f;
  f.text(shape->describe());
  f.text(m.name);
  for (const MaterialProperty& p : material_properties) f.number(m.*p.member);
  return f;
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

// Makes the domain, under mpirun on rank 0 alone, which sends every rank its
// share (a failure there fails every rank with its message). `question`
// fingerprints the generator's arguments: ranks that ask for different
// domains are refused, naming `what`.
void push_made_domain(lua_State* L, const char* what, std::uint64_t question, const std::function<Domain()>& make,
                      ShapePtr container) {
  const Communicator& ranks = Communicator::world();
  ranks.check_same(question, what);
  std::unique_ptr<Domain> whole;
  ranks.on_first_rank([&] { whole = std::make_unique<Domain>(make()); }, "makes the domain for all ranks");
  push_object(L, DistributedDomain::scatter(std::move(whole), std::move(container), ranks));
}

int domain_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(check_held_domain(L, 1, "domain:count")->count()));
  return 1;
}

int domain_bond_count(lua_State* L) {
  lua_pushinteger(L, static_cast<lua_Integer>(check_held_domain(L, 1, "domain:bond_count")->bond_count()));
  return 1;
}

int domain_packing_fraction(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:packing_fraction");
  lua_pushnumber(L, d->answer<double>("domain:packing_fraction", 0,
                                      [](const Domain& w) { return std::vector{w.packing_fraction()}; })[0]);
  return 1;
}

int domain_coordination(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:coordination");
  lua_pushnumber(L, d->answer<double>("domain:coordination", 0,
                                      [](const Domain& w) { return std::vector{w.coordination()}; })[0]);
  return 1;
}

// {[n] = number of elements with n bonds}, for n = 0 .. max.
int domain_coordination_histogram(lua_State* L) {
  const auto h = check_held_domain(L, 1, "domain:coordination_histogram")
                     ->answer<std::int64_t>("domain:coordination_histogram", 0,
                                            [](const Domain& w) { return w.coordination_histogram(); });
  lua_createtable(L, 0, static_cast<int>(h.size()));
  for (std::size_t n = 0; n < h.size(); ++n) {
    lua_pushinteger(L, h[n]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(n));
  }
  return 1;
}

void push_set(lua_State* L, std::vector<index_t> elements, std::string origin) {
  push_object(L, std::make_shared<const ElementSet>(ElementSet{std::move(elements), std::move(origin)}));
}

int domain_face(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:face");
  const Face face = parse_face(check_string(L, 2, "domain:face: face name"));
  double tolerance = 0.05;
  if (!lua_isnoneornil(L, 3)) {
    TableReader t(L, 3, "domain:face");
    tolerance = t.number("tolerance", tolerance);
    t.finish();
    if (!(tolerance >= 0.0)) throw InputError("domain:face: tolerance must be zero or positive");
  }
  push_set(L,
           d->answer<index_t>("domain:face's arguments", question({double(face), tolerance}),
                              [&](const Domain& w) { return face_elements(w, face, tolerance).elements; }),
           std::string("face ") + face_name(face));
  return 1;
}

// The function is called on the whole domain: on rank 0 under mpirun, which
// sends the set to every rank.
int domain_select(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:select");
  if (lua_type(L, 2) != LUA_TFUNCTION)
    throw InputError("domain:select expects a function(x, y, z, r), got " + type_of(L, 2));
  std::vector<index_t> elements =
      d->answer<index_t>("domain:select's function", function_fingerprint(L, 2), [&](const Domain& w) {
        std::vector<index_t> chosen;
        for (std::size_t i = 0; i < w.count(); ++i) {
          lua_pushvalue(L, 2);
          lua_pushnumber(L, w.x[i]);
          lua_pushnumber(L, w.y[i]);
          lua_pushnumber(L, w.z[i]);
          lua_pushnumber(L, w.radius[i]);
          if (lua_pcall(L, 4, 1, 0) != LUA_OK) {
            std::string message = lua_tostring(L, -1) ? lua_tostring(L, -1) : "(error object is not a string)";
            lua_pop(L, 1);
            throw InputError("domain:select: the function failed at element " + std::to_string(i) + ": " + message);
          }
          if (lua_toboolean(L, -1)) chosen.push_back(static_cast<index_t>(i));
          lua_pop(L, 1);
        }
        return chosen;
      });
  push_set(L, std::move(elements), "select() at " + where(L));
  return 1;
}

int domain_position(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:position");
  const index_t i = check_element(L, 2, *d, "domain:position");
  const auto p = d->answer<double>("domain:position's element", question({double(i)}), [&](const Domain& w) {
    return std::vector{w.x[i], w.y[i], w.z[i]};
  });
  for (double v : p) lua_pushnumber(L, v);
  return 3;
}

int domain_radius(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:radius");
  const index_t i = check_element(L, 2, *d, "domain:radius");
  lua_pushnumber(L, d->answer<double>("domain:radius's element", question({double(i)}),
                                      [&](const Domain& w) { return std::vector{w.radius[i]}; })[0]);
  return 1;
}

int domain_neighbors(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:neighbors");
  const index_t i = check_element(L, 2, *d, "domain:neighbors");
  const auto neighbors = d->answer<index_t>("domain:neighbors's element", question({double(i)}), [&](const Domain& w) {
    return std::vector<index_t>(w.bonds.neighbor.begin() + w.bonds.offset[i],
                                w.bonds.neighbor.begin() + w.bonds.offset[i + 1]);
  });
  lua_createtable(L, static_cast<int>(neighbors.size()), 0);
  for (std::size_t k = 0; k < neighbors.size(); ++k) {
    lua_pushinteger(L, neighbors[k]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

// d:set_material(elements, material): those elements are made of another
// material (two-material domains; bonds across become two half-bonds).
int domain_set_material(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain:set_material");
  const auto set = check_set(L, 2, "domain:set_material: elements");
  const auto m = check_material(L, 3, "domain:set_material: material");
  d->set_material(set->elements, *m, "domain:set_material");
  return 0;
}

std::string report_text(const Domain& d) {
  std::string text;
  char line[512];
  auto add = [&](int length) { text.append(line, static_cast<std::size_t>(std::clamp(length, 0, 511))); };
  add(std::snprintf(line, sizeof line,
                    "domain: %zu elements, %zu bonds, mean coordination %.4f, packing fraction %.4f\n", d.count(),
                    d.bond_count(), d.coordination(), d.packing_fraction()));
  add(std::snprintf(line, sizeof line, "  container [%g %g %g] - [%g %g %g], volume %.6g m^3, bond tolerance %g\n",
                    d.container_bounds.min.x(), d.container_bounds.min.y(), d.container_bounds.min.z(),
                    d.container_bounds.max.x(), d.container_bounds.max.y(), d.container_bounds.max.z(),
                    d.container_volume, d.bond_tolerance));
  text += "  bonds per element:";
  const auto h = d.coordination_histogram();
  for (std::size_t n = 0; n < h.size(); ++n)
    if (h[n]) add(std::snprintf(line, sizeof line, " %zu:%lld", n, static_cast<long long>(h[n])));
  text += "\n";
  for (const auto& [name, value] : d.figures)
    add(std::snprintf(line, sizeof line, "  %-26s %.6g\n", name.c_str(), value));
  return text;
}

int domain_report(lua_State* L) {
  const auto text = check_held_domain(L, 1, "domain:report")->answer<char>("domain:report", 0, [](const Domain& w) {
    const std::string t = report_text(w);
    return std::vector<char>(t.begin(), t.end());
  });
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
  return 0;
}

int domain_tostring(lua_State* L) {
  const auto d = check_held_domain(L, 1, "domain");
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
  Fingerprint question = generator_question(p.shape, p.material);
  for (double v : {p.spacing, static_cast<double>(p.arrangement), p.bond_tolerance}) question.number(v);
  push_made_domain(L, "ohm.lattice's arguments", question.value(), [&] { return make_lattice(p); }, p.shape);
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
  Fingerprint question = generator_question(p.shape, p.material);
  for (double v : {static_cast<double>(p.count), p.mean_radius, static_cast<double>(p.seed), p.radius_spread,
                   p.bond_tolerance, p.target_overlap, static_cast<double>(p.max_steps)})
    question.number(v);
  push_made_domain(
      L, "ohm.pack's arguments", question.value(),
      [&] {
        PackResult r = ohm::pack(p);
        if (p.progress)
          std::fprintf(stderr, "ohm.pack: %zu elements, %zu bonds, packing fraction %.4f, %zu steps, %.2f s\n",
                       r.domain.count(), r.domain.bond_count(), r.domain.packing_fraction(), r.steps, r.seconds);
        return std::move(r.domain);
      },
      p.shape);
  return 1;
}

void push_domain(lua_State* L, const char* what, const std::string& source, std::function<Domain()> make) {
  Fingerprint question;
  question.text(source);
  push_made_domain(L, what, question.value(), make, nullptr);
}

void push_domain(lua_State* L, std::shared_ptr<Domain> whole) {
  push_object(L, std::make_shared<DistributedDomain>(std::move(whole)));
}

// Under mpirun a script's domain is held as shares, whole on rank 0 alone
// (parallel/distributed_domain.h): what a method asks of the whole domain is
// answered there and sent to every rank.
std::shared_ptr<DistributedDomain> check_held_domain(lua_State* L, int index, const std::string& what) {
  return check_object<DistributedDomain>(L, index, what);
}

std::shared_ptr<Domain> check_domain(lua_State* L, int index, const std::string& what) {
  return check_held_domain(L, index, what)->make_whole();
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
  register_type<DistributedDomain>(L, domain_methods, domain_meta);

  static const luaL_Reg set_methods[] = {{"count", guarded<set_count>},
                                         {"ids", guarded<set_ids>},
                                         {"contains", guarded<set_contains>},
                                         {nullptr, nullptr}};
  static const luaL_Reg set_meta[] = {
      {"__len", guarded<set_count>}, {"__tostring", guarded<set_tostring>}, {nullptr, nullptr}};
  register_type<const ElementSet>(L, set_methods, set_meta);
}

}  // namespace ohm::lua

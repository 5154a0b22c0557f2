// The parameter-table reader: unknown keys, wrong types and bad values are
// errors that name the call and the key.
#include <catch2/catch.hpp>
#include <lua.hpp>

#include "lua/binding.h"

using namespace ohm;

namespace {
struct State {
  lua_State* L = luaL_newstate();
  ~State() { lua_close(L); }
  // Evaluates `return <expression>` and leaves the value on the stack.
  void push(const char* expression) {
    const std::string code = std::string("return ") + expression;
    REQUIRE(luaL_dostring(L, code.c_str()) == LUA_OK);
  }
};
}  // namespace

TEST_CASE("table reader returns values and defaults") {
  State s;
  s.push("{ a = 2.5, name = 'x', v = {1, 2, 3} }");
  lua::TableReader t(s.L, -1, "test");
  CHECK(t.number("a", 0) == 2.5);
  CHECK(t.number("b", 7) == 7);
  CHECK(t.string("name", "") == "x");
  CHECK(t.vec3("v", Vec3::Zero()) == Vec3(1, 2, 3));
  CHECK_NOTHROW(t.finish());
}

TEST_CASE("table reader names unknown keys and suggests the nearest known one") {
  State s;
  s.push("{ resistivty = 1e-6 }");
  lua::TableReader t(s.L, -1, "ohm.material");
  t.number("resistivity", 0);
  t.number("density", 0);
  CHECK_THROWS_WITH(t.finish(), Catch::Contains("ohm.material: unknown key 'resistivty'") &&
                                    Catch::Contains("did you mean 'resistivity'?"));
}

TEST_CASE("table reader names wrong types and bad values") {
  State s;
  s.push("{ radius = '1 mm', length = -1, v = {1, 2}, [1] = 4 }");
  lua::TableReader t(s.L, -1, "ohm.cylinder");
  CHECK_THROWS_WITH(t.number("radius", 0), "ohm.cylinder: key 'radius' must be a number, got string");
  CHECK_THROWS_WITH(t.positive("length", 1), Catch::Contains("key 'length' must be positive and finite"));
  CHECK_THROWS_WITH(t.vec3("v", Vec3::Zero()), Catch::Contains("key 'v' must be a table of three finite numbers"));
  CHECK_THROWS_WITH(t.required_number("missing"), "ohm.cylinder: missing key 'missing'");
  CHECK_THROWS_WITH(t.finish(), Catch::Contains("unexpected positional value"));
  s.push("42");
  CHECK_THROWS_WITH(lua::TableReader(s.L, -1, "ohm.box"), Catch::Contains("expects a table"));
}

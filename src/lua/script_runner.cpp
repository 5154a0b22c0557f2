#include "lua/script_runner.h"

#include <cstdio>
#include <lua.hpp>

#include "lua/api.h"

namespace ohm {

namespace {
// Adds the traceback to the error message (cf. msghandler in lua.c).
int message_handler(lua_State* L) {
  const char* message = lua_tostring(L, 1);
  if (!message) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
    message = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  luaL_traceback(L, L, message, 1);
  return 1;
}

void push_value(lua_State* L, const std::string& text) {
  // Numbers become numbers ("3" -> 3, "1e-3" -> 0.001), all else a string.
  if (lua_stringtonumber(L, text.c_str()) == 0) lua_pushstring(L, text.c_str());
}

struct LuaState {
  lua_State* L = luaL_newstate();
  ~LuaState() {
    if (L) lua_close(L);
  }
};
}  // namespace

int run_script(const ScriptArguments& args) {
  LuaState state;
  lua_State* L = state.L;
  if (!L) {
    std::fprintf(stderr, "ohmdem: cannot create a Lua state (out of memory)\n");
    return 1;
  }
  luaL_openlibs(L);
  lua::open_ohm(L);
  if (args.spice_check) lua::record_solved_scenes(L);

  lua_newtable(L);
  lua_pushstring(L, args.script.c_str());
  lua_rawseti(L, -2, 0);
  for (const auto& [key, value] : args.values) {
    push_value(L, value);
    lua_setfield(L, -2, key.c_str());
  }
  lua_setglobal(L, "arg");

  lua_pushcfunction(L, message_handler);
  const int handler = lua_gettop(L);
  if (luaL_loadfile(L, args.script.c_str()) != LUA_OK) {
    // Syntax errors already read "file:line: message"; a missing file does not.
    std::fprintf(stderr, "%s\n", lua_tostring(L, -1));
    return 1;
  }
  if (lua_pcall(L, 0, 0, handler) != LUA_OK) {
    std::fprintf(stderr, "%s\n", lua_tostring(L, -1));
    return 1;
  }
  return args.spice_check ? lua::check_solved_scenes(L) : 0;
}

}  // namespace ohm

#pragma once
// The tools every binding uses: C++ objects as typed userdata (a shared_ptr
// in a block with a metatable), the guard that turns C++ exceptions into Lua
// errors carrying the script's file:line, and a reader for parameter tables
// that rejects unknown keys and wrong types by name.
//
// Bindings never call lua_error themselves (a longjmp across C++ frames
// would skip destructors); they throw, and guarded<> raises the Lua error
// once those frames are gone.
#include <lua.hpp>

#include <memory>
#include <new>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/vec3.h"

namespace ohm::lua {

// ---- errors ---------------------------------------------------------------

using Function = int (*)(lua_State*);

// Prefix "file:line:" of the Lua code that called the running C function.
std::string where(lua_State* L);

template <Function F>
int guarded(lua_State* L) {
  try {
    return F(L);
  } catch (const std::exception& e) {
    luaL_where(L, 1);
    lua_pushstring(L, e.what());
    lua_concat(L, 2);
  }
  return lua_error(L);
}

// ---- typed userdata -------------------------------------------------------

// Specialised once per bound type, with the metatable's name.
template <class T>
struct TypeName;

template <class T>
void push_object(lua_State* L, std::shared_ptr<T> object) {
  void* block = lua_newuserdatauv(L, sizeof(std::shared_ptr<T>), 0);
  new (block) std::shared_ptr<T>(std::move(object));
  luaL_setmetatable(L, TypeName<T>::value);
}

// The object at `index`, or null if it is not a T.
template <class T>
std::shared_ptr<T> to_object(lua_State* L, int index) {
  void* block = luaL_testudata(L, index, TypeName<T>::value);
  return block ? *static_cast<std::shared_ptr<T>*>(block) : nullptr;
}

std::string type_of(lua_State* L, int index);  // "number", "ohm.shape", ...

template <class T>
std::shared_ptr<T> check_object(lua_State* L, int index, const std::string& what) {
  auto object = to_object<T>(L, index);
  if (!object) throw InputError(what + " must be " + TypeName<T>::value + ", got " + type_of(L, index));
  return object;
}

template <class T>
int collect(lua_State* L) {
  static_cast<std::shared_ptr<T>*>(luaL_checkudata(L, 1, TypeName<T>::value))->~shared_ptr<T>();
  return 0;
}

// Creates T's metatable: methods reachable with obj:name(), __gc, and the
// extra metamethods given (such as __tostring, __len).
template <class T>
void register_type(lua_State* L, const luaL_Reg* methods, const luaL_Reg* metamethods = nullptr) {
  luaL_newmetatable(L, TypeName<T>::value);
  lua_pushcfunction(L, collect<T>);
  lua_setfield(L, -2, "__gc");
  if (metamethods) luaL_setfuncs(L, metamethods, 0);
  lua_newtable(L);
  luaL_setfuncs(L, methods, 0);
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
}

// ---- plain arguments --------------------------------------------------------

double check_number(lua_State* L, int index, const std::string& what);
std::string check_string(lua_State* L, int index, const std::string& what);
// An integer-valued number in [lo, hi].
long long check_integer(lua_State* L, int index, const std::string& what, long long lo, long long hi);

// t[key] = value for the table on top of the stack (results handed to Lua).
void set_number(lua_State* L, const char* key, double value);
void set_integer(lua_State* L, const char* key, long long value);
void set_string(lua_State* L, const char* key, const std::string& value);
void set_boolean(lua_State* L, const char* key, bool value);

// ---- parameter tables -------------------------------------------------------

class TableReader {
 public:
  // `where` names the call in messages, e.g. "ohm.material".
  TableReader(lua_State* L, int index, std::string where);

  bool has(const char* key);
  double number(const char* key, double fallback);
  double required_number(const char* key);
  // As number(), and the value must be positive and finite.
  double positive(const char* key, double fallback);
  double required_positive(const char* key);
  std::string string(const char* key, const std::string& fallback);
  bool boolean(const char* key, bool fallback);
  Vec3 vec3(const char* key, const Vec3& fallback);
  Vec3 required_vec3(const char* key);
  // Pushes the value of `key` (nil when absent) for the caller to convert;
  // the caller pops it.
  void push(const char* key);
  std::string context(const char* key) const { return where_ + ": key '" + key + "'"; }

  // Every key of the table must have been asked for: a typo such as
  // 'resistivty' is an error naming it (and the nearest known key).
  void finish();

 private:
  int get(const char* key);  // pushes value, returns its Lua type
  lua_State* L_;
  int index_;
  std::string where_;
  std::vector<std::string> known_;
};

}  // namespace ohm::lua

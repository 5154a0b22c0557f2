#include "lua/binding.h"

#include <algorithm>
#include <cmath>

namespace ohm::lua {

void set_number(lua_State* L, const char* key, double value) {
  lua_pushnumber(L, value);
  lua_setfield(L, -2, key);
}
void set_integer(lua_State* L, const char* key, long long value) {
  lua_pushinteger(L, static_cast<lua_Integer>(value));
  lua_setfield(L, -2, key);
}
void set_string(lua_State* L, const char* key, const std::string& value) {
  lua_pushstring(L, value.c_str());
  lua_setfield(L, -2, key);
}
void set_boolean(lua_State* L, const char* key, bool value) {
  lua_pushboolean(L, value);
  lua_setfield(L, -2, key);
}

std::string where(lua_State* L) {
  luaL_where(L, 1);
  std::string s = lua_tostring(L, -1);
  lua_pop(L, 1);
  return s;
}

std::string type_of(lua_State* L, int index) {
  if (lua_type(L, index) == LUA_TUSERDATA && lua_getmetatable(L, index)) {
    lua_getfield(L, -1, "__name");
    std::string name = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "userdata";
    lua_pop(L, 2);
    return name;
  }
  return luaL_typename(L, index);
}

double check_number(lua_State* L, int index, const std::string& what) {
  if (lua_type(L, index) != LUA_TNUMBER)
    throw InputError(what + " must be a number, got " + type_of(L, index));
  const double v = lua_tonumber(L, index);
  if (!std::isfinite(v)) throw InputError(what + " must be a finite number, got " + number_text(v));
  return v;
}

std::string check_string(lua_State* L, int index, const std::string& what) {
  if (lua_type(L, index) != LUA_TSTRING)
    throw InputError(what + " must be a string, got " + type_of(L, index));
  return lua_tostring(L, index);
}

long long check_integer(lua_State* L, int index, const std::string& what, long long lo, long long hi) {
  const double v = check_number(L, index, what);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    throw InputError(what + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got " + number_text(v));
  return static_cast<long long>(v);
}

TableReader::TableReader(lua_State* L, int index, std::string where)
    : L_(L), index_(lua_absindex(L, index)), where_(std::move(where)) {
  if (lua_type(L, index_) != LUA_TTABLE)
    throw InputError(where_ + " expects a table of parameters {key = value, ...}, got " + type_of(L, index_));
}

int TableReader::get(const char* key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  lua_pushstring(L_, key);
  return lua_rawget(L_, index_);
}

bool TableReader::has(const char* key) {
  const bool present = get(key) != LUA_TNIL;
  lua_pop(L_, 1);
  return present;
}

void TableReader::push(const char* key) { get(key); }

double TableReader::number(const char* key, double fallback) {
  const int type = get(key);
  double v = fallback;
  if (type == LUA_TNUMBER) {
    v = lua_tonumber(L_, -1);
    // NaN and infinities are never a physical value (and NaN is how an unset
    // material property is stored): refused wherever a number is read.
    if (!std::isfinite(v)) {
      lua_pop(L_, 1);
      throw InputError(context(key) + " must be a finite number, got " + number_text(v));
    }
  } else if (type != LUA_TNIL) {
    const std::string got = type_of(L_, -1);
    lua_pop(L_, 1);
    throw InputError(context(key) + " must be a number, got " + got);
  }
  lua_pop(L_, 1);
  return v;
}

double TableReader::required_number(const char* key) {
  if (!has(key)) throw InputError(where_ + ": missing key '" + key + "'");
  return number(key, 0.0);
}

double TableReader::positive(const char* key, double fallback) {
  const bool given = has(key);
  const double v = number(key, fallback);
  if (given && (!(v > 0.0) || !std::isfinite(v)))
    throw InputError(context(key) + " must be positive and finite, got " + number_text(v));
  return v;
}

double TableReader::required_positive(const char* key) {
  if (!has(key)) throw InputError(where_ + ": missing key '" + key + "'");
  return positive(key, 0.0);
}

bool TableReader::boolean(const char* key, bool fallback) {
  const int type = get(key);
  bool v = fallback;
  if (type == LUA_TBOOLEAN) v = lua_toboolean(L_, -1);
  else if (type != LUA_TNIL) {
    const std::string got = type_of(L_, -1);
    lua_pop(L_, 1);
    throw InputError(context(key) + " must be true or false, got " + got);
  }
  lua_pop(L_, 1);
  return v;
}

std::string TableReader::string(const char* key, const std::string& fallback) {
  const int type = get(key);
  std::string v = fallback;
  if (type == LUA_TSTRING) v = lua_tostring(L_, -1);
  else if (type != LUA_TNIL) {
    const std::string got = type_of(L_, -1);
    lua_pop(L_, 1);
    throw InputError(context(key) + " must be a string, got " + got);
  }
  lua_pop(L_, 1);
  return v;
}

Vec3 TableReader::vec3(const char* key, const Vec3& fallback) {
  const int type = get(key);
  if (type == LUA_TNIL) {
    lua_pop(L_, 1);
    return fallback;
  }
  Vec3 v;
  bool ok = type == LUA_TTABLE && lua_rawlen(L_, -1) == 3;
  for (int k = 0; ok && k < 3; ++k) {
    ok = lua_rawgeti(L_, -1, k + 1) == LUA_TNUMBER;
    v[k] = lua_tonumber(L_, -1);
    lua_pop(L_, 1);
  }
  lua_pop(L_, 1);
  if (!ok || !v.allFinite()) throw InputError(context(key) + " must be a table of three finite numbers {x, y, z}");
  return v;
}

Vec3 TableReader::required_vec3(const char* key) {
  if (!has(key)) throw InputError(where_ + ": missing key '" + key + "'");
  return vec3(key, Vec3::Zero());
}

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}
}  // namespace

void TableReader::finish() {
  lua_pushnil(L_);
  while (lua_next(L_, index_) != 0) {
    lua_pop(L_, 1);  // value
    if (lua_type(L_, -1) != LUA_TSTRING) {
      lua_pop(L_, 1);
      throw InputError(where_ + ": unexpected positional value in the parameter table (use key = value)");
    }
    const std::string key = lua_tostring(L_, -1);
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      lua_pop(L_, 1);
      std::string message = where_ + ": unknown key '" + key + "'";
      std::string best;
      std::size_t best_distance = 3;
      for (const auto& k : known_) {
        const std::size_t d = edit_distance(key, k);
        if (d < best_distance) best_distance = d, best = k;
      }
      if (!best.empty()) message += " (did you mean '" + best + "'?)";
      std::string all;
      for (const auto& k : known_) all += (all.empty() ? "" : ", ") + k;
      throw InputError(message + "; known keys: " + all);
    }
  }
}

}  // namespace ohm::lua

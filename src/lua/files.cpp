#include "io/state_file.h"
#include "lua/api.h"

namespace ohm::lua {

// ohm.save(domain or scene, path): HDF5 state + XDMF beside it (io/state_file.h).
int save(lua_State* L) {
  const std::string path = check_string(L, 2, "ohm.save: path");
  if (const auto s = to_scene(L, 1)) {
    save_scene(*s, path);
    return 0;
  }
  save_domain(*check_held_domain(L, 1, "ohm.save: argument 1 (a domain or a scene)"), path);
  return 0;
}

// ohm.load(path) -> domain
int load(lua_State* L) {
  const std::string path = check_string(L, 1, "ohm.load: path");
  push_domain(L, "ohm.load's path", path, [&] { return load_domain(path); });
  return 1;
}

}  // namespace ohm::lua

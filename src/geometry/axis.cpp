#include "geometry/axis.h"

#include "core/error.h"

namespace ohm {

Axis parse_axis(const std::string& name, const std::string& where) {
  if (name == "x") return 0;
  if (name == "y") return 1;
  if (name == "z") return 2;
  throw InputError(where + ": axis must be \"x\", \"y\" or \"z\", got \"" + name + "\"");
}

}  // namespace ohm

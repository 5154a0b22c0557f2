#pragma once
// Errors that reach the user. Every one names what was wrong and where it came
// from; the Lua layer adds the script's file:line in front.
#include <cstdio>
#include <stdexcept>
#include <string>

namespace ohm {

// Bad input: a wrong value, an impossible request. The user can fix it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file that cannot be read or written, or that is damaged.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run stopped by SIGINT or SIGTERM after writing its last complete step.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A number for a message, to 6 significant digits (std::to_string prints
// %f: a tolerance of 1e-12 would read 0.000000).
inline std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace ohm

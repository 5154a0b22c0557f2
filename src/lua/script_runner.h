#pragma once
// Runs a case script: a fresh Lua 5.4 state with the standard libraries and
// the `ohm` module, the global table `arg` (arg[0] = script path, then one
// entry per key=value pair, numbers converted), and the script called in
// protected mode with a traceback handler (as lua.c's docall does).
#include <string>
#include <utility>
#include <vector>

namespace ohm {

struct ScriptArguments {
  std::string script;
  std::vector<std::pair<std::string, std::string>> values;  // key=value pairs
  bool spice_check = false;  // afterwards, check every solved scene against ngspice
};

// Returns the process exit code: 0 on success, 1 if the script failed (the
// message, starting with file:line:, and the traceback go to stderr) or, with
// spice_check, if a solved scene disagrees with ngspice.
int run_script(const ScriptArguments& args);

}  // namespace ohm

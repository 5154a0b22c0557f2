// ohmdem: electrical conduction, Joule heating and heat conduction in
// continuous DEM domains. See README.md and DESIGN 2.1 for the command line.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "lua/script_runner.h"
#include "parallel/mpi_session.h"

namespace {

const char* const usage =
    "usage: ohmdem [SCRIPT.lua] [key=value ...]\n"
    "       ohmdem --spice-check SCRIPT.lua [key=value ...]\n"
    "       ohmdem --help | --version\n"
    "\n"
    "Runs a Lua case script with the `ohm` module; key=value pairs reach the\n"
    "script in the table `arg` (numbers converted). With no script, runs the\n"
    "default case, lua/cases/cylinder_uniform.lua.\n"
    "--spice-check: after the script, solve every scene it solved with ngspice\n"
    "too and compare (potentials to 1e-9 of the applied voltage, currents to\n"
    "1e-7 of the electrode current); exit 1 if any disagrees.\n"
    "Threads follow OMP_NUM_THREADS; `mpirun -np K ohmdem SCRIPT.lua` runs distributed.\n";

std::string default_case() {
  const char* folder = std::getenv("OHMDEM_CASES");
  return std::string(folder ? folder : OHMDEM_CASES_DIR) + "/cylinder_uniform.lua";
}

}  // namespace

int main(int argc, char** argv) {
  ohm::MpiSession mpi(argc, argv);
  ohm::ScriptArguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return 0;
    }
    if (a == "--version") {
      std::printf("ohmdem %s\n", OHMDEM_VERSION);
      return 0;
    }
    if (a == "--spice-check") {
      args.spice_check = true;
      continue;
    }
    if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr, "ohmdem: unknown option '%s'\n%s", a.c_str(), usage);
      return 2;
    }
    const auto eq = a.find('=');
    if (eq != std::string::npos && eq > 0) {
      args.values.emplace_back(a.substr(0, eq), a.substr(eq + 1));
    } else if (args.script.empty()) {
      args.script = a;
    } else {
      std::fprintf(stderr, "ohmdem: unexpected argument '%s' (one script, then key=value pairs)\n%s",
                   a.c_str(), usage);
      return 2;
    }
  }
  if (args.script.empty()) args.script = default_case();
  if (mpi.size() > 1) {
    if (args.spice_check) {
      if (mpi.rank() == 0) std::fprintf(stderr, "ohmdem: --spice-check runs on one rank: run it without mpirun\n");
      return 2;
    }
    // Every rank runs the whole script; rank 0 speaks for all (errors are
    // still printed by the rank that meets them).
    if (mpi.rank() > 0 && !std::freopen("/dev/null", "w", stdout))
      std::fprintf(stderr, "ohmdem: rank %d cannot silence its output\n", mpi.rank());
  }
  const int code = ohm::run_script(args);
  if (code != 0 && mpi.size() > 1) ohm::MpiSession::abort_job(code);
  return code;
}

#include "io/ngspice_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "io/spice_export.h"

extern char** environ;

namespace ohm {

namespace fs = std::filesystem;

double NgspiceResult::at(const std::string& name) const {
  const auto it = vectors.find(name);
  if (it == vectors.end())
    throw InputError("ngspice: its output for " + deck + " has no vector '" + name + "' (it wrote " +
                     std::to_string(vectors.size()) + " vectors)");
  return it->second;
}

std::string find_ngspice() {
  const char* path = std::getenv("PATH");
  std::istringstream folders(path ? path : "/usr/bin:/bin");
  for (std::string folder; std::getline(folders, folder, ':');) {
    const fs::path candidate = fs::path(folder.empty() ? "." : folder) / "ngspice";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  throw InputError("ngspice: no ngspice on PATH (Debian package ngspice; scripts/setup.sh installs it)");
}

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The last lines of what ngspice printed, for error messages.
std::string tail(const std::string& log, std::size_t lines = 12) {
  std::vector<std::string> all;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) all.push_back(line);
  std::string out;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k) out += "  " + all[k] + "\n";
  return out;
}

// Runs `program args...` in `folder` with stdout and stderr to `log`;
// returns the exit status (or throws if it cannot start or was killed).
int run_in(const std::string& program, const std::vector<std::string>& args, const fs::path& folder,
           const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int started = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (started != 0) throw InputError("ngspice: cannot start " + program + ": " + std::strerror(started));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError("ngspice: lost the ngspice process: " + std::string(std::strerror(errno)));
  if (WIFSIGNALED(status))
    throw InputError("ngspice: killed by signal " + std::to_string(WTERMSIG(status)) + " on " + args.back());
  return WEXITSTATUS(status);
}

// The ASCII raw file of one operating point (ngspice manual, "rawfile").
std::unordered_map<std::string, double> read_raw(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string line;
  std::size_t count = 0, points = 0;
  std::vector<std::string> names;
  std::unordered_map<std::string, double> vectors;
  bool operating_point = false;
  while (std::getline(in, line)) {
    if (line.rfind("Plotname:", 0) == 0) operating_point = line.find("Operating Point") != std::string::npos;
    else if (line.rfind("No. Variables:", 0) == 0) count = std::stoul(line.substr(14));
    else if (line.rfind("No. Points:", 0) == 0) points = std::stoul(line.substr(11));
    else if (line.rfind("Variables:", 0) == 0) {
      for (std::size_t k = 0; k < count && std::getline(in, line); ++k) {
        std::istringstream w(line);
        std::size_t index = 0;
        std::string name;
        if (!(w >> index >> name) || index != k) throw InputError("ngspice: " + where + ": bad variable line '" + line + "'");
        names.push_back(spice_lower(name));
      }
    } else if (line.rfind("Values:", 0) == 0) {
      std::string word;
      in >> word;  // the point index, 0
      for (std::size_t k = 0; k < names.size(); ++k) {
        double v = 0;
        if (!(in >> v)) throw InputError("ngspice: " + where + ": value " + std::to_string(k) + " of " + names[k] + " missing");
        vectors[names[k]] = v;
      }
    }
  }
  if (!operating_point || points != 1 || names.empty() || vectors.size() != count)
    throw InputError("ngspice: " + where + " is not the raw file of one operating point (" + std::to_string(points) +
                     " points, " + std::to_string(vectors.size()) + " of " + std::to_string(count) + " values)");
  return vectors;
}

}  // namespace

std::unordered_map<std::string, double> read_ngspice_raw(const std::string& path) {
  if (!fs::is_regular_file(path)) throw FileError("cannot read ngspice results '" + path + "'");
  return read_raw(read_text(path), path);
}

NgspiceResult run_ngspice(const Netlist& n, const std::string& deck_path) {
  const std::string program = find_ngspice();
  const fs::path deck = fs::absolute(deck_path);
  const fs::path folder = deck.parent_path();
  const fs::path raw = fs::path(deck).replace_extension(".raw");
  const fs::path log = fs::path(deck).replace_extension(".log");
  fs::remove(raw);
  write_spice_file(n, deck.string(), SpiceDeck{raw.filename().string()});

  NgspiceResult out;
  out.deck = deck.string();
  const auto start = std::chrono::steady_clock::now();
  const int status = run_in(program, {"-b", deck.filename().string()}, folder, log);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.log = read_text(log);
  if (status != 0)
    throw InputError("ngspice: exited with status " + std::to_string(status) + " on " + out.deck + ":\n" + tail(out.log));
  std::istringstream lines(out.log);
  for (std::string line; std::getline(lines, line);) {
    const std::string l = spice_lower(line);
    if (l.find("error") != std::string::npos || l.find("singular") != std::string::npos ||
        l.find("fatal") != std::string::npos || l.find("failed") != std::string::npos ||
        l.find("unknown") != std::string::npos)
      throw InputError("ngspice: on " + out.deck + ": " + line);
    // ngspice built with KLU says which solver it used.
    if (const auto at = line.find("Using "); at != std::string::npos && l.find("linear solver") != std::string::npos)
      out.solver = line.substr(at + 6, l.find(" as ") - at - 6);
  }
  if (out.solver.empty()) out.solver = "Sparse 1.3 (this ngspice has no KLU)";
  if (!fs::exists(raw)) throw InputError("ngspice: wrote no results (" + raw.string() + ") for " + out.deck + ":\n" + tail(out.log));
  out.vectors = read_raw(read_text(raw), raw.string());
  return out;
}

}  // namespace ohm

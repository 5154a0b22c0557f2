#include "io/spice_check.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "io/ngspice_runner.h"

namespace ohm {

namespace fs = std::filesystem;

std::string SpiceCheck::summary() const {
  char line[512];
  std::snprintf(line, sizeof line,
                "ngspice check %s: %zu nodes, %zu resistors; potentials max error %.2e of %.4g V (node %s), currents "
                "max error %.2e of %.4g A (%s); ngspice %.3g s (%s), ohmdem %.3g s, ratio %.0f",
                passed ? "passed" : "FAILED", nodes, resistors, potential_error, potential_scale, worst_node.c_str(),
                current_error, current_scale, worst_resistor.c_str(), ngspice_seconds, ngspice_solver.c_str(),
                ohmdem_seconds, ohmdem_seconds > 0 ? ngspice_seconds / ohmdem_seconds : 0.0);
  std::string s = line;
  if (has_reference) {
    std::snprintf(line, sizeof line, "; against the reference output %s: potentials %.2e, currents %.2e",
                  reference_passed ? "passed" : "FAILED", reference_potential_error, reference_current_error);
    s += line;
  }
  return s;
}

namespace {

// Where the deck goes, and its removal afterwards unless kept.
class DeckFolder {
 public:
  explicit DeckFolder(const SpiceCheckOptions& o) : keep_(o.keep) {
    if (!o.path.empty()) {
      deck_ = o.path;
      return;
    }
    static std::atomic<int> counter{0};
    folder_ = fs::temp_directory_path() /
              ("ohmdem-spice-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(folder_);
    deck_ = (folder_ / "network.cir").string();
  }
  ~DeckFolder() {
    if (keep_) return;
    std::error_code ignored;
    if (!folder_.empty()) {
      fs::remove_all(folder_, ignored);
    } else {
      for (const char* ext : {".cir", ".raw", ".log"}) fs::remove(fs::path(deck_).replace_extension(ext), ignored);
    }
  }
  const std::string& deck() const { return deck_; }

 private:
  bool keep_;
  fs::path folder_;
  std::string deck_;
};

// Largest differences between ohmdem's values and one set of ngspice vectors.
struct Comparison {
  const Netlist& n;
  const std::unordered_map<std::string, double>& vectors;
  std::string from;  // for messages
  double potential = 0.0, current = 0.0;  // absolute
  std::string worst_node, worst_resistor;
  std::size_t nodes = 0, resistors = 0;

  double at(const std::string& name) const {
    const auto it = vectors.find(name);
    if (it == vectors.end()) throw InputError("ngspice: " + from + " has no vector '" + name + "'");
    return it->second;
  }
  void add_potential(int node, double ohmdem) {
    const double d = std::abs(at("v(" + n.nodes[node] + ")") - ohmdem);
    if (d > potential || worst_node.empty()) potential = d, worst_node = n.nodes[node];
    ++nodes;
  }
  void add_current(std::size_t resistor, double ohmdem) {
    const std::string& name = n.resistors[resistor].name;
    const double d = std::abs(at("i(@" + name + "[i])") - ohmdem);
    if (d > current || worst_resistor.empty()) current = d, worst_resistor = name;
    ++resistors;
  }
};

// Both comparisons (fresh run, reference) from one list of ohmdem's values.
struct OhmdemValues {
  std::vector<std::pair<int, double>> potentials;        // node, V
  std::vector<std::pair<std::size_t, double>> currents;  // resistor, A
};

void compare(const Netlist& n, const NgspiceResult& spice, const OhmdemValues& v, const SpiceCheckOptions& o,
             SpiceCheck& out) {
  auto run = [&](const std::unordered_map<std::string, double>& vectors, const std::string& from) {
    Comparison c{n, vectors, from, 0.0, 0.0, {}, {}, 0, 0};
    for (const auto& [node, u] : v.potentials) c.add_potential(node, u);
    for (const auto& [resistor, i] : v.currents) c.add_current(resistor, i);
    return c;
  };
  auto relative = [](double d, double scale) { return scale > 0 ? d / scale : d; };
  const Comparison fresh = run(spice.vectors, spice.deck);
  out.nodes = fresh.nodes;
  out.resistors = fresh.resistors;
  out.worst_node = fresh.worst_node;
  out.worst_resistor = fresh.worst_resistor;
  out.potential_error = relative(fresh.potential, out.potential_scale);
  out.current_error = relative(fresh.current, out.current_scale);
  out.ngspice_seconds = spice.seconds;
  out.ngspice_solver = spice.solver;
  out.passed = out.potential_error <= o.potential_tolerance && out.current_error <= o.current_tolerance;
  if (!o.reference.empty()) {
    const Comparison ref = run(read_ngspice_raw(o.reference), o.reference);
    out.has_reference = true;
    out.reference_potential_error = relative(ref.potential, out.potential_scale);
    out.reference_current_error = relative(ref.current, out.current_scale);
    out.reference_passed =
        out.reference_potential_error <= o.potential_tolerance && out.reference_current_error <= o.current_tolerance;
  }
}

double range(const std::vector<double>& v) {
  double lo = INFINITY, hi = -INFINITY;
  for (double x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  return hi > lo ? hi - lo : 0.0;
}

double largest_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

SpiceCheck spice_check(Scene& s, const SpiceCheckOptions& options) {
  const SceneNetlist exported = scene_netlist(s, options.region);
  const ElectricModel& e = *s.electric;
  const ElectricSolution& sol = *e.solution;
  DeckFolder folder(options);
  const NgspiceResult spice = run_ngspice(exported.netlist, folder.deck());

  SpiceCheck out;
  out.deck = folder.deck();
  out.ohmdem_seconds = sol.report.seconds;
  out.potential_scale = range(sol.potential);
  out.current_scale = largest_abs(sol.electrode_current);
  for (const CurrentCondition& c : e.conditions.currents) out.current_scale = std::max(out.current_scale, std::abs(c.value));
  if (out.current_scale == 0.0) out.current_scale = largest_abs(sol.current);
  OhmdemValues values;
  for (std::size_t k = 0; k < exported.node_element.size(); ++k)
    if (exported.interior[k]) values.potentials.emplace_back(static_cast<int>(k), sol.potential[exported.node_element[k]]);
  for (std::size_t r = 0; r < exported.resistor_bond.size(); ++r)
    values.currents.emplace_back(r, sol.current[exported.resistor_bond[r]]);
  compare(exported.netlist, spice, values, options, out);
  return out;
}

SpiceCheck spice_check(const Netlist& n, const SolverSettings& solver, const SpiceCheckOptions& options) {
  if (options.region) throw InputError("spice_check: region is for scenes, not netlists");
  const NetlistSolution sol = solve_netlist(n, solver);
  DeckFolder folder(options);
  const NgspiceResult spice = run_ngspice(n, folder.deck());

  SpiceCheck out;
  out.deck = folder.deck();
  out.ohmdem_seconds = sol.seconds;
  out.potential_scale = range(sol.potential);
  out.current_scale = largest_abs(sol.source_current);
  for (const SpiceSource& i : n.current_sources) out.current_scale = std::max(out.current_scale, std::abs(i.value));
  if (out.current_scale == 0.0) out.current_scale = largest_abs(sol.resistor_current);
  OhmdemValues values;
  for (std::size_t k = 1; k < n.nodes.size(); ++k) values.potentials.emplace_back(static_cast<int>(k), sol.potential[k]);
  for (std::size_t r = 0; r < n.resistors.size(); ++r) values.currents.emplace_back(r, sol.resistor_current[r]);
  compare(n, spice, values, options, out);
  return out;
}

}  // namespace ohm

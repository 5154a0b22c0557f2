#pragma once
// The ngspice cross-check: the same network solved by ngspice and by ohmdem,
// compared node by node and resistor by resistor.
//   potential error = max |u_ngspice - u_ohmdem| / (max u - min u of ohmdem's
//                     solution: the applied voltage when two electrodes drive it)
//   current error   = max |i_ngspice - i_ohmdem| / (largest electrode or
//                     imposed current; the largest resistor current if none)
#include <string>

#include "io/spice_export.h"
#include "io/spice_solve.h"

namespace ohm {

struct SpiceCheckOptions {
  std::string path;   // the deck to write; empty: a fresh temporary folder
  bool keep = false;  // keep the deck, raw file and log afterwards
  const SpiceRegion* region = nullptr;  // scenes only: a window
  double potential_tolerance = 1e-9, current_tolerance = 1e-7;
  // An ngspice raw file kept from an earlier run: ohmdem is compared with
  // it too (the same measures), so a change in either program shows.
  std::string reference;
};

struct SpiceCheck {
  std::size_t nodes = 0, resistors = 0;  // compared
  double potential_error = 0.0, current_error = 0.0;
  double potential_scale = 0.0, current_scale = 0.0;
  std::string worst_node, worst_resistor;
  double ngspice_seconds = 0.0, ohmdem_seconds = 0.0;
  std::string ngspice_solver;
  std::string deck;  // where it was (kept or not)
  bool passed = false;  // both errors within the tolerances
  // Against options.reference, when given.
  bool has_reference = false, reference_passed = false;
  double reference_potential_error = 0.0, reference_current_error = 0.0;
  std::string summary() const;  // one line with all of the above
};

// The scene's last solution (solved first if needed) against ngspice.
SpiceCheck spice_check(Scene& s, const SpiceCheckOptions& options);
// A netlist solved by ohmdem (solve_netlist) against ngspice on the same netlist.
SpiceCheck spice_check(const Netlist& n, const SolverSettings& solver, const SpiceCheckOptions& options);

}  // namespace ohm

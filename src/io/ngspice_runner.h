#pragma once
// Runs Debian's ngspice in batch mode on a netlist and reads back its
// operating point: every node voltage v(node), every resistor current
// i(@r[i]) and every voltage-source current i(v), from the ASCII raw file the
// deck's .control block writes (io/spice_netlist.h: SpiceDeck).
//
// ngspice missing, exiting non-zero, printing an error or a singular-matrix
// message, or writing a raw file that is not one operating point is an
// error naming what happened, with the end of ngspice's output.
#include <string>
#include <unordered_map>

#include "io/spice_netlist.h"

namespace ohm {

struct NgspiceResult {
  std::unordered_map<std::string, double> vectors;  // "v(e1)", "i(@r0[i])", "i(v1)"
  double seconds = 0.0;  // wall time of the ngspice process
  std::string solver;    // the linear solver it reported using
  std::string log;       // what ngspice printed
  std::string deck;      // the netlist file it ran

  // Throws InputError naming the vector if ngspice did not write it.
  double at(const std::string& name) const;
};

// Writes `deck_path` (its folder must exist) and, beside it, the raw data and
// ngspice's log (same stem, .raw and .log), then runs `ngspice -b` there.
NgspiceResult run_ngspice(const Netlist& n, const std::string& deck_path);

// An ASCII raw file ngspice wrote for one operating point (a committed
// reference, say). Throws FileError if unreadable, InputError if not one.
std::unordered_map<std::string, double> read_ngspice_raw(const std::string& path);

// Throws InputError if no ngspice executable is on PATH.
std::string find_ngspice();

}  // namespace ohm

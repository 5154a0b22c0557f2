#pragma once
// A SPICE netlist (io/spice_netlist.h) solved by ohmdem's own network solver,
// so that any netlist, exported or written by hand, can be compared with
// ngspice both ways.
//
// Translation: every node is an element and every resistor a bond of
// conductance 1/R (parallel resistors between one pair of nodes share a bond;
// each keeps its own current); ground is an imposed potential of 0; a
// voltage source from a node to ground imposes that node's potential; a
// voltage source whose other end is a node touched only by it and by one
// resistor is an EMF in series with that resistor (how the exporter writes
// bond EMFs); a current source injects its current at n- and draws it at n+.
// Any other voltage source is refused, naming its line.
#include <string>
#include <vector>

#include "electric/conjugate_gradient.h"
#include "electric/solvers.h"
#include "io/spice_netlist.h"

namespace ohm {

struct NetlistSolution {
  std::vector<double> potential;        // per netlist node, V
  std::vector<double> resistor_current; // per resistor, A, from node a to node b
  std::vector<double> source_current;   // per voltage source, SPICE's i(V): from n+ through the source to n-
  SolveReport report;
  double seconds = 0.0;                 // translation and solve, wall time
};

// Throws InputError for a netlist outside the subset, floating nodes, or a
// solver that did not converge.
NetlistSolution solve_netlist(const Netlist& n, const SolverSettings& settings);

}  // namespace ohm

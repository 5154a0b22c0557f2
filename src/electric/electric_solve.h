#pragma once
// The electrical problem of a scene, solved once (DESIGN 1.3, eq. 3-6):
// K u = A^T C b - f on the free elements, then branch currents and the
// electrode currents and resistance.
//
//   solve_electric:  classify elements -> right-hand side -> solve K u
//                    -> branch currents -> electrode currents, resistance
#include <limits>
#include <string>
#include <vector>

#include "core/domain.h"
#include "electric/boundary_conditions.h"
#include "electric/network.h"
#include "electric/solvers.h"
#include "parallel/subdomain.h"

namespace ohm {

// What to do with connected components that touch no imposed potential
// (their potentials are undefined). Default: drop them, say so.
enum class FloatingPolicy { drop, error };
FloatingPolicy parse_floating_policy(const std::string& name);  // "drop" | "error"

struct ElectricSettings {
  SolverSettings solver;
  FloatingPolicy floating = FloatingPolicy::drop;
};

struct ElectricSolution {
  std::vector<double> potential;          // V per element; NaN for dropped floating elements
  std::vector<double> current;            // A per bond, from first to second element
  std::vector<double> voltage_drop;       // V per bond, u_first - u_second
  std::vector<double> electrode_current;  // per potential condition: A from the electrode into the domain
  std::vector<double> injected_potential; // per current condition: mean potential of its elements, V
  std::vector<double> contact_power;      // W per element dissipated between it and face electrodes; empty if none
  // R = (V_a - V_b) / I_a when exactly two imposed potentials differ (I_a
  // or -I_b, whichever round-off spoils least); NaN otherwise. An open circuit (no bonded path joins the two electrodes) is
  // found from the graph, not from a small current: open_circuit is set, R is
  // +infinity and no bond carries current between them.
  double resistance = std::numeric_limits<double>::quiet_NaN();
  bool open_circuit = false;
  // Largest current imbalance at a free element (sum of its bond currents
  // minus what is injected there), over the largest electrode current.
  double kirchhoff_residual = 0.0;
  // Warm-started re-solves at a tighter tolerance that strong resistivity
  // contrasts needed before Kirchhoff's law held to 100 x tolerance
  // (iterative solvers; their iterations are counted in report).
  int refinements = 0;
  SolveReport report;
  std::size_t floating_components = 0, floating_elements = 0;
  std::vector<index_t> floating_ids;  // the dropped elements
  std::string floating_message;  // empty when every component is anchored
};

// warm_start: potentials to start an iterative solver from (or null).
// Throws InputError for inconsistent conditions, floating components under
// the "error" policy, and a solver that did not converge.
ElectricSolution solve_electric(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                const ElectricSettings& settings, const std::vector<double>* warm_start = nullptr);

// The same problem solved on the ranks' shares of the domain
// (parallel/subdomain.h): each rank passes its share, the network built on
// it, and the conditions of the whole domain (global indices; each rank
// keeps the elements and bonds it holds). Potentials, currents and voltage
// drops are per element and bond of the share (ghosts included), as are
// contact_power; electrode currents, R, injected potentials, the Kirchhoff
// residual and the floating counts and ids are the whole domain's. All are
// the same bits as solve_electric on the whole domain: each rank evaluates
// its own elements and sums over a set are taken in the set's order (with
// "ssor-cg" and "amg-cg", whose blocks and hierarchy follow the ranks: the
// bits they give on the whole domain's rows on the same ranks). Direct
// solvers and eigen-cg are refused, as on several ranks. warm_start: per
// element of the share.
ElectricSolution solve_electric(const Subdomain& share, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                const ElectricSettings& settings, const Communicator& ranks,
                                const std::vector<double>* warm_start = nullptr);

}  // namespace ohm

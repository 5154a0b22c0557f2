#pragma once
// Joule heating (DESIGN 1.4): a bond dissipates P_b = eta w_b (du_b + b_b)
// = eta w_b^2 / c_b (its current times the drop across its resistor; without
// an EMF, eta du w), and each half-bond's share goes to its own element, in
// proportion to its part of the resistance (rho_i l_i : rho_j l_j; halves for
// one material and equal radii). So the heat handed to the elements sums to
// eta times the power the electrodes and EMFs deliver, to round-off.
#include <vector>

#include "core/domain.h"
#include "electric/electric_solve.h"
#include "electric/network.h"

namespace ohm {

// W per element. eta in [0, 1]: the share of the electrical power that heats.
std::vector<double> joule_power(const Domain& d, const ElectricalNetwork& net, const ElectricSolution& solution,
                                double eta);

}  // namespace ohm

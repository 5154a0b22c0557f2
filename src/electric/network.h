#pragma once
// The resistor network of a domain (DESIGN 1.3, eq. 1-2 of the paper): each
// bond a resistor R_ij = rho_e l_ij / S_ij between the two element centres.
// A bond between two materials is two half-bonds in series, split at the
// contact plane (l_i = l r_i / (r_i + r_j)), each with its own resistivity:
//   R_ij = (rho_i l_i + rho_j l_j) / S_ij.
#include <vector>

#include "core/domain.h"
#include "electric/transmission_surface.h"

namespace ohm {

struct ElectricalNetwork {
  std::vector<double> surface;          // S_i, m^2
  std::vector<double> volume_fraction;  // f_v,i
  std::vector<double> bond_surface;     // S_ij from the surface model (table: sqrt(S_i S_j)), m^2
  std::vector<double> conductance;      // c_b = 1 / R_b, siemens
  std::vector<double> first_share;      // rho_i l_i / (rho_i l_i + rho_j l_j): the first half-bond's part of R_b
  std::vector<double> resistivity;      // rho_e,i at the element's temperature (face electrodes), ohm m
};

// temperature (K per element, or null): materials with a resistivity
// coefficient then take rho_e(theta_i) = rho_0 (1 + beta (theta_i - theta_0))
// in each element's half-bond. Throws InputError if a material in use has no
// resistivity, or if it is not positive at an element's temperature.
ElectricalNetwork build_network(const Domain& d, const SurfaceModel& surfaces,
                                const std::vector<double>* temperature = nullptr);

// The largest relative change of any element's resistivity between two
// temperature fields (0 when no material depends on temperature).
double resistivity_change(const Domain& d, const std::vector<double>& before, const std::vector<double>& after);

}  // namespace ohm

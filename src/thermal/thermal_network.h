#pragma once
// The heat-conduction network (DESIGN 1.5, Terreros et al.): the bonds of the
// domain carry heat with conductance g_ij = lambda S_ij / l_ij (a bond
// between two materials: two half-bonds in series split where the surface
// model cuts the bond (table: the contact plane, l_i = l r_i / (r_i + r_j)),
// so g = S_ij / (l_i / lambda_i + l_j / lambda_j)); each element holds the heat capacity of its cell,
// C_i = rho_c c V_i / f_v,i (V_i the sphere's volume, f_v,i the share of its
// cell it fills, from the same surface model as the electrical network).
#include <vector>

#include "core/domain.h"
#include "electric/transmission_surface.h"

namespace ohm {

struct ThermalNetwork {
  std::vector<double> conductance;  // g_b, W/K per bond
  std::vector<double> capacity;     // C_i, J/K per element
};

// Throws InputError naming the material and property if a material in use
// has no density, specific heat or conductivity.
ThermalNetwork build_thermal_network(const Domain& d, const SurfaceModel& surfaces);

}  // namespace ohm

#include "thermal/thermal_network.h"

#include <cmath>
#include <numbers>

#include "core/parallel_for.h"

namespace ohm {

ThermalNetwork build_thermal_network(const Domain& d, const SurfaceModel& surfaces) {
  require_bond_lengths(d, "the thermal network");
  const SurfaceFields fields = surfaces.compute(d);
  const std::size_t kinds = d.materials.size();
  std::vector<double> lambda(kinds), rho_c(kinds);  // W/(m K); J/(m^3 K)
  for (std::size_t k = 0; k < kinds; ++k) {
    const Material& m = d.materials[k];
    lambda[k] = m.require(&Material::conductivity, "conductivity", "the thermal model");
    rho_c[k] = m.require(&Material::density, "density", "the thermal model") *
               m.require(&Material::specific_heat, "specific_heat", "the thermal model");
  }
  ThermalNetwork net;
  const std::size_t n = d.count(), m = d.bond_count();
  net.capacity.resize(n);
  parallel_for(n, [&](std::size_t i) {
    const double r = d.radius[i];
    net.capacity[i] = rho_c[d.material[i]] * (4.0 / 3.0 * std::numbers::pi * r * r * r) / fields.volume_fraction[i];
  });
  const BondGraph& g = d.bonds;
  net.conductance.resize(m);
  parallel_for(m, [&](std::size_t b) {
    const index_t i = g.first[b], j = g.second[b];
    const double l = g.length[b], cut = fields.first_fraction[b];
    const double resistance =
        (l * cut / lambda[d.material[i]] + l * (1.0 - cut) / lambda[d.material[j]]) / fields.bond[b];
    net.conductance[b] = 1.0 / resistance;
  });
  return net;
}

}  // namespace ohm

#include "electric/network.h"

#include <cmath>

namespace ohm {

ElectricalNetwork build_network(const Domain& d, const SurfaceModel& surfaces) {
  ElectricalNetwork net;
  surfaces.compute(d, net.surface, net.volume_fraction);
  std::vector<double> resistivity(d.materials.size());
  for (std::size_t k = 0; k < d.materials.size(); ++k)
    resistivity[k] = d.materials[k].require(&Material::resistivity, "resistivity", "the electrical model");
  const BondGraph& g = d.bonds;
  const std::size_t m = g.bond_count();
  net.bond_surface.resize(m);
  net.conductance.resize(m);
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < m; ++b) {
    const index_t i = g.first[b], j = g.second[b];
    const double s = std::sqrt(net.surface[i] * net.surface[j]);
    const double ri = d.radius[i], rj = d.radius[j], l = g.length[b];
    const double resistance = (resistivity[d.material[i]] * l * ri / (ri + rj) +
                               resistivity[d.material[j]] * l * rj / (ri + rj)) / s;
    net.bond_surface[b] = s;
    net.conductance[b] = 1.0 / resistance;
  }
  return net;
}

}  // namespace ohm

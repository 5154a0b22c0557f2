#include "electric/network.h"

#include <algorithm>
#include <cmath>

#include "core/parallel_for.h"

namespace ohm {

ElectricalNetwork build_network(const Domain& d, const SurfaceModel& surfaces, const std::vector<double>* temperature) {
  require_bond_lengths(d, "the electrical network");
  ElectricalNetwork net;
  SurfaceFields fields = surfaces.compute(d);
  net.surface = std::move(fields.element);
  net.volume_fraction = std::move(fields.volume_fraction);
  net.bond_surface = std::move(fields.bond);
  bool any_dependent = false;
  for (const Material& m : d.materials) {
    m.require(&Material::resistivity, "resistivity", "the electrical model");
    any_dependent = any_dependent || m.temperature_dependent();
  }
  // Per element: rho_e of its material, at its temperature where that matters.
  std::vector<double>& resistivity = net.resistivity;
  resistivity.resize(d.count());
  for (std::size_t i = 0; i < d.count(); ++i) {
    const Material& m = d.materials[d.material[i]];
    resistivity[i] = temperature && any_dependent ? m.resistivity_at((*temperature)[i]) : m.resistivity;
  }
  const BondGraph& g = d.bonds;
  const std::size_t m = g.bond_count();
  net.conductance.resize(m);
  net.first_share.resize(m);
  parallel_for(m, [&](std::size_t b) {
    const index_t i = g.first[b], j = g.second[b];
    const double s = net.bond_surface[b], l = g.length[b], cut = fields.first_fraction[b];
    const double first = resistivity[i] * l * cut;
    const double second = resistivity[j] * l * (1.0 - cut);
    net.conductance[b] = 1.0 / ((first + second) / s);
    net.first_share[b] = first / (first + second);
  });
  return net;
}

double resistivity_change(const Domain& d, const std::vector<double>& before, const std::vector<double>& after) {
  double change = 0.0;
  for (std::size_t i = 0; i < d.count(); ++i) {
    const Material& m = d.materials[d.material[i]];
    if (!m.temperature_dependent()) continue;
    const double a = m.resistivity_at(before[i]), b = m.resistivity_at(after[i]);
    change = std::max(change, std::abs(b - a) / a);
  }
  return change;
}

}  // namespace ohm

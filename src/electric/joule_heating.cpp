#include "electric/joule_heating.h"

#include "core/parallel_for.h"

namespace ohm {

std::vector<double> joule_power(const Domain& d, const ElectricalNetwork& net, const ElectricSolution& solution,
                                double eta) {
  const BondGraph& g = d.bonds;
  const std::size_t n = d.count();
  std::vector<double> power(n, 0.0);
  // Gathered per element over its CSR row (no atomics, any thread count).
  parallel_for(n, [&](std::size_t i) {
    double p = 0.0;
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
      const index_t b = g.bond[k];
      if (net.conductance[b] == 0.0) continue;  // broken: carries nothing
      const double w = solution.current[b];
      const double share = g.first[b] == static_cast<index_t>(i) ? net.first_share[b] : 1.0 - net.first_share[b];
      p += share * w * w / net.conductance[b];
    }
    // The part of its cell between the element and a face electrode.
    if (!solution.contact_power.empty()) p += solution.contact_power[i];
    power[i] = eta * p;
  });
  return power;
}

}  // namespace ohm

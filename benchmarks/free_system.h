#pragma once
// The benchmarks' free-element system of imposed potentials: which elements
// are free (not imposed, and in a component that touches an imposed
// potential: the others float, and solve_electric drops them), and the
// right-hand side of K u = rhs, the imposed neighbours' share.
#include <cstdint>
#include <vector>

#include "core/domain.h"
#include "electric/boundary_conditions.h"
#include "electric/components.h"
#include "electric/network.h"

struct FreeSystem {
  std::vector<char> free;
  std::vector<double> rhs;
  FreeSystem(const ohm::Domain& d, const ohm::ElectricalNetwork& net, const ohm::ElectricalConditions& bc) {
    const std::size_t n = d.count();
    std::vector<double> imposed(n, 0.0);
    std::vector<char> held(n, 0);
    for (const auto& p : bc.potentials)
      for (ohm::index_t i : p.elements) held[i] = 1, imposed[i] = p.value;
    const ohm::Components parts = ohm::connected_components(d.bonds, n, &net.conductance);
    std::vector<char> anchored(parts.count, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (held[i]) anchored[parts.id[i]] = 1;
    free.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) free[i] = !held[i] && anchored[parts.id[i]];
    rhs.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::int64_t k = d.bonds.offset[i]; free[i] && k < d.bonds.offset[i + 1]; ++k)
        if (held[d.bonds.neighbor[k]]) rhs[i] += net.conductance[d.bonds.bond[k]] * imposed[d.bonds.neighbor[k]];
  }
};

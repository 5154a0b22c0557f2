#include "electric/contact_resistance.h"

#include <cmath>
#include <utility>

namespace ohm {

double holm_conductance(double rho_i, double rho_j, double r_i, double r_j, double overlap) {
  const double spot = std::sqrt(r_i * r_j / (r_i + r_j) * overlap);
  return 4.0 * spot / (rho_i + rho_j);
}

ContactNetwork with_contacts(const Domain& d, const ElectricalNetwork& net, const std::vector<TouchingPair>& contacts) {
  ContactNetwork c{d, net, {}, {}};
  BondGraph& g = c.domain.bonds;
  ElectricalNetwork& out = c.network;
  g.first.clear(), g.second.clear(), g.length.clear();
  out.conductance.clear(), out.first_share.clear(), out.bond_surface.clear();
  auto push = [&](index_t i, index_t j, double length, double conductance, double share, double surface,
                  index_t bond, index_t contact) {
    g.first.push_back(i), g.second.push_back(j), g.length.push_back(length);
    out.conductance.push_back(conductance), out.first_share.push_back(share), out.bond_surface.push_back(surface);
    c.bond_of.push_back(bond), c.contact_of.push_back(contact);
  };
  auto push_contact = [&](std::size_t k, index_t bond) {
    const TouchingPair& t = contacts[k];
    const double rho_i = net.resistivity[t.first], rho_j = net.resistivity[t.second];
    const double r_i = d.radius[t.first], r_j = d.radius[t.second];
    const double spot2 = r_i * r_j / (r_i + r_j) * t.overlap;
    push(t.first, t.second, (d.position(t.second) - d.position(t.first)).norm(),
         holm_conductance(rho_i, rho_j, r_i, r_j, t.overlap), rho_i / (rho_i + rho_j), M_PI * spot2, bond,
         static_cast<index_t>(k));
  };
  const BondGraph& bonds = d.bonds;
  std::size_t b = 0, k = 0;
  while (b < bonds.bond_count() || k < contacts.size()) {
    const bool take_bond =
        k == contacts.size() ||
        (b < bonds.bond_count() && std::pair(bonds.first[b], bonds.second[b]) <= std::pair(contacts[k].first, contacts[k].second));
    if (!take_bond) {
      push_contact(k++, -1);
    } else if (k < contacts.size() && bonds.first[b] == contacts[k].first && bonds.second[b] == contacts[k].second) {
      push_contact(k++, static_cast<index_t>(b++));  // a broken bond's pair touching again
    } else {
      push(bonds.first[b], bonds.second[b], bonds.length[b], net.conductance[b], net.first_share[b],
           net.bond_surface[b], static_cast<index_t>(b), -1);
      ++b;
    }
  }
  g.build_adjacency(d.count());
  return c;
}

void fold_contacts(const ContactNetwork& c, const std::vector<TouchingPair>& contacts, ElectricSolution& solution,
                   std::size_t bonds) {
  const std::size_t n = c.domain.count();
  if (solution.contact_power.empty()) solution.contact_power.assign(n, 0.0);
  std::vector<double> current(bonds, 0.0), drop(bonds, 0.0);
  for (std::size_t e = 0; e < c.bond_of.size(); ++e) {
    const index_t b = c.bond_of[e], k = c.contact_of[e];
    if (k < 0) {
      current[b] = solution.current[e];
      drop[b] = solution.voltage_drop[e];
      continue;
    }
    if (b >= 0) drop[b] = solution.voltage_drop[e];  // a broken bond: its ends' difference, no current
    const double w = solution.current[e], g = c.network.conductance[e];
    if (!(g > 0) || !std::isfinite(w)) continue;
    const double power = w * w / g, share = c.network.first_share[e];
    solution.contact_power[contacts[k].first] += share * power;
    solution.contact_power[contacts[k].second] += (1.0 - share) * power;
  }
  solution.current = std::move(current);
  solution.voltage_drop = std::move(drop);
}

}  // namespace ohm

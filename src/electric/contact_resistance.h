#pragma once
// Contact resistance between touching elements that no bond joins (pieces
// of a broken body pressed together): Holm's constriction resistance of a
// circular spot of radius a between two bodies of resistivities rho_i and
// rho_j (R. Holm, Electric Contacts, 1967),
//   R_c = rho_i / (4 a) + rho_j / (4 a),
// with the spot of two spheres pressed into an overlap delta taken from
// Hertz's geometry, a = sqrt(r* delta), r* = r_i r_j / (r_i + r_j). No film
// resistance: clean metal on metal. Each such contact is one more resistor
// of the network for the solve; its Joule heat goes to its two elements in
// the shares rho_i : rho_j.
#include <vector>

#include "core/domain.h"
#include "electric/electric_solve.h"
#include "electric/network.h"

namespace ohm {

struct TouchingPair {
  index_t first, second;
  double overlap;  // m, > 0
};

// 1 / R_c, siemens.
double holm_conductance(double rho_i, double rho_j, double r_i, double r_j, double overlap);

// The network of one solve: the domain's bonds and the contacts merged in
// (first, second) order, as the bond graph keeps them. A contact between
// the two elements of a broken bond (conductance 0) takes that bond's slot.
struct ContactNetwork {
  Domain domain;                  // `d` with the merged bonds
  ElectricalNetwork network;
  std::vector<index_t> bond_of;     // per resistor: the domain's bond, or -1
  std::vector<index_t> contact_of;  // per resistor: the contact, or -1
};
// contacts: sorted by (first, second), first < second; net.resistivity
// gives rho per element.
ContactNetwork with_contacts(const Domain& d, const ElectricalNetwork& net, const std::vector<TouchingPair>& contacts);

// A solution on c, back on the domain's bonds: each contact's Joule heat
// joins solution.contact_power in the shares rho_i : rho_j, its current
// leaves the bond arrays (a broken bond still carries none), and `net`
// (the domain's own network) stays the one of the solution.
void fold_contacts(const ContactNetwork& c, const std::vector<TouchingPair>& contacts, ElectricSolution& solution,
                   std::size_t bonds);

}  // namespace ohm

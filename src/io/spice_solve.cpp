#include "io/spice_solve.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/domain.h"
#include "core/error.h"
#include "electric/components.h"
#include "electric/electric_solve.h"

namespace ohm {

namespace {

// A voltage source read as an EMF: `internal` is the node between the
// source and its one resistor, `outer` the source's other end.
struct SeriesEmf {
  int internal = -1, outer = -1;
  double rise = 0.0;  // u_internal - u_outer
};

std::string at_line(int line) { return line > 0 ? " (line " + std::to_string(line) + ")" : ""; }

}  // namespace

NetlistSolution solve_netlist(const Netlist& n, const SolverSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  const int nodes = static_cast<int>(n.nodes.size());
  std::vector<int> resistors_at(nodes, 0), voltage_at(nodes, 0), current_at(nodes, 0);
  for (const SpiceResistor& r : n.resistors) ++resistors_at[r.a], ++resistors_at[r.b];
  for (const SpiceSource& v : n.voltage_sources) ++voltage_at[v.plus], ++voltage_at[v.minus];
  for (const SpiceSource& i : n.current_sources) ++current_at[i.plus], ++current_at[i.minus];

  // 1. Voltage sources: imposed potentials or series EMFs.
  std::vector<SeriesEmf> emf(n.voltage_sources.size());
  std::vector<int> grounded_source(nodes, -1);  // node -> the source that fixes it
  std::vector<int> emf_of_node(nodes, -1);      // internal node -> its source
  for (std::size_t s = 0; s < n.voltage_sources.size(); ++s) {
    const SpiceSource& v = n.voltage_sources[s];
    if (v.plus == 0 || v.minus == 0) {
      const int p = v.plus == 0 ? v.minus : v.plus;
      if (grounded_source[p] >= 0)
        throw InputError("netlist: node " + n.nodes[p] + " has two voltage sources to ground, " +
                         n.voltage_sources[grounded_source[p]].name + " and " + v.name + at_line(v.line));
      grounded_source[p] = static_cast<int>(s);
      continue;
    }
    auto series_end = [&](int m) {
      return resistors_at[m] == 1 && voltage_at[m] == 1 && current_at[m] == 0 && emf_of_node[m] < 0;
    };
    if (series_end(v.plus)) emf[s] = {v.plus, v.minus, v.value};
    else if (series_end(v.minus)) emf[s] = {v.minus, v.plus, -v.value};
    else
      throw InputError("netlist: voltage source " + v.name + at_line(v.line) +
                       " joins two nodes that are not ground; ohmdem reads such a source only in series with "
                       "one resistor (an EMF: one of its nodes touched by nothing else)");
    emf_of_node[emf[s].internal] = static_cast<int>(s);
  }

  // 2. Elements: every node but the internal nodes of EMFs.
  std::vector<index_t> element(nodes, -1);
  Domain d;
  for (int k = 0; k < nodes; ++k)
    if (emf_of_node[k] < 0) {
      element[k] = static_cast<index_t>(d.count());
      d.add_element(Vec3::Zero(), 1.0, 0);
    }

  // 3. Bonds: resistors, an EMF's resistor from the source's outer node;
  // parallel resistors between one pair of elements summed into one bond.
  struct Branch {
    index_t i, j;
    double conductance, emf;  // emf drives current from i to j
  };
  std::map<std::pair<index_t, index_t>, std::size_t> bond_of_pair;
  std::vector<Branch> branches;
  for (std::size_t k = 0; k < n.resistors.size(); ++k) {
    const SpiceResistor& r = n.resistors[k];
    int a = r.a, b = r.b;
    double rise = 0.0;  // emf from a to b
    if (emf_of_node[a] >= 0) rise += emf[emf_of_node[a]].rise, a = emf[emf_of_node[a]].outer;
    if (emf_of_node[b] >= 0) rise -= emf[emf_of_node[b]].rise, b = emf[emf_of_node[b]].outer;
    if (a == b)
      throw InputError("netlist: resistor " + r.name + at_line(r.line) + " and its series source close a loop on node " +
                       n.nodes[a]);
    index_t i = element[a], j = element[b];
    if (i > j) std::swap(i, j), rise = -rise;
    const auto [it, added] = bond_of_pair.try_emplace({i, j}, branches.size());
    if (added) {
      branches.push_back({i, j, 1.0 / r.ohms, rise});
    } else {
      // Parallel branches c1 (du + e1) + c2 (du + e2) = (c1 + c2)(du + e):
      // one bond with the summed conductance and the conductance-weighted
      // EMF (Norton), exact for the node potentials.
      Branch& existing = branches[it->second];
      const double c = 1.0 / r.ohms, total = existing.conductance + c;
      existing.emf = (existing.conductance * existing.emf + c * rise) / total;
      existing.conductance = total;
    }
  }
  std::vector<std::size_t> order(branches.size());
  for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return std::pair(branches[p].i, branches[p].j) < std::pair(branches[q].i, branches[q].j);
  });
  ElectricalNetwork net;
  ElectricalConditions bc;
  for (const std::size_t b : order) {
    const index_t bond = static_cast<index_t>(d.bonds.first.size());
    d.bonds.first.push_back(branches[b].i);
    d.bonds.second.push_back(branches[b].j);
    d.bonds.length.push_back(1.0);
    net.conductance.push_back(branches[b].conductance);
    if (branches[b].emf != 0.0) bc.emfs.push_back({{bond}, branches[b].emf});
  }
  d.bonds.build_adjacency(d.count());

  // 4. Conditions: ground, the grounded sources, the current sources.
  bc.potentials.push_back({"ground", {element[0]}, 0.0});
  for (int k = 1; k < nodes; ++k)
    if (grounded_source[k] >= 0) {
      const SpiceSource& v = n.voltage_sources[grounded_source[k]];
      bc.potentials.push_back({v.name, {element[k]}, v.plus == k ? v.value : -v.value});
    }
  for (const SpiceSource& i : n.current_sources) {
    for (int end : {i.plus, i.minus})
      if (emf_of_node[end] >= 0)
        throw InputError("netlist: current source " + i.name + at_line(i.line) + " ends on node " + n.nodes[end] +
                         ", inside the series source " + n.voltage_sources[emf_of_node[end]].name);
    if (i.minus != 0) bc.currents.push_back({i.name, {element[i.minus]}, i.value});
    if (i.plus != 0) bc.currents.push_back({i.name, {element[i.plus]}, -i.value});
  }

  // Nodes with no path to a fixed potential: SPICE's singular matrix.
  const Components comp = connected_components(d.bonds, d.count());
  std::vector<char> anchored(comp.count, 0);
  for (const PotentialCondition& p : bc.potentials) anchored[comp.id[p.elements[0]]] = 1;
  std::string names;
  std::size_t floating = 0;
  for (int k = 0; k < nodes; ++k)
    if (element[k] >= 0 && !anchored[comp.id[element[k]]] && floating++ < 10) names += (floating > 1 ? ", " : "") + n.nodes[k];
  if (floating > 0)
    throw InputError("netlist: " + std::to_string(floating) + " node(s) have no path to ground or to a voltage source: " +
                     names + (floating > 10 ? ", ..." : ""));

  ElectricSettings s;
  s.solver = settings;
  s.floating = FloatingPolicy::error;
  const ElectricSolution sol = solve_electric(d, net, bc, s);

  // 5. Back to netlist terms.
  NetlistSolution out;
  out.report = sol.report;
  out.potential.resize(nodes);
  for (int k = 0; k < nodes; ++k)
    out.potential[k] = element[k] >= 0 ? sol.potential[element[k]] : 0.0;
  for (std::size_t s = 0; s < emf.size(); ++s)
    if (emf[s].internal >= 0) out.potential[emf[s].internal] = out.potential[emf[s].outer] + emf[s].rise;
  out.resistor_current.resize(n.resistors.size());
  for (std::size_t k = 0; k < n.resistors.size(); ++k) {
    const SpiceResistor& r = n.resistors[k];
    out.resistor_current[k] = (out.potential[r.a] - out.potential[r.b]) / r.ohms;
  }
  // Source currents from Kirchhoff's law at the node they feed.
  std::vector<double> leaving(nodes, 0.0);  // through resistors
  for (std::size_t k = 0; k < n.resistors.size(); ++k) {
    leaving[n.resistors[k].a] += out.resistor_current[k];
    leaving[n.resistors[k].b] -= out.resistor_current[k];
  }
  std::vector<double> injected(nodes, 0.0);  // by current sources
  for (const SpiceSource& i : n.current_sources) injected[i.minus] += i.value, injected[i.plus] -= i.value;
  out.source_current.resize(n.voltage_sources.size());
  for (std::size_t s = 0; s < n.voltage_sources.size(); ++s) {
    const SpiceSource& v = n.voltage_sources[s];
    if (emf[s].internal >= 0) {
      // The series current enters the internal node through the source.
      const double into_internal = leaving[emf[s].internal];
      out.source_current[s] = emf[s].internal == v.minus ? into_internal : -into_internal;
    } else {
      const int p = v.plus == 0 ? v.minus : v.plus;
      const double supplied = leaving[p] - injected[p];  // what the source pushes into node p
      out.source_current[s] = p == v.minus ? supplied : -supplied;
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace ohm

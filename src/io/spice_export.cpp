#include "io/spice_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "parallel/communicator.h"

namespace ohm {

namespace {

std::string node_name(index_t i) {
  std::string name = "e";  // (not "e" + to_string: GCC 12 warns falsely, -Wrestrict)
  return name += std::to_string(i);
}

std::string fixed(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

void describe(const Scene& s, const SpiceRegion* region, std::size_t floating, Netlist& n) {
  const Domain& d = *s.domain;
  const ElectricModel& e = *s.electric;
  n.title = "ohmdem " OHMDEM_VERSION " resistor network";
  auto& c = n.comments;
  c.push_back("domain: " + std::to_string(d.count()) + " elements, " + std::to_string(d.bond_count()) +
              " bonds, container " + fixed(d.container_bounds.min.x()) + " " + fixed(d.container_bounds.min.y()) +
              " " + fixed(d.container_bounds.min.z()) + " to " + fixed(d.container_bounds.max.x()) + " " +
              fixed(d.container_bounds.max.y()) + " " + fixed(d.container_bounds.max.z()) + " m");
  for (const Material& m : d.materials)
    c.push_back("material '" + m.name + "': resistivity " + fixed(m.resistivity) + " ohm m");
  c.push_back("surfaces: " + e.surfaces->describe());
  for (const PotentialCondition& p : e.conditions.potentials)
    c.push_back("potential '" + p.name + "': " + fixed(p.value) + " V on " + std::to_string(p.elements.size()) +
                " elements");
  for (const CurrentCondition& i : e.conditions.currents)
    c.push_back("current '" + i.name + "': " + fixed(i.value) + " A into " + std::to_string(i.elements.size()) +
                " elements, I/n each");
  for (const EmfCondition& m : e.conditions.emfs)
    c.push_back("emf: " + fixed(m.value) + " V on " + std::to_string(m.bonds.size()) + " bonds");
  if (floating > 0) c.push_back(std::to_string(floating) + " floating elements left out (no imposed potential)");
  if (region)
    c.push_back("region: " + std::to_string(region->elements.size()) + " elements (" + region->origin +
                "); vcut_e<j> pin the cut nodes to ohmdem's potentials");
  c.push_back("nodes: e<i> = element i (0-based), 0 = ground; r<b> = bond b from e<first> to e<second>;");
  c.push_back("vset<k>_e<i> / iset<k>_e<i>: condition k on element i; vemf<b> + m<b>: EMF of bond b");
  c.push_back("rc<k>_e<i> + node c<k>_e<i>: the contact of element i with face electrode k");
}

// The scene's electric solution, solved first if it has not been.
void solve_if_needed(Scene& s) {
  if (!s.electric) throw InputError("export_spice: the scene has no electric model (add electric = {...})");
  if (!s.electric->solution) s.solve_electric();
}

}  // namespace

SceneNetlist scene_netlist(Scene& s, const SpiceRegion* region) {
  solve_if_needed(s);
  if (s.electric->share)
    throw InputError("export_spice: the solution is a rank's share: gather it to the writer first");
  const Domain& d = *s.domain;
  const ElectricModel& e = *s.electric;
  const ElectricSolution& sol = *e.solution;
  const ElectricalNetwork& net = *e.network;
  const BondGraph& g = d.bonds;
  const std::size_t n = d.count();
  auto floating = [&](index_t i) { return std::isnan(sol.potential[i]); };

  std::vector<char> inside(n, region ? 0 : 1);
  if (region) {
    if (region->elements.empty()) throw InputError("export_spice: the region (" + region->origin + ") is empty");
    for (index_t i : region->elements) {
      if (i < 0 || static_cast<std::size_t>(i) >= n)
        throw InputError("export_spice: region element " + std::to_string(i) + " does not exist");
      inside[i] = 1;
    }
  }
  std::vector<char> kept(g.bond_count(), 0);
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    const index_t i = g.first[b], j = g.second[b];
    kept[b] = (inside[i] || inside[j]) && !floating(i) && !floating(j);
  }
  if (std::find(kept.begin(), kept.end(), 1) == kept.end())
    throw InputError("export_spice: no bond to export" +
                     std::string(region ? " in the region (" + region->origin + ")" : ""));

  SceneNetlist out;
  Netlist& net_out = out.netlist;
  describe(s, region, sol.floating_elements, net_out);
  out.node_element.push_back(-1);
  out.interior.push_back(0);
  std::vector<int> node_of(n, -1);
  auto node = [&](index_t i) {
    if (node_of[i] < 0) {
      node_of[i] = net_out.node(node_name(i));
      out.node_element.push_back(i);
      out.interior.push_back(inside[i]);
    }
    return node_of[i];
  };
  // Bonds, EMFs summed per bond as the solve does.
  std::vector<double> emf(g.bond_count(), 0.0);
  for (const EmfCondition& c : e.conditions.emfs)
    for (index_t b : c.bonds) emf[b] += c.value;
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    if (!kept[b]) continue;
    const int first = node(g.first[b]), second = node(g.second[b]);
    int from = first;
    if (emf[b] != 0.0) {
      from = net_out.node("m" + std::to_string(b));
      out.node_element.push_back(-1);
      out.interior.push_back(0);
      net_out.voltage_sources.push_back({"vemf" + std::to_string(b), from, first, emf[b], 0});
    }
    net_out.resistors.push_back({"r" + std::to_string(b), from, second, 1.0 / net.conductance[b], 0});
    out.resistor_bond.push_back(static_cast<index_t>(b));
  }
  // Imposed potentials: one source per element (the first condition naming it).
  std::vector<char> pinned(n, 0);
  for (std::size_t k = 0; k < e.conditions.potentials.size(); ++k) {
    const PotentialCondition& p = e.conditions.potentials[k];
    if (!p.held()) {
      // A face electrode: element -> rc<k>_e<i> (its contact) -> node c<k>_e<i> -> vset<k>_e<i> -> ground.
      for (std::size_t m = 0; m < p.elements.size(); ++m) {
        const index_t i = p.elements[m];
        if (node_of[i] < 0 || !inside[i]) continue;
        const int contact = net_out.node("c" + std::to_string(k) + "_" + node_name(i));
        out.node_element.push_back(-1);
        out.interior.push_back(0);
        net_out.resistors.push_back({"rc" + std::to_string(k) + "_" + node_name(i), node_of[i], contact,
                                     net.resistivity[i] / p.contact[m], 0});
        net_out.voltage_sources.push_back({"vset" + std::to_string(k) + "_" + node_name(i), contact, 0, p.value, 0});
      }
      continue;
    }
    for (index_t i : p.elements) {
      if (pinned[i] || node_of[i] < 0) continue;  // repeated, or outside the exported bonds
      pinned[i] = 1;
      net_out.voltage_sources.push_back({"vset" + std::to_string(k) + "_" + node_name(i), node_of[i], 0, p.value, 0});
    }
  }
  // Cut nodes: pinned to ohmdem's potentials.
  for (std::size_t i = 0; i < n; ++i)
    if (node_of[i] >= 0 && !inside[i] && !pinned[i])
      net_out.voltage_sources.push_back({"vcut_" + node_name(static_cast<index_t>(i)), node_of[i], 0, sol.potential[i], 0});
  // Imposed currents on the exported interior.
  for (std::size_t k = 0; k < e.conditions.currents.size(); ++k) {
    const CurrentCondition& c = e.conditions.currents[k];
    const double share = c.value / static_cast<double>(c.elements.size());
    for (index_t i : c.elements)
      if (node_of[i] >= 0 && inside[i] && !pinned[i])
        net_out.current_sources.push_back({"iset" + std::to_string(k) + "_" + node_name(i), 0, node_of[i], share, 0});
  }
  return out;
}

void write_spice_file(const Netlist& n, const std::string& path, const SpiceDeck& deck) {
  AtomicOutput output(path);
  {
    std::ofstream file(output.temporary(), std::ios::binary);
    if (!file) throw FileError("cannot write netlist '" + path + "'");
    file << format_spice(n, deck);
    file.close();
    if (!file) throw FileError("cannot write netlist '" + path + "' (disk full?)");
  }
  output.commit();
}

void export_scene_spice(Scene& s, const std::string& path, const SpiceRegion* region) {
  solve_if_needed(s);  // collective, before the gather
  const WholeElectricFields whole(s, GatherTo::first_rank);
  Communicator::world().on_first_rank([&] {
    const SceneNetlist n = scene_netlist(s, region);
    write_spice_file(n.netlist, path, SpiceDeck{std::filesystem::path(path).stem().string() + ".raw"});
  });
}

}  // namespace ohm

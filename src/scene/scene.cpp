#include "scene/scene.h"

#include "core/error.h"
#include "electric/contact_resistance.h"
#include "electric/joule_heating.h"

namespace ohm {

const ElectricSolution& Scene::solve_electric() {
  if (!electric) throw InputError("the scene has no electric model (add electric = {...} to ohm.scene)");
  ElectricModel& e = *electric;
  // Rebuilt at every solve (O(bonds), cheap next to the solve), so a
  // material changed by d:set_material since the last solve is seen.
  if (thermal) e.solved_temperature = temperature();
  const std::vector<double>* temperature = thermal ? &e.solved_temperature : nullptr;
  const std::vector<double>* start = e.solution ? &e.solution->potential : nullptr;  // read before reassigned
  if (!mechanics) {
    e.network = build_network(*domain, *e.surfaces, temperature);
    e.solution = ohm::solve_electric(*domain, *e.network, e.conditions, e.settings, start);
    return *e.solution;
  }
  // On the deformed body, without its broken bonds, through its contacts.
  mechanics->note_network_built(*domain);
  const Domain& geometry = conducting_geometry();
  e.network = build_network(geometry, *e.surfaces, temperature);
  cut_broken_bonds(*mechanics->loop, e.network->conductance);
  std::vector<TouchingPair> touching;
  if (e.contact_resistance)
    for (const BondedMechanics::Contact& c : mechanics->loop->touching()) touching.push_back({c.first, c.second, c.overlap});
  e.contacts = touching.size();
  if (touching.empty()) {
    e.solution = ohm::solve_electric(*domain, *e.network, e.conditions, e.settings, start);
    return *e.solution;
  }
  const ContactNetwork joined = with_contacts(geometry, *e.network, touching);
  e.solution = ohm::solve_electric(joined.domain, joined.network, e.conditions, e.settings, start);
  fold_contacts(joined, touching, *e.solution, domain->bond_count());
  return *e.solution;
}

bool Scene::electric_stale(bool geometry_checked) {
  if (!electric || !electric->solution) return true;
  if (mechanics && !geometry_checked && mechanics->network_changed()) return true;
  if (mechanics && electric->contact_resistance && mechanics->loop->touching_count() != electric->contacts) return true;
  if (!thermal || electric->solved_temperature.size() != domain->count()) return false;
  return resistivity_change(*domain, electric->solved_temperature, temperature()) > electric->resolve_tolerance;
}

std::vector<double> Scene::joule_power() {
  if (!electric) return {};
  if (!electric->solution) solve_electric();
  return ohm::joule_power(*domain, *electric->network, *electric->solution, thermal ? thermal->settings.eta : 1.0);
}

HeatConduction Scene::heat_conduction() const {
  return HeatConduction(*domain, thermal_network(), thermal->conditions);
}

ThermalNetwork Scene::thermal_network() const {
  if (!thermal) throw InputError("the scene has no thermal model (add thermal = {...} to ohm.scene)");
  if (!mechanics) return build_thermal_network(*domain, *thermal->surfaces);
  ThermalNetwork net = build_thermal_network(conducting_geometry(), *thermal->surfaces);
  cut_broken_bonds(*mechanics->loop, net.conductance);
  return net;
}

const Domain& Scene::conducting_geometry() const {
  return mechanics && mechanics->network_geometry ? *mechanics->network_geometry : *domain;
}

std::vector<double>& Scene::temperature() {
  if (!thermal) throw InputError("the scene has no thermal model (add thermal = {...} to ohm.scene)");
  std::vector<double>& T = thermal->temperature;
  if (T.size() != domain->count()) {
    T.assign(domain->count(), thermal->settings.initial);
    for (const TemperatureCondition& c : thermal->conditions.fixed)
      for (index_t i : c.elements)
        if (i >= 0 && static_cast<std::size_t>(i) < T.size()) T[i] = c.value;
  }
  return T;
}

}  // namespace ohm

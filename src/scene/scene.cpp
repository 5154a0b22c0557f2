#include "scene/scene.h"

#include "core/error.h"
#include "electric/joule_heating.h"

namespace ohm {

const ElectricSolution& Scene::solve_electric() {
  if (!electric) throw InputError("the scene has no electric model (add electric = {...} to ohm.scene)");
  ElectricModel& e = *electric;
  // Rebuilt at every solve (O(bonds), cheap next to the solve), so a
  // material changed by d:set_material since the last solve is seen.
  if (thermal) e.solved_temperature = temperature();
  e.network = build_network(*domain, *e.surfaces, thermal ? &e.solved_temperature : nullptr);
  const std::vector<double>* warm = e.solution ? &e.solution->potential : nullptr;
  e.solution = ohm::solve_electric(*domain, *e.network, e.conditions, e.settings, warm);
  return *e.solution;
}

bool Scene::electric_stale() {
  if (!electric || !electric->solution) return true;
  if (!thermal || electric->solved_temperature.size() != domain->count()) return false;
  return resistivity_change(*domain, electric->solved_temperature, temperature()) > electric->resolve_tolerance;
}

std::vector<double> Scene::joule_power() {
  if (!electric) return {};
  if (!electric->solution) solve_electric();
  return ohm::joule_power(*domain, *electric->network, *electric->solution, thermal ? thermal->settings.eta : 1.0);
}

HeatConduction Scene::heat_conduction() const {
  if (!thermal) throw InputError("the scene has no thermal model (add thermal = {...} to ohm.scene)");
  return HeatConduction(*domain, build_thermal_network(*domain, *thermal->surfaces), thermal->conditions);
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

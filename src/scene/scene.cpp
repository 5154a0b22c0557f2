#include "scene/scene.h"

#include "core/error.h"

namespace ohm {

const ElectricSolution& Scene::solve_electric() {
  if (!electric) throw InputError("the scene has no electric model (add electric = {...} to ohm.scene)");
  ElectricModel& e = *electric;
  // Rebuilt at every solve (O(bonds), cheap next to the solve), so a
  // material changed by d:set_material since the last solve is seen.
  e.network = build_network(*domain, *e.surfaces);
  const std::vector<double>* warm = e.solution ? &e.solution->potential : nullptr;
  e.solution = ohm::solve_electric(*domain, *e.network, e.conditions, e.settings, warm);
  return *e.solution;
}

}  // namespace ohm

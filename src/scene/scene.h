#pragma once
// A scene: a domain and the physics a script turned on (DESIGN 2.2: a key
// present = that model on, absent = not modelled). Each model keeps its
// settings, its conditions and its last solution.
#include <memory>
#include <optional>

#include "core/domain.h"
#include "electric/boundary_conditions.h"
#include "electric/electric_solve.h"
#include "electric/network.h"
#include "electric/transmission_surface.h"

namespace ohm {

struct ElectricModel {
  ElectricSettings settings;
  std::shared_ptr<const SurfaceModel> surfaces;
  ElectricalConditions conditions;
  std::optional<ElectricalNetwork> network;  // of the last solve
  std::optional<ElectricSolution> solution;  // the last one
};

struct Scene {
  std::shared_ptr<Domain> domain;
  std::optional<ElectricModel> electric;

  // Builds the network from the domain as it is now and solves, warm-started
  // from the last potentials. Throws InputError if the scene has no electric model.
  const ElectricSolution& solve_electric();
};

}  // namespace ohm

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
#include "scene/mechanics_model.h"
#include "thermal/heat_conduction.h"

namespace ohm {

struct ElectricModel {
  ElectricSettings settings;
  std::shared_ptr<const SurfaceModel> surfaces;
  ElectricalConditions conditions;
  std::optional<ElectricalNetwork> network;  // of the last solve
  std::optional<ElectricSolution> solution;  // the last one
  // With temperature-dependent resistivity: the temperatures the last
  // network was built at, and the largest relative change of an element's
  // resistivity since then that the time loop lets pass before solving again.
  std::vector<double> solved_temperature;
  double resolve_tolerance = 1e-3;
  // With mechanics and its contacts: touching pieces conduct through
  // Holm's constriction resistance (electric/contact_resistance.h); the
  // number of such contacts in the last solve.
  bool contact_resistance = false;
  std::size_t contacts = 0;
};

struct ThermalSettings {
  double initial = 293.15;  // K
  double eta = 1.0;         // share of the Joule power that heats
  Stepping stepping = Stepping::explicit_euler;
  SolverSettings solver;    // implicit steps and the steady state
};

struct ThermalModel {
  ThermalSettings settings;
  std::shared_ptr<const SurfaceModel> surfaces;
  ThermalConditions conditions;
  std::vector<double> temperature;  // K per element; empty until first used
  double heat_in = 0.0;             // J that sources put into free elements since time 0
};

struct Scene {
  // With mechanics, the scene's own copy of the domain at rest (the loop
  // holds the deformed state; scene/mechanics_model.h).
  std::shared_ptr<Domain> domain;
  std::optional<ElectricModel> electric;
  std::optional<ThermalModel> thermal;
  std::optional<MechanicsModel> mechanics;
  double time = 0.0;  // s, advanced by the time loop

  // Builds the network from the domain as it is now (at the current
  // temperatures, if the scene is thermal) and solves, warm-started from the
  // last potentials. Throws InputError if the scene has no electric model.
  const ElectricSolution& solve_electric();
  // True if the electrical network has changed enough since its last solve
  // to be solved again: resistivities moved with the temperature, bonds
  // broke, or bond lengths moved (mechanics).
  // geometry_checked: the caller has just handled MechanicsModel::
  // network_changed() (the time loop), so only contacts and temperatures
  // are looked at.
  bool electric_stale(bool geometry_checked = false);

  // The heat sources of the scene as it is: the Joule power of the last
  // electrical solution (solving first if there is none), or none.
  std::vector<double> joule_power();
  // The temperatures, set to the initial value and the imposed ones on first use.
  std::vector<double>& temperature();
  // Throws InputError if the scene has no thermal model.
  HeatConduction heat_conduction() const;
  ThermalNetwork thermal_network() const;

  // The domain the networks are built on: the domain itself, or with
  // mechanics the geometry of its last network (MechanicsModel::
  // network_geometry), whose broken bonds the networks then cut.
  const Domain& conducting_geometry() const;
};

}  // namespace ohm

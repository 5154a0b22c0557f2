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
#include "parallel/distributed_domain.h"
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
  // Under mpirun (scenes without mechanics): this rank's share of the domain
  // (parallel/subdomain.h) that `network` and `solution` were built and
  // solved on, so their per-element and per-bond fields are the share's
  // (elements in share.element, bonds in share.bond); WholeElectricFields
  // makes them whole for an output. Null: they are the whole domain's.
  std::shared_ptr<Subdomain> share;
  // The solver's set-up kept from one solve to the next on one rank
  // (SolverKept, electric/solvers.h: ssor-cg's split, made again in place
  // while the bonds that conduct stay the same). Shared by copies of the
  // model, which is safe: a solve reuses it only where it matches.
  std::shared_ptr<SolverKept> kept = std::make_shared<SolverKept>();
  // The settings of a solve on one rank: settings, with the kept set-up.
  ElectricSettings kept_settings() const {
    ElectricSettings s = settings;
    s.solver.kept = kept.get();
    return s;
  }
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
  // holds the deformed state; scene/mechanics_model.h). Null on the ranks
  // other than 0 while the scene works on the shares of `held`.
  std::shared_ptr<Domain> domain;
  // Under mpirun, a scene without mechanics or Laguerre surfaces made on a
  // domain held as shares (parallel/distributed_domain.h): that domain,
  // whose shares the networks are built on (rank 0 alone holds it whole).
  // Null otherwise.
  std::shared_ptr<DistributedDomain> held;
  std::optional<ElectricModel> electric;
  std::optional<ThermalModel> thermal;
  std::optional<MechanicsModel> mechanics;
  double time = 0.0;  // s, advanced by the time loop
  // Under mpirun, for a scene without mechanics whose domain is whole on
  // every rank (a checkpoint restarted, a Laguerre copy): this rank's share
  // of it (parallel/subdomain.h), on which the networks are built and the
  // models solved; cut on first use by rank_share(). A scene on `held`
  // uses held's share instead.
  std::shared_ptr<Subdomain> share;

  // The ranks the scene's models solve on (one rank: self).
  const Communicator& ranks() const;
  // True if the scene works on the shares of `held` (the same on every rank).
  bool on_held_shares() const { return held && held->share(); }
  // The whole domain's counts and materials, on every rank.
  std::size_t element_count() const;
  std::size_t bond_count() const;
  const std::vector<Material>& materials() const;
  // What `ask` finds on the whole domain, on every rank (collective): see
  // DistributedDomain::answer.
  template <class T>
  std::vector<T> answer(const char* what, std::uint64_t question,
                        const std::function<std::vector<T>(const Domain&)>& ask) const {
    return on_held_shares() ? held->answer(what, question, ask) : ask(*domain);
  }
  // This rank's share (cut on first use and kept: without mechanics the
  // elements and bonds do not change; its materials are copied again at
  // every call, so a d:set_material since is seen), or null on one rank and
  // with mechanics, whose networks are the whole domain's on every rank.
  std::shared_ptr<Subdomain> rank_share();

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
  // electrical solution (solving first if there is none), or none; per
  // element of the whole domain, or of `share` (a rank_share()).
  std::vector<double> joule_power(const Subdomain* share = nullptr);
  // The temperatures, set to the initial value and the imposed ones on first use.
  std::vector<double>& temperature();
  // The thermal network on the whole domain (with mechanics, on the deformed
  // body without its broken bonds). Throws InputError if the scene has no
  // thermal model.
  ThermalNetwork thermal_network() const;
  // Heat conduction on that network, on this process alone (runs and
  // sim:steady use scene/scene_heat.h, which works on a rank's share).
  HeatConduction heat_conduction() const;

  // The last solution's potential at element i and current in bond b of
  // the whole domain, on every rank (under mpirun each rank calls it: the
  // rank that holds the value sends it). Throws InputError if nothing is
  // solved yet or the index does not exist.
  double potential_at(index_t i) const;
  double bond_current(index_t b) const;

  // The domain the networks are built on: the domain itself, or with
  // mechanics the geometry of its last network (MechanicsModel::
  // network_geometry), whose broken bonds the networks then cut.
  const Domain& conducting_geometry() const;
};

// While it lives, the electric model's network and solution are the whole
// domain's, gathered from the ranks' shares (collective: every rank makes one
// at the same point), until it ends and puts the share's fields back. With
// GatherTo::first_rank only rank 0 holds the whole fields (O(N + M) values)
// and the other ranks' model has none meanwhile: for a file rank 0 writes
// (state files, time series, checkpoints); SPICE decks, built on every
// rank, gather to all. On one rank, or for a model solved on the whole
// domain, it does nothing.
class WholeElectricFields {
 public:
  WholeElectricFields(Scene& s, GatherTo to);
  ~WholeElectricFields();
  WholeElectricFields(const WholeElectricFields&) = delete;
  WholeElectricFields& operator=(const WholeElectricFields&) = delete;

 private:
  ElectricModel* model_ = nullptr;  // null: nothing to put back
  std::shared_ptr<Subdomain> share_;
  std::optional<ElectricalNetwork> network_;
  std::optional<ElectricSolution> solution_;
};

}  // namespace ohm

#pragma once
// Heat conduction of a scene as its runs (scene/time_loop.h) and
// sim:steady use it (DESIGN 1.5): on the whole domain, or under mpirun (a
// scene without mechanics) on this rank's share of it (Scene::rank_share),
// where each rank steps its own elements' temperatures and its ghosts'
// arrive from their owners. The scene's temperatures (Scene::temperature,
// whole on every rank) are then made current only when something reads
// them: publish(). With "cg" every figure is the one-rank one, bit for bit.
#include <memory>
#include <optional>
#include <vector>

#include "scene/scene.h"
#include "thermal/heat_conduction.h"

namespace ohm {

class SceneHeat {
 public:
  // The scene's thermal network as it is now, its conditions imposed on its
  // temperatures. Throws InputError if the scene has no thermal model.
  explicit SceneHeat(Scene& s);
  SceneHeat(const SceneHeat&) = delete;
  SceneHeat& operator=(const SceneHeat&) = delete;

  double explicit_step_limit() const { return heat_->explicit_step_limit(); }
  // The sources from the scene as it is now: its Joule power (solving the
  // electrical problem first if it has no solution) and the imposed fluxes.
  void update_sources();
  // W into the free elements from the last sources (the scene's heat_in
  // grows by it times each step).
  double source_power() const { return source_power_; }
  // Whether the sources are up to date (not their size: a rank's share may
  // hold no element, and every rank must decide alike).
  bool has_sources() const { return sources_ready_; }
  void forget_sources() { sources_ready_ = false; }
  // One step of dt, explicit or implicit as the scene's thermal settings
  // say; publish: the scene's temperatures made current afterwards.
  void step(double dt, bool publish);
  // The steady state (sources updated first); the scene's temperatures are current afterwards.
  SolveReport steady();
  double stored_heat() const;  // J, sum C_i T_i of the temperatures as they are
  double capacity() const;     // J/K, sum C_i
  // The scene's temperatures made whole and current on every rank
  // (collective under mpirun; O(N) values received per rank).
  void publish();

 private:
  Scene& scene_;
  std::shared_ptr<Subdomain> share_;  // null: the whole domain
  std::optional<HeatConduction> heat_;
  std::vector<double> local_;         // on a share: its temperatures
  std::vector<double> sources_;       // W per element (of the share)
  bool sources_ready_ = false;
  double source_power_ = 0.0;
  bool stale_ = false;                // the scene's temperatures lag behind
  std::vector<double>& working();     // the temperatures stepped
  const std::vector<double>& working() const;
};

}  // namespace ohm

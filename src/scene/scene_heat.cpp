#include "scene/scene_heat.h"

#include "core/error.h"

namespace ohm {

SceneHeat::SceneHeat(Scene& s) : scene_(s) {
  if (!s.thermal) throw InputError("the scene has no thermal model (add thermal = {...} to ohm.scene)");
  share_ = s.rank_share();
  std::vector<double>& T = s.temperature();
  if (share_) {
    heat_.emplace(*share_, build_thermal_network(share_->domain, *s.thermal->surfaces), s.thermal->conditions,
                  s.ranks());
    local_ = share_element_field(*share_, T);
  } else {
    heat_.emplace(*s.domain, s.thermal_network(), s.thermal->conditions);
  }
  heat_->impose(working());
  stale_ = share_ != nullptr;
  publish();  // the imposed temperatures in the scene's, before anything reads them
}

std::vector<double>& SceneHeat::working() { return share_ ? local_ : scene_.temperature(); }
const std::vector<double>& SceneHeat::working() const { return share_ ? local_ : scene_.thermal->temperature; }

void SceneHeat::update_sources() {
  sources_ = heat_->sources(scene_.electric ? scene_.joule_power(share_.get()) : std::vector<double>{});
  // Summed in reduction blocks, the one-rank bits on any rank count, each
  // rank over its own elements (no whole-domain field).
  std::vector<double> into_free(sources_.size());
  for (std::size_t i = 0; i < into_free.size(); ++i) into_free[i] = heat_->free()[i] ? sources_[i] : 0.0;
  source_power_ = heat_->total(into_free);
  sources_ready_ = true;
}

void SceneHeat::step(double dt, bool publish_after) {
  const ThermalSettings& settings = scene_.thermal->settings;
  std::vector<double>& T = working();
  if (settings.stepping == Stepping::explicit_euler) {
    // On a share the step exchanges the ghosts' new temperatures; on the
    // whole domain over several ranks (mechanics) it gathers them all.
    heat_->step_explicit(T, sources_, dt, share_ ? scene_.ranks() : settings.solver.ranks(), true);
  } else {
    heat_->step_implicit(T, sources_, dt, settings.solver);
  }
  if (share_) stale_ = true;
  if (publish_after) publish();
}

SolveReport SceneHeat::steady() {
  update_sources();
  const SolveReport r = heat_->steady(working(), sources_, scene_.thermal->settings.solver);
  if (share_) stale_ = true;
  publish();
  return r;
}

double SceneHeat::stored_heat() const { return heat_->stored_heat(working()); }

double SceneHeat::capacity() const { return heat_->stored_heat(std::vector<double>(working().size(), 1.0)); }

void SceneHeat::publish() {
  if (!stale_) return;
  scene_.temperature() = whole_element_field(*share_, local_, scene_.ranks());
  stale_ = false;
}

}  // namespace ohm

#include "scene/run_record.h"

#include <limits>

#include "scene/scene.h"

namespace ohm {

void RunRecord::sample(const Scene& s) {
  constexpr double none = std::numeric_limits<double>::quiet_NaN();
  time.push_back(s.time);
  broken_bonds.push_back(s.mechanics ? static_cast<double>(s.mechanics->loop->broken_count()) : 0.0);
  if (s.electric) {
    const auto& potentials = s.electric->conditions.potentials;
    if (electrode_names.empty())
      for (const PotentialCondition& p : potentials) electrode_names.push_back(p.name);
    electrode_current.resize(electrode_names.size());
    const ElectricSolution* r = s.electric->solution ? &*s.electric->solution : nullptr;
    resistance.push_back(r ? r->resistance : none);
    for (std::size_t k = 0; k < electrode_names.size(); ++k)
      electrode_current[k].push_back(r && k < r->electrode_current.size() ? r->electrode_current[k] : none);
  }
  if (s.mechanics) {
    const auto& sensors = s.mechanics->sensors;
    if (sensor_names.empty())
      for (const Sensor& sensor : sensors) sensor_names.push_back(sensor.name);
    reaction.resize(sensor_names.size());
    displacement.resize(sensor_names.size());
    for (std::size_t k = 0; k < sensor_names.size(); ++k) {
      const SensorReading r = s.mechanics->read(sensors[k]);
      for (int c = 0; c < 3; ++c) {
        reaction[k].push_back(r.reaction[c]);
        displacement[k].push_back(r.displacement[c]);
      }
    }
  }
}

}  // namespace ohm

#pragma once
// What a run with mechanics records as it goes, a row per sample: the time,
// the broken bonds, the resistance and electrode currents of the last
// electrical solution, and each sensor's reaction and mean displacement
// (scene/mechanics_model.h). The time series writes it under /series
// (io/state_file.h); sim:run returns it to Lua.
#include <string>
#include <vector>

namespace ohm {

struct Scene;

struct RunRecord {
  std::vector<double> time;          // s
  std::vector<double> broken_bonds;  // count
  std::vector<double> resistance;    // ohm (NaN when undefined, +inf for an open circuit); electric only
  std::vector<std::string> electrode_names;
  std::vector<std::vector<double>> electrode_current;  // per electrode, A per row
  std::vector<std::string> sensor_names;
  std::vector<std::vector<double>> reaction, displacement;  // per sensor, x y z per row

  std::size_t rows() const { return time.size(); }
  // Appends the scene as it is now (solving nothing: the electrical columns
  // are those of the last solution, NaN before the first).
  void sample(const Scene& s);
};

}  // namespace ohm

#pragma once
// State files: the HDF5 layout of DESIGN 2.3 (0-based indices, SI units)
// with an XDMF file beside it (same name, extension .xmf).
//
//   /elements/position float64 [N,3]   /elements/radius float64 [N]
//   /elements/material int32 [N]       /elements/neighbors int32 [N]
//   /bonds/pairs int64 [M,2]           /bonds/length float64 [M]
//   /materials/<k>  attributes name, density, young, poisson, resistivity,
//                   specific_heat, conductivity (NaN = not set)
//   /packing   attributes: the generation figures of a packed domain
//              (packing_quality.h), their names in order in `figures`
//   / attributes: format = "ohmdem-state", format_version, ohmdem_version,
//     time, bond_tolerance, container_min[3], container_max[3], container_volume
//
// Both files are written to temporaries and renamed into place, so a failed
// save never replaces a good file.
#include <functional>
#include <memory>
#include <string>

#include "core/domain.h"

namespace ohm {

inline constexpr const char* state_format = "ohmdem-state";
inline constexpr double state_format_version = 1;

// Collective under mpirun: rank 0 writes for all.
void save_domain(const Domain& d, const std::string& path);
// A domain held as shares is whole on rank 0, which writes it.
class DistributedDomain;
void save_domain(const DistributedDomain& d, const std::string& path);

// A scene adds what its models computed: /elements/surface,
// /elements/volume_fraction, /elements/potential, /bonds/surface,
// /bonds/conductance, /bonds/current, /bonds/voltage (u_first - u_second), /electrodes/<name>/elements with
// attributes potential and current, and the root attribute resistance.
struct Scene;
struct RunRecord;
// Collective under mpirun (the electric fields are gathered to rank 0 from
// the ranks' shares: scene/scene.h, WholeElectricFields); rank 0 writes.
void save_scene(Scene& s, const std::string& path);
// The same, with `more` adding its own groups before the file is committed
// (io/checkpoint.h). Called on rank 0 only: the caller chooses the rank.
namespace h5 { class File; }
void write_scene_file(const Scene& s, const std::string& path, const std::function<void(h5::File&)>& more);
// Throws FileError naming the file and what is wrong with it (not HDF5, not
// an ohmdem state, missing or inconsistent data, failed checksum).
Domain load_domain(const std::string& path);

// A run's time series: the state of the scene when the writer opens (as
// save_scene writes it), then one group /steps/<k> per write_step with the
// attribute time and the fields that change: /steps/<k>/temperature,
// /steps/<k>/potential and /steps/<k>/current when modelled, and with
// mechanics /steps/<k>/displacement [N,3] (from the rest state, which
// /elements/position holds) and /steps/<k>/intact [M] (1, or 0 once broken). The XDMF file
// beside it is a temporal collection over the steps, which ParaView plays.
// Both files appear when finish() is called; until then (or if the run
// fails) a file already at that path is untouched. On several ranks, rank 0
// writes (every rank holds the whole state) and a write that fails there
// fails on every rank.
class TimeSeriesWriter {
 public:
  TimeSeriesWriter(const Scene& s, const std::string& path);
  ~TimeSeriesWriter();
  TimeSeriesWriter(const TimeSeriesWriter&) = delete;
  TimeSeriesWriter& operator=(const TimeSeriesWriter&) = delete;
  void write_step(Scene& s);  // collective, as save_scene
  std::size_t steps() const;
  // `record` (scene/run_record.h; may have no rows) goes under /series:
  //   /series/time [K], /series/broken_bonds [K], /series/resistance [K],
  //   /series/electrodes/<name>/current [K],
  //   /series/sensors/<name>/reaction [K,3], /series/sensors/<name>/displacement [K,3]
  void finish(const RunRecord& record);

 private:
  void write_step_here(const Scene& s);
  void finish_here(const RunRecord& record);
  struct Impl;
  std::unique_ptr<Impl> impl_;  // rank 0 only
  std::size_t steps_ = 0;
};

// "dir/name.h5" -> "dir/name.xmf"
std::string xdmf_path_for(const std::string& h5_path);

}  // namespace ohm

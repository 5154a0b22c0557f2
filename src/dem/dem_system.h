#pragma once
// The DEM loop: spheres under contact forces between themselves and against
// the walls of a container shape, integrated with velocity Verlet.
//
//   step():  half_kick -> drift -> refresh_neighbors -> sum_forces -> half_kick
//
// Elements are a structure of arrays; forces are summed per element over its
// Verlet list (no atomics, fixed order), so a run is bit-for-bit the same for
// any number of OpenMP threads.
#include <vector>

#include "core/block_sums.h"
#include "core/bond_graph.h"
#include "core/vec3.h"
#include "dem/contact_law.h"
#include "dem/neighbor_list.h"
#include "geometry/shape.h"

namespace ohm {

struct DemParameters {
  LinearContact contact;        // sphere-sphere
  LinearContact wall;           // sphere-container
  double global_damping = 0.0;  // viscous drag on velocities, 1/s: F = -gamma m v
  double time_step = 0.0;       // s
  double skin = 0.0;            // Verlet skin, m
};

// Contact figures of the last force computation.
struct ContactStatistics {
  std::size_t contacts = 0;       // overlapping pairs
  double mean_overlap = 0.0;      // mean of overlap / mean radius of the pair
  double kinetic_energy = 0.0;    // J (or reduced)
};

class DemSystem {
 public:
  // The container's signed distance is taken in units of `length_unit`
  // metres, so that the loop can run in reduced units.
  DemSystem(const Shape* container, double length_unit);

  std::vector<double> x, y, z, vx, vy, vz, fx, fy, fz, radius, mass;

  void set_parameters(const DemParameters& p) { parameters_ = p; }
  const DemParameters& parameters() const { return parameters_; }
  std::size_t count() const { return x.size(); }

  // Largest step for which velocity Verlet stays stable on the stiffest,
  // lightest contact: dt_c = 2 sqrt(m_min / k_max) (undamped oscillator),
  // times a safety factor.
  double stable_time_step(double safety = 0.1) const;

  void step();
  // Forces only (after positions or radii change outside step()).
  void compute_forces();
  const ContactStatistics& statistics() const { return stats_; }
  // The contact sums take four pairs at a time in 256-bit vectors where the
  // CPU has AVX2, the same bits as pair by pair (false: pair by pair, which
  // the tests compare them with).
  void use_wide_lanes(bool wide);

 private:
  void half_kick();
  void drift();
  void refresh_neighbors();
  void sum_forces();  // on the current lists (compute_forces refreshes them first)
  Vec3 wall_normal(const Vec3& p) const;  // outward unit gradient of the distance
  double wall_distance(const Vec3& p) const;

  const Shape* container_;
  double length_unit_;
  DemParameters parameters_;
  NeighborList neighbors_;
  ContactStatistics stats_;
  BlockSums sums_;
  std::vector<double> overlap_sum_;
  std::vector<index_t> contact_count_;
  std::vector<char> near_wall_;  // may touch the wall before the next list build
  bool wide_lanes_;
};

}  // namespace ohm

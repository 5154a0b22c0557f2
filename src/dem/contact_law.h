#pragma once
// Normal contact between two spheres, or a sphere and a wall: a linear
// spring with a viscous dashpot (Cundall & Strack 1979), repulsive only.
//   F = k delta + c delta_dot   (delta = overlap, delta_dot = approach speed),
// clipped at zero so that a separating contact never pulls. Frictionless:
// compaction of frictionless spheres jams at random close packing.
#include <algorithm>
#include <cmath>

namespace ohm {

struct LinearContact {
  double stiffness = 1.0;  // k, N/m (or reduced units)
  double damping = 0.0;    // c, N s/m

  // (dem_system.cpp's contact sums make it in vectors too, four pairs at a
  // time; a test holds them to the same bits.)
  double normal_force(double overlap, double approach_speed) const {
    return std::max(0.0, stiffness * overlap + damping * approach_speed);
  }
  // Damping for a coefficient of restitution e between bodies of reduced
  // mass m: c = 2 zeta sqrt(k m), zeta = -ln e / sqrt(pi^2 + ln^2 e).
  static double damping_for_restitution(double e, double stiffness, double reduced_mass) {
    const double l = std::log(e);
    return 2.0 * (-l / std::sqrt(M_PI * M_PI + l * l)) * std::sqrt(stiffness * reduced_mass);
  }
};

}  // namespace ohm

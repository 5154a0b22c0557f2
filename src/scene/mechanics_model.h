#pragma once
// The mechanics of a scene: the bonded DEM loop of its domain
// (dem/bonded_mechanics.h), the loads a script puts on element sets, the
// sensors that read them, and what ties the loop to the other models:
//   - the domain stays the rest state; the loop holds the deformed one;
//   - the electrical and thermal networks are built on the deformed
//     positions (bond lengths l_ij), and a broken bond has conductance 0 in
//     both: it conducts nothing and joins nothing (the electric solve then
//     finds the fragments and open circuits from the graph);
//   - thermal expansion: bond b's beam rests at L0 (1 + eps_b), with
//       eps_b = (alpha_i r_i (theta_i - theta_0) + alpha_j r_j (theta_j - theta_0)) / (r_i + r_j),
//     the two half-bonds' free strains in series (the bond is split at the
//     contact plane, l_i = l r_i / (r_i + r_j), as in the networks), theta_0
//     the thermal model's initial temperature (the rest state's).
#include <memory>
#include <string>
#include <vector>

#include "core/domain.h"
#include "core/element_set.h"
#include "core/vec3.h"
#include "dem/bonded_mechanics.h"

namespace ohm {

struct MechanicalLoad {
  enum class Kind { fixed, velocity, force };
  std::string name;
  std::vector<index_t> elements;
  Kind kind = Kind::fixed;
  Vec3 value = Vec3::Zero();  // velocity: m/s of each element; force: N in all, shared equally
};

// A named element set whose reaction and displacement are recorded.
struct Sensor {
  std::string name;
  std::vector<index_t> elements;
};

struct MechanicsSettings {
  BeamModel beams;
  double damping = 0.0;  // 1/s, drag on free elements (BondedMechanics::set_damping)
  // The electrical network is built again when a bond's length has moved
  // by more than this share since the last solve (its resistance follows
  // l_ij), or when bonds have broken.
  double length_tolerance = 1e-3;
  // Contacts between fragments (BondedMechanics::enable_contacts).
  bool contacts = false;
};

// What the loop says of a set: the force the set receives from outside the
// bond network (supports, applied loads), -sum over the set of the loads
// its bonds and contacts put on its elements (so a bar pulled at one end
// reads +F there), and
// the mean displacement of its elements from the rest state.
struct SensorReading {
  Vec3 reaction = Vec3::Zero();     // N
  Vec3 displacement = Vec3::Zero(); // m
};

struct MechanicsModel {
  MechanicsSettings settings;
  std::shared_ptr<BondedMechanics> loop;  // made with the scene, from its domain at rest
  std::vector<MechanicalLoad> loads;
  std::vector<Sensor> sensors;
  // What the last electrical and thermal networks were built on: the rest
  // domain at the loop's positions of then, with their bond lengths (null
  // until the first: the networks are then the rest state's), and how many
  // bonds were broken. Both networks are built on it, so a restarted run
  // builds the same networks as the run it continues.
  std::shared_ptr<const Domain> network_geometry;
  std::size_t solved_broken = 0;
  // With thermal: the mechanical steps (and their seconds) since the last
  // conduction step (scene/time_loop.h).
  struct Pending {
    std::size_t steps = 0;
    double time = 0.0;
  } conduction_pending;

  MechanicsModel(const Domain& rest, const MechanicsSettings& s);
  // Adds the load and applies it to the loop; a load of the same name
  // replaces the earlier one (a grip that stops, a force that changes).
  // Throws InputError for an element outside the domain, or one that
  // another load already drives (or pushes, for a fixed or velocity load).
  void add(MechanicalLoad load);
  SensorReading read(const Sensor& s) const;
  // True if the bonds broke, or a bond's length moved by more than the
  // tolerance, since the last electrical network (or none was built).
  bool network_changed() const;
  // Makes the networks' geometry `rest` at the loop's present positions.
  void note_network_built(const Domain& rest);
  // The beams' rest lengths from the temperatures (see above); a no-op
  // when no material expands.
  void expand(const Domain& rest, const std::vector<double>& temperature, double initial_temperature);

 private:
  std::vector<double> thermal_strain_;  // expand()'s buffer, one per bond
  void check(const MechanicalLoad& load) const;
  void apply(const MechanicalLoad& load, double sign);  // sign -1 takes a force off
  void remove(const MechanicalLoad& load);
};

// Zeroes the conductances of the bonds the loop has broken.
void cut_broken_bonds(const BondedMechanics& loop, std::vector<double>& conductance);

}  // namespace ohm

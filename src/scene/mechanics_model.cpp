#include "scene/mechanics_model.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/parallel_for.h"

namespace ohm {

MechanicsModel::MechanicsModel(const Domain& rest, const MechanicsSettings& s)
    : settings(s), loop(std::make_shared<BondedMechanics>(rest, s.beams)) {
  loop->set_damping(s.damping);
  if (s.contacts) loop->enable_contacts();
  if (!(s.length_tolerance > 0) || !std::isfinite(s.length_tolerance))
    throw InputError("mechanics: length_tolerance must be positive and finite, got " +
                     std::to_string(s.length_tolerance));
}

void MechanicsModel::add(MechanicalLoad load) {
  auto earlier = std::find_if(loads.begin(), loads.end(), [&](const MechanicalLoad& l) { return l.name == load.name; });
  if (earlier != loads.end()) remove(*earlier);
  try {
    check(load);
  } catch (const InputError&) {
    if (earlier != loads.end()) apply(*earlier, +1.0);  // as it was
    throw;
  }
  if (earlier != loads.end()) loads.erase(earlier);
  apply(load, +1.0);
  loads.push_back(std::move(load));
}

void MechanicsModel::check(const MechanicalLoad& load) const {
  const std::size_t n = loop->count();
  for (index_t i : load.elements)
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw InputError("mechanics: load '" + load.name + "': element " + std::to_string(i) + " is not in the domain");
  // A driven element's velocity is imposed: a second drive or a force on it
  // would contradict it (or do nothing). Forces add up.
  const bool drives = load.kind != MechanicalLoad::Kind::force;
  for (index_t i : load.elements) {
    const bool forced = loop->applied_fx[i] != 0 || loop->applied_fy[i] != 0 || loop->applied_fz[i] != 0;
    if (loop->driven(i) || (drives && forced))
      throw InputError("mechanics: load '" + load.name + "': element " + std::to_string(i) + " already has " +
                       (loop->driven(i) ? "an imposed velocity (fixed or driven)" : "a force") +
                       " from an earlier load; a fixed or velocity-driven element takes no other load");
  }
}

void MechanicsModel::remove(const MechanicalLoad& load) {
  if (load.kind == MechanicalLoad::Kind::force) apply(load, -1.0);
  else loop->release({load.elements, load.name});
}

void MechanicsModel::apply(const MechanicalLoad& load, double sign) {
  switch (load.kind) {
    case MechanicalLoad::Kind::fixed:
      loop->fix({load.elements, load.name});
      break;
    case MechanicalLoad::Kind::velocity:
      loop->drive({load.elements, load.name}, load.value);
      break;
    case MechanicalLoad::Kind::force: {
      const Vec3 share = sign * load.value / static_cast<double>(load.elements.size());
      for (index_t i : load.elements) {
        loop->applied_fx[i] += share.x();
        loop->applied_fy[i] += share.y();
        loop->applied_fz[i] += share.z();
      }
      loop->compute_forces();
      break;
    }
  }
}

SensorReading MechanicsModel::read(const Sensor& s) const {
  SensorReading r;
  for (index_t i : s.elements) {
    r.reaction -= loop->internal_force_on(i);
    r.displacement += loop->displacement(i);
  }
  if (!s.elements.empty()) r.displacement /= static_cast<double>(s.elements.size());
  return r;
}

bool MechanicsModel::network_changed() const {
  if (!network_geometry || loop->broken_count() != solved_broken) return true;
  const std::vector<double>& solved_length = network_geometry->bonds.length;
  const std::size_t m = solved_length.size();
  const double tolerance = settings.length_tolerance;
  bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved)
  for (std::size_t b = 0; b < m; ++b)
    moved = moved || std::abs(loop->bond_length(b) - solved_length[b]) > tolerance * solved_length[b];
  return moved;
}

void MechanicsModel::note_network_built(const Domain& rest) {
  auto d = std::make_shared<Domain>(rest);
  d->x = loop->x, d->y = loop->y, d->z = loop->z;
  std::vector<double>& length = d->bonds.length;
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < length.size(); ++b) length[b] = loop->bond_length(b);
  network_geometry = std::move(d);
  solved_broken = loop->broken_count();
}

void MechanicsModel::expand(const Domain& rest, const std::vector<double>& T, double initial) {
  bool expands = false;
  for (const Material& m : rest.materials) expands = expands || (!std::isnan(m.expansion) && m.expansion != 0.0);
  if (!expands) return;
  const BondGraph& g = rest.bonds;
  std::vector<double>& strain = thermal_strain_;
  strain.resize(g.bond_count());
  auto free_strain = [&](index_t i) {  // alpha_i r_i (theta_i - theta_0)
    const double alpha = rest.materials[rest.material[i]].expansion;
    return std::isnan(alpha) ? 0.0 : alpha * rest.radius[i] * (T[i] - initial);
  };
  parallel_for(g.bond_count(), [&](std::size_t b) {
    const index_t i = g.first[b], j = g.second[b];
    strain[b] = (free_strain(i) + free_strain(j)) / (rest.radius[i] + rest.radius[j]);
  });
  loop->set_thermal_strain(strain);
}

void cut_broken_bonds(const BondedMechanics& loop, std::vector<double>& conductance) {
  if (loop.broken_count() == 0) return;
  for (std::size_t b = 0; b < conductance.size(); ++b)
    if (!loop.intact(b)) conductance[b] = 0.0;
}

}  // namespace ohm

#include "packing/lattice.h"

#include <cmath>
#include <vector>

#include "core/error.h"
#include "dem/bond_detection.h"

namespace ohm {

Arrangement parse_arrangement(const std::string& name) {
  if (name == "cubic") return Arrangement::cubic;
  if (name == "fcc") return Arrangement::fcc;
  throw InputError("ohm.lattice: arrangement must be \"cubic\" or \"fcc\", got \"" + name + "\"");
}

Domain make_lattice(const LatticeParameters& p) {
  if (!p.shape) throw InputError("ohm.lattice: no shape");
  if (!(p.spacing > 0.0) || !std::isfinite(p.spacing))
    throw InputError("ohm.lattice: spacing must be positive and finite");
  p.material.validate();
  const double r = 0.5 * p.spacing;
  const Aabb box = p.shape->bounds();
  if (box.empty()) throw InputError("ohm.lattice: the shape has an empty bounding box");

  // Conventional cubic cell and its basis, in units of the cell edge a.
  const bool fcc = p.arrangement == Arrangement::fcc;
  const double a = fcc ? p.spacing * std::sqrt(2.0) : p.spacing;
  std::vector<Vec3> basis = {Vec3(0, 0, 0)};
  if (fcc) basis = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};

  const Vec3 first = box.min + Vec3::Constant(r);
  const Vec3 room = box.extent() - Vec3::Constant(2 * r);
  if ((room.array() < -1e-9 * p.spacing).any())
    throw InputError("ohm.lattice: spacing " + std::to_string(p.spacing) +
                     " m is larger than the shape (" + p.shape->describe() + ")");
  long cells[3];
  double sites = static_cast<double>(basis.size());
  for (int k = 0; k < 3; ++k) {
    cells[k] = static_cast<long>(std::floor(std::max(room[k], 0.0) / a + 1e-9)) + 1;
    sites *= static_cast<double>(cells[k]);
  }
  if (sites > static_cast<double>(p.max_elements))
    throw InputError("ohm.lattice: spacing " + std::to_string(p.spacing) + " m would give up to " +
                     std::to_string(static_cast<long long>(sites)) + " sites, more than the limit of " +
                     std::to_string(p.max_elements) + " elements");

  Domain d;
  d.materials = {p.material};
  d.bond_tolerance = p.bond_tolerance;
  d.container_bounds = box;
  d.container_volume = p.shape->volume();
  d.container = p.shape;
  const double inside_margin = -r + 1e-9 * p.spacing;
  for (long k = 0; k < cells[2]; ++k)
    for (long j = 0; j < cells[1]; ++j)
      for (long i = 0; i < cells[0]; ++i)
        for (const Vec3& b : basis) {
          const Vec3 site = first + a * (Vec3(i, j, k) + b);
          if (p.shape->distance(site) <= inside_margin) d.add_element(site, r, 0);
        }
  if (d.count() == 0)
    throw InputError("ohm.lattice: no element of radius " + std::to_string(r) + " m fits inside " +
                     p.shape->describe());
  detect_bonds(d);
  renumber_along_curve(d);
  return d;
}

}  // namespace ohm

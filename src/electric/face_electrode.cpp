#include "electric/face_electrode.h"

#include "core/error.h"

namespace ohm {

PotentialCondition face_electrode(const Domain& d, const SurfaceModel& surfaces, const std::vector<index_t>& elements,
                                  Face face, double value, std::string name) {
  PotentialCondition p;
  p.name = std::move(name);
  p.value = value;
  const int axis = static_cast<int>(face) / 2;
  const bool high = static_cast<int>(face) % 2 == 1;
  const double plane = high ? d.container_bounds.max[axis] : d.container_bounds.min[axis];
  for (index_t i : elements) {
    const double h = high ? plane - d.position(i)[axis] : d.position(i)[axis] - plane;
    if (!(h > 0))
      throw InputError("face electrode '" + p.name + "': element " + std::to_string(i) +
                       " has its centre on or beyond the " + face_name(face) + " face");
    const double section = surfaces.face_section(d, i, face);
    if (!(section > 0)) continue;  // its cell does not reach the face
    p.elements.push_back(i);
    p.contact.push_back(section / h);
  }
  if (p.elements.empty())
    throw InputError("face electrode '" + p.name + "': no element's cell reaches the " + face_name(face) + " face");
  return p;
}

}  // namespace ohm

#pragma once
// Face electrodes (boundary_conditions.h): the potential imposed on a face
// of the container rather than at the centres of the elements next to it.
// Each element joins the face through the part of its cell between its
// centre and the face: a half-bond of section A_i (its section on the face,
// from the surface model) and length h_i (its centre's distance to the
// face's plane), g_i = A_i / (rho_i h_i). What the face electrode then
// measures is the resistance between the faces, which is what rho_e l / A
// and an FEM model with Dirichlet faces give; held centres measure it
// between the electrode layers' centres, about one radius inside each face.
#include <string>
#include <vector>

#include "core/domain.h"
#include "electric/boundary_conditions.h"
#include "electric/transmission_surface.h"

namespace ohm {

// The condition for `elements` (their cells on `face`), value V. Elements
// whose section on the face is zero (their cell does not reach it) are left
// out. Throws InputError if none is left, or an element's centre does not
// lie inside the face's plane.
PotentialCondition face_electrode(const Domain& d, const SurfaceModel& surfaces, const std::vector<index_t>& elements,
                                  Face face, double value, std::string name);

}  // namespace ohm

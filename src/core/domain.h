#pragma once
// A continuous DEM domain: the elements as a structure of arrays, the
// materials they are made of, their bond graph, and the container they fill.
#include <string>
#include <utility>
#include <vector>

#include "core/bond_graph.h"
#include "core/element_set.h"
#include "core/material.h"
#include "core/vec3.h"
#include "geometry/shape.h"

namespace ohm {

struct Domain {
  // Elements (structure of arrays). Positions and radii in m.
  std::vector<double> x, y, z, radius;
  std::vector<std::int32_t> material;  // index into `materials`
  std::vector<Material> materials;

  BondGraph bonds;
  // On a rank's share of a domain (parallel/subdomain.h): each element's
  // number of bonds in the whole domain, of which a ghost holds here only
  // those to the rank's own elements. Empty: every element has all its
  // bonds here.
  std::vector<index_t> whole_degree;
  // Bonds link elements with |x_i - x_j| <= (r_i + r_j)(1 + bond_tolerance).
  double bond_tolerance = 1e-3;

  // The container: its bounding box (faces are its sides) and its volume
  // (for the packing fraction).
  Aabb container_bounds;
  double container_volume = 0.0;
  // The container's shape when the domain was made here (ohm.pack,
  // ohm.lattice); null for a domain loaded from a file (state files keep the
  // bounds and volume, not the shape). Voronoi surfaces clip cells by it.
  ShapePtr container;

  // Figures measured when the domain was generated (packing quality) and
  // calibrations made on it (ohm.calibrate_beams: beam_young,
  // beam_radius_ratio, beam_poisson), kept with it in state files:
  // (name, value) in a fixed order.
  std::vector<std::pair<std::string, double>> figures;

  std::size_t count() const { return x.size(); }
  std::size_t bond_count() const { return bonds.bond_count(); }
  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  // Element i's number of bonds in the whole domain (the n of its
  // transmission surface and volume fraction).
  index_t degree(index_t i) const { return whole_degree.empty() ? bonds.degree(i) : whole_degree[i]; }

  double element_volume(std::size_t i) const;
  // Sum of element volumes over the container volume.
  double packing_fraction() const;
  // Mean number of bonds per element, 2 M / N.
  double coordination() const;
  // histogram[n] = number of elements with n bonds.
  std::vector<std::int64_t> coordination_histogram() const;

  // Appends an element; bonds must be detected afterwards.
  void add_element(const Vec3& p, double r, std::int32_t material_id);
  // Throws InputError if arrays disagree in size or a radius is not positive.
  void check_consistent() const;
};

// Faces of the container's bounding box.
enum class Face { xmin, xmax, ymin, ymax, zmin, zmax };
Face parse_face(const std::string& name);  // throws InputError listing the names
const char* face_name(Face f);

// Elements whose sphere reaches within gap_tolerance * r_i of the face's
// plane (a sphere crossing the plane counts too).
ElementSet face_elements(const Domain& d, Face face, double gap_tolerance = 0.05);

// Throws InputError naming the first bond whose length is not positive and
// finite (coincident centres: its resistance and thermal resistance would be
// zero, its conductance infinite). `model` says who asked.
void require_bond_lengths(const Domain& d, const char* model);

// Reorders the elements by `order` (order[k] = old index of new element k)
// and renumbers the bonds to match, keeping them sorted.
void permute_elements(Domain& d, const std::vector<std::int64_t>& order);
// Reorders the elements along the Morton curve (space_filling_curve.h).
void renumber_along_curve(Domain& d);

}  // namespace ohm

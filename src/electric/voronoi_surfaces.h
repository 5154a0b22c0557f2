#pragma once
// Transmission surfaces and cell volumes from the radical (Laguerre) Voronoi
// tessellation of the packing (voro++): scene keyword surfaces = "voronoi".
//
// The power cell of element i is the set of points x with
// |x - x_i|^2 - r_i^2 <= |x - x_j|^2 - r_j^2 for every j, clipped by the
// container. Each bond (i, j) then gets
//   S_ij = the area of the face cells i and j share (mean of the two cells'
//          values, which agree to round-off), so that c_ij = S_ij / (rho l_ij)
//          is the two-point flux of a finite-volume scheme on the power
//          diagram (its faces are orthogonal to the bonds: consistent);
//   the cut where the face's plane crosses the bond, at
//          l_i = (l^2 + r_i^2 - r_j^2) / (2 l) from i (the contact point
//          when the spheres just touch, as for the table);
// and each element f_v,i = (4/3 pi r_i^3) / V_cell,i, so that its heat
// capacity rho c V_i / f_v,i is that of its cell (f_v may exceed 1 where
// spheres overlap). Cells tile the container: sum V_cell = its volume.
//
// Clipping: by the container's bounding box exactly, and by its shape with
// one plane per element, tangent to the shape at the point of the boundary
// nearest the element's centre (what voro++'s own curved walls do): exact
// for plane faces, a small overestimate of the cells near curved ones.
//
// The conduction graph is the tessellation's: a pair of elements conducts
// when their cells share a face (of area above 1e-9 r_i r_j, both cells
// listing it), whether or not the spheres touch. In a random packing the
// contact bonds (gap within the bond tolerance) hold only about two thirds
// of the face area, so a Laguerre model on them alone would lose a third of
// the section; a scene with surfaces = "voronoi" therefore conducts through
// face_bonded(d), a copy of the domain whose bonds are the faces.
//
// The tessellation is computed once per scene, in parallel over OpenMP
// threads (one voro++ container per thread; every cell the same whatever
// the thread count).
#include <string>

#include "electric/transmission_surface.h"

namespace ohm {

// The Laguerre cells of a domain's elements, clipped by its container.
struct LaguerreCells {
  std::vector<double> volume;          // per element, m^3
  std::vector<index_t> first, second;  // elements that share a face, sorted by (first, second), first < second
  std::vector<double> area;            // that face, m^2
  // [6 i + f]: the area of cell i on face f of the container's bounding box
  // (Face order: xmin, xmax, ymin, ymax, zmin, zmax), m^2.
  std::vector<double> box_face_area;
  double seconds = 0.0;                // to tessellate
  // Against the domain's own (contact) bonds: the share of the face area
  // between bonded elements, and the bonds whose elements share no face.
  double contact_face_share = 0.0;
  std::size_t contact_bonds_without_face = 0;
};

// Throws InputError if the domain has no container shape (a domain loaded
// from a file), or if a cell vanishes (an element outside its container).
LaguerreCells laguerre_cells(const Domain& d);

// d with its bonds replaced by the face pairs of `cells` (bond b = face b).
Domain face_bonded(const Domain& d, const LaguerreCells& cells);

struct VoronoiStatistics {
  double seconds = 0.0;           // the tessellation
  double cell_volume = 0.0;       // sum of the cells, m^3
  double container_volume = 0.0;  // the domain's, m^3
  double contact_face_share = 0.0;
  std::size_t contact_bonds_without_face = 0;
};

class VoronoiSurfaces final : public SurfaceModel {
 public:
  // For the domain face_bonded(d, cells).
  VoronoiSurfaces(const Domain& faces, const LaguerreCells& cells);
  // Fields computed before (a checkpoint), for the domain they fit.
  VoronoiSurfaces(SurfaceFields fields, std::vector<double> box_face_area, VoronoiStatistics statistics);

  // The tessellation's fields; throws InputError if d is not the domain
  // they were computed for (another element or bond count).
  SurfaceFields compute(const Domain& d) const override;
  // The area of the element's cell on that face of the bounding box.
  double face_section(const Domain& d, index_t i, Face face) const override;
  std::string describe() const override;
  std::string name() const override { return "voronoi"; }
  const SurfaceFields& fields() const { return fields_; }
  const std::vector<double>& box_face_area() const { return box_face_area_; }
  const VoronoiStatistics& statistics() const { return statistics_; }

 private:
  SurfaceFields fields_;
  std::vector<double> box_face_area_;
  VoronoiStatistics statistics_;
};

}  // namespace ohm

#pragma once
// Transmission surfaces and volume fractions (DESIGN 1.2, Terreros et al.
// 2013, eq. 2 of the paper): S_i = alpha(n_i) r_i^2, S_ij = sqrt(S_i S_j),
// and f_v(n_i), the share of its cell that element i fills (its heat
// capacity is that of the cell, rho c V_i / f_v).
//
// One interface, one implementation per model, chosen by name:
//   "table"    alpha and f_v interpolated in n from a table (Terreros), default
//   "voronoi"  faces and volumes of the Laguerre tessellation (voronoi_surfaces.h)
#include <memory>
#include <string>
#include <vector>

#include "core/domain.h"

namespace ohm {

// What a surface model gives the networks: the section of each bond and
// where it is cut between its two elements (two materials: half-bonds in
// series, the first of length first_fraction x l), and the share of its cell
// each element fills (its heat capacity is rho c V_i / f_v,i).
struct SurfaceFields {
  std::vector<double> element;          // S_i, m^2 (per element; informative for "voronoi")
  std::vector<double> volume_fraction;  // f_v,i
  std::vector<double> bond;             // S_ij, m^2, per bond
  std::vector<double> first_fraction;   // per bond, in (0, 1)
};

class SurfaceModel {
 public:
  virtual ~SurfaceModel() = default;
  virtual SurfaceFields compute(const Domain& d) const = 0;
  // A_i, m^2: element i's section on a face of the container (the
  // face-electrode contact of boundary_conditions.h).
  virtual double face_section(const Domain& d, index_t i, Face face) const = 0;
  virtual std::string describe() const = 0;
  // The scene keyword of the model ("table", ...): checkpoints name it.
  virtual std::string name() const = 0;
};

struct SurfaceRow {
  double n;      // bonds of the element
  double alpha;  // S_i / r_i^2
  double fv;     // sphere volume / cell volume
};

// The default table. The cell of an element is the Voronoi cell of the
// lattice that has n neighbours:
//   n = 6  simple cubic: cube of side 2r, face 2r x 2r  -> alpha = 4,
//          f_v = (4/3 pi r^3) / (2r)^3 = pi/6
//   n = 8  body-centred cubic: f_v = pi sqrt(3)/8; alpha from the inscribed-
//          sphere relation n alpha r^2 = 4 pi r^2 / f_v (exact for n = 6 and
//          12), alpha = 4 pi / (8 f_v) = 2.309 (the true BCC hexagonal face
//          is sqrt(3) r^2; its square faces belong to second neighbours)
//   n = 12 FCC/HCP: rhombic dodecahedron, face sqrt(2) r^2 -> alpha = sqrt(2),
//          f_v = pi / (3 sqrt 2)
// Linear between rows, held at the end values outside [6, 12].
std::vector<SurfaceRow> terreros_table();

class TableSurfaces final : public SurfaceModel {
 public:
  // Rows sorted by n, with n, alpha > 0 and 0 < fv <= 1 (checked).
  explicit TableSurfaces(std::vector<SurfaceRow> rows);
  // S_ij = sqrt(S_i S_j), cut at the contact point: first_fraction = r_i / (r_i + r_j).
  SurfaceFields compute(const Domain& d) const override;
  // The element's own section, alpha(n_i) r_i^2, as for its bonds.
  double face_section(const Domain& d, index_t i, Face face) const override;
  std::string describe() const override;
  std::string name() const override { return "table"; }
  const std::vector<SurfaceRow>& rows() const { return rows_; }
  // Interpolated alpha and f_v for n bonds.
  SurfaceRow at(double n) const;

 private:
  std::vector<SurfaceRow> rows_;
};

}  // namespace ohm

#include "electric/voronoi_surfaces.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <voro++/voro++.hh>

#include "core/error.h"

namespace ohm {

namespace {

// The container's shape as a voro++ wall: each cell is cut by the shape's
// tangent half-spaces within reach of its element (Shape::tangent_planes).
class ShapeWall final : public voro::wall {
 public:
  ShapeWall(const Shape& shape, double reach) : shape_(shape), reach_(reach) {}
  bool point_inside(double x, double y, double z) override { return shape_.contains({x, y, z}); }
  bool cut_cell(voro::voronoicell& c, double x, double y, double z) override { return cut(c, x, y, z); }
  bool cut_cell(voro::voronoicell_neighbor& c, double x, double y, double z) override { return cut(c, x, y, z); }

  static constexpr int id = -7;  // voro++ numbers the box walls -1 .. -6

 private:
  template <class Cell>
  bool cut(Cell& c, double x, double y, double z) {
    const Vec3 p(x, y, z);
    planes_.clear();
    shape_.tangent_planes(p, reach_, planes_);
    for (const HalfSpace& h : planes_) {
      // nplane(v, rsq) keeps the points u (relative to the centre) with
      // u . v < rsq / 2: with |v| = 1 the plane lies at distance `depth`.
      const double depth = std::max(h.offset - h.normal.dot(p), 1e-9 * reach_);
      if (!c.nplane(h.normal.x(), h.normal.y(), h.normal.z(), 2.0 * depth, id)) return false;
    }
    return true;
  }
  const Shape& shape_;
  double reach_;
  std::vector<HalfSpace> planes_;
};

}  // namespace

LaguerreCells laguerre_cells(const Domain& d) {
  const auto start = std::chrono::steady_clock::now();
  if (!d.container)
    throw InputError("surfaces = \"voronoi\": the domain has no container shape to clip its cells by (a domain "
                     "loaded from a file keeps only its bounds); use a domain made by ohm.pack or ohm.lattice");
  const std::size_t n = d.count();
  const Aabb& box = d.container_bounds;
  const Vec3 extent = box.extent();
  // voro++ blocks of about five elements each.
  const double side = std::cbrt(extent.prod() * 5.0 / static_cast<double>(std::max<std::size_t>(n, 1)));
  int blocks[3];
  for (int k = 0; k < 3; ++k) blocks[k] = std::clamp(static_cast<int>(std::lround(extent[k] / side)), 1, 2048);
  // Boundary planes farther than a few element diameters cannot reach a cell.
  double largest = 0.0;
  for (double r : d.radius) largest = std::max(largest, r);
  const double reach = 6.0 * largest;

  LaguerreCells cells;
  cells.volume.assign(n, 0.0);
  cells.box_face_area.assign(6 * n, 0.0);
  const double on_plane = 1e-9 * extent.norm();
  std::vector<std::vector<std::pair<index_t, double>>> faces(n);  // per element: (neighbour, area), sorted
  std::vector<char> computed(n, 0);
  // voro++ containers keep per-call state, so each thread has its own copy
  // of the whole packing and computes the cells of its share of blocks;
  // each element's results are written by the one thread that owns it.
#pragma omp parallel
  {
    voro::container_poly con(box.min.x(), box.max.x(), box.min.y(), box.max.y(), box.min.z(), box.max.z(),
                             blocks[0], blocks[1], blocks[2], false, false, false, 8);
    ShapeWall wall(*d.container, reach);
    con.add_wall(wall);
    for (std::size_t i = 0; i < n; ++i) con.put(static_cast<int>(i), d.x[i], d.y[i], d.z[i], d.radius[i]);
    voro::voronoicell_neighbor cell;
    std::vector<int> neighbours, face_vertices;
    std::vector<double> areas, normals, vertices;
    const int block_count = blocks[0] * blocks[1] * blocks[2];
#pragma omp for schedule(dynamic, 8)
    for (int ijk = 0; ijk < block_count; ++ijk) {
      for (int q = 0; q < con.co[ijk]; ++q) {
        const auto i = static_cast<std::size_t>(con.id[ijk][q]);
        if (!con.compute_cell(cell, ijk, q)) continue;
        computed[i] = 1;
        cells.volume[i] = cell.volume();
        cell.neighbors(neighbours);
        cell.face_areas(areas);
        for (std::size_t f = 0; f < neighbours.size(); ++f)
          if (neighbours[f] >= 0) faces[i].emplace_back(static_cast<index_t>(neighbours[f]), areas[f]);
        std::sort(faces[i].begin(), faces[i].end());
        // Faces on the bounding box's planes (cut by the box or by the
        // shape's own plane there): by their normal and one vertex.
        cell.normals(normals);
        cell.face_vertices(face_vertices);
        cell.vertices(d.x[i], d.y[i], d.z[i], vertices);
        for (std::size_t f = 0, at = 0; f < neighbours.size(); at += face_vertices[at] + 1, ++f) {
          if (neighbours[f] >= 0) continue;
          const int v = face_vertices[at + 1];
          for (int k = 0; k < 3; ++k) {
            const double nk = normals[3 * f + k];
            if (std::abs(nk) < 1 - 1e-9) continue;
            const bool high = nk > 0;
            if (std::abs(vertices[3 * v + k] - (high ? box.max[k] : box.min[k])) <= on_plane)
              cells.box_face_area[6 * i + 2 * k + (high ? 1 : 0)] += areas[f];
          }
        }
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!computed[i])
      throw InputError("surfaces = \"voronoi\": element " + std::to_string(i) +
                       " has no cell (its centre lies outside the container " + d.container->describe() + ")");

  // Faces both cells list, above the sliver threshold; the area is the mean
  // of the two cells' values (they agree to round-off).
  const BondGraph& g = d.bonds;
  auto bonded = [&](std::size_t i, index_t j) {
    const auto row = g.neighbor.begin() + g.offset[i], end = g.neighbor.begin() + g.offset[i + 1];
    return std::binary_search(row, end, j);  // rows are sorted by neighbour
  };
  double all = 0.0, contact = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [j, a] : faces[i]) {
      if (j <= static_cast<index_t>(i)) continue;
      const auto& other = faces[j];
      const auto it = std::lower_bound(other.begin(), other.end(), std::pair<index_t, double>(static_cast<index_t>(i), -1.0));
      if (it == other.end() || it->first != static_cast<index_t>(i)) continue;
      const double area = 0.5 * (a + it->second);
      if (!(area > 1e-9 * d.radius[i] * d.radius[j])) continue;
      cells.first.push_back(static_cast<index_t>(i));
      cells.second.push_back(j);
      cells.area.push_back(area);
      all += area;
      if (bonded(i, j)) contact += area;
    }
  }
  cells.contact_face_share = all > 0 ? contact / all : 0.0;
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    const auto& f = faces[g.first[b]];
    const auto it = std::lower_bound(f.begin(), f.end(), std::pair<index_t, double>(g.second[b], -1.0));
    if (it == f.end() || it->first != g.second[b]) ++cells.contact_bonds_without_face;
  }
  cells.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cells;
}

Domain face_bonded(const Domain& d, const LaguerreCells& cells) {
  Domain out = d;
  BondGraph& g = out.bonds;
  g.first = cells.first;
  g.second = cells.second;
  g.length.resize(cells.first.size());
  for (std::size_t b = 0; b < cells.first.size(); ++b)
    g.length[b] = (d.position(cells.first[b]) - d.position(cells.second[b])).norm();
  g.build_adjacency(d.count());
  return out;
}

VoronoiSurfaces::VoronoiSurfaces(const Domain& faces, const LaguerreCells& cells) {
  const std::size_t n = faces.count(), m = faces.bond_count();
  if (m != cells.area.size() || n != cells.volume.size())
    throw InputError("surfaces = \"voronoi\": the domain is not the face-bonded copy of the tessellated one");
  const BondGraph& g = faces.bonds;
  fields_.volume_fraction.resize(n);
  fields_.element.assign(n, 0.0);
  fields_.bond = cells.area;
  fields_.first_fraction.resize(m);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = faces.radius[i];
    fields_.volume_fraction[i] = 4.0 / 3.0 * std::numbers::pi * r * r * r / cells.volume[i];
    statistics_.cell_volume += cells.volume[i];
  }
  for (std::size_t b = 0; b < m; ++b) {
    const index_t i = g.first[b], j = g.second[b];
    const double l = g.length[b], ri = faces.radius[i], rj = faces.radius[j];
    // Where the power plane crosses the bond, kept inside it (it leaves it
    // only for spheres of very different radii that overlap deeply).
    fields_.first_fraction[b] = std::clamp((l * l + ri * ri - rj * rj) / (2.0 * l * l), 0.01, 0.99);
    // S_i, for output only: the mean section of the element's bonds.
    fields_.element[i] += fields_.bond[b] / g.degree(i);
    fields_.element[j] += fields_.bond[b] / g.degree(j);
  }
  box_face_area_ = cells.box_face_area;
  statistics_.seconds = cells.seconds;
  statistics_.container_volume = faces.container_volume;
  statistics_.contact_face_share = cells.contact_face_share;
  statistics_.contact_bonds_without_face = cells.contact_bonds_without_face;
}

VoronoiSurfaces::VoronoiSurfaces(SurfaceFields fields, std::vector<double> box_face_area, VoronoiStatistics statistics)
    : fields_(std::move(fields)), box_face_area_(std::move(box_face_area)), statistics_(statistics) {}

double VoronoiSurfaces::face_section(const Domain& d, index_t i, Face face) const {
  if (box_face_area_.size() != 6 * d.count())
    throw InputError("surfaces = \"voronoi\": the tessellation was made for another domain");
  return box_face_area_[6 * static_cast<std::size_t>(i) + static_cast<std::size_t>(face)];
}

SurfaceFields VoronoiSurfaces::compute(const Domain& d) const {
  if (d.count() != fields_.volume_fraction.size() || d.bond_count() != fields_.bond.size())
    throw InputError("surfaces = \"voronoi\": the tessellation was made for a domain of " +
                     std::to_string(fields_.volume_fraction.size()) + " elements and " +
                     std::to_string(fields_.bond.size()) + " face bonds, not this one (" +
                     std::to_string(d.count()) + " and " + std::to_string(d.bond_count()) + ")");
  return fields_;
}

std::string VoronoiSurfaces::describe() const {
  char text[320];
  std::snprintf(text, sizeof text,
                "voronoi (Laguerre cells by voro++, conducting through their %zu faces: cell volume / container "
                "volume %.6f; the contact bonds held %.1f %% of the face area, %zu of them shared no face; %.3g s)",
                fields_.bond.size(), statistics_.cell_volume / statistics_.container_volume,
                100 * statistics_.contact_face_share, statistics_.contact_bonds_without_face, statistics_.seconds);
  return text;
}

}  // namespace ohm

#include "core/domain.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "core/error.h"
#include "core/space_filling_curve.h"

namespace ohm {

double Domain::element_volume(std::size_t i) const {
  return 4.0 / 3.0 * std::numbers::pi * radius[i] * radius[i] * radius[i];
}

double Domain::packing_fraction() const {
  if (!(container_volume > 0.0)) return 0.0;
  double v = 0.0;
  for (std::size_t i = 0; i < count(); ++i) v += element_volume(i);
  return v / container_volume;
}

double Domain::coordination() const {
  return count() == 0 ? 0.0 : 2.0 * static_cast<double>(bond_count()) / static_cast<double>(count());
}

std::vector<std::int64_t> Domain::coordination_histogram() const {
  std::vector<std::int64_t> h;
  for (std::size_t i = 0; i < count(); ++i) {
    const auto n = static_cast<std::size_t>(bonds.degree(static_cast<index_t>(i)));
    if (h.size() <= n) h.resize(n + 1, 0);
    ++h[n];
  }
  return h;
}

void Domain::add_element(const Vec3& p, double r, std::int32_t material_id) {
  x.push_back(p.x());
  y.push_back(p.y());
  z.push_back(p.z());
  radius.push_back(r);
  material.push_back(material_id);
}

void Domain::check_consistent() const {
  const std::size_t n = count();
  if (y.size() != n || z.size() != n || radius.size() != n || material.size() != n)
    throw InputError("domain: element arrays differ in size");
  if (!whole_degree.empty() && whole_degree.size() != n)
    throw InputError("domain: " + std::to_string(whole_degree.size()) + " whole-domain bond counts for " +
                     std::to_string(n) + " elements");
  if (n > static_cast<std::size_t>(std::numeric_limits<index_t>::max()))
    throw InputError("domain: more than 2^31 elements on one rank");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(radius[i] > 0.0) || !std::isfinite(radius[i]))
      throw InputError("domain: element " + std::to_string(i) + " has radius " +
                       std::to_string(radius[i]) + " (must be positive and finite)");
    if (material[i] < 0 || static_cast<std::size_t>(material[i]) >= materials.size())
      throw InputError("domain: element " + std::to_string(i) + " has material id " +
                       std::to_string(material[i]) + " but the domain has " +
                       std::to_string(materials.size()) + " materials");
  }
}

static const char* const face_names[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};

Face parse_face(const std::string& name) {
  for (int f = 0; f < 6; ++f)
    if (name == face_names[f]) return static_cast<Face>(f);
  throw InputError("unknown face '" + name + "' (faces: xmin, xmax, ymin, ymax, zmin, zmax)");
}

const char* face_name(Face f) { return face_names[static_cast<int>(f)]; }

ElementSet face_elements(const Domain& d, Face face, double gap_tolerance) {
  const int axis = static_cast<int>(face) / 2;
  const bool at_max = static_cast<int>(face) % 2 == 1;
  const std::vector<double>& c = axis == 0 ? d.x : axis == 1 ? d.y : d.z;
  const double plane = at_max ? d.container_bounds.max[axis] : d.container_bounds.min[axis];
  ElementSet s;
  s.origin = std::string("face ") + face_name(face);
  for (std::size_t i = 0; i < d.count(); ++i) {
    const double gap = at_max ? plane - (c[i] + d.radius[i]) : (c[i] - d.radius[i]) - plane;
    if (gap <= gap_tolerance * d.radius[i]) s.elements.push_back(static_cast<index_t>(i));
  }
  return s;
}

namespace {
template <class T>
void apply_order(std::vector<T>& v, const std::vector<std::int64_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void permute_elements(Domain& d, const std::vector<std::int64_t>& order) {
  const std::size_t n = d.count();
  if (order.size() != n) throw InputError("permute_elements: order has the wrong size");
  std::vector<index_t> new_index(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    if (order[k] < 0 || static_cast<std::size_t>(order[k]) >= n || new_index[order[k]] != -1)
      throw InputError("permute_elements: order is not a permutation");
    new_index[order[k]] = static_cast<index_t>(k);
  }
  apply_order(d.x, order);
  apply_order(d.y, order);
  apply_order(d.z, order);
  apply_order(d.radius, order);
  apply_order(d.material, order);
  if (!d.whole_degree.empty()) apply_order(d.whole_degree, order);

  BondGraph& g = d.bonds;
  const std::size_t m = g.bond_count();
  std::vector<std::int64_t> bond_order(m);
  for (std::size_t b = 0; b < m; ++b) {
    index_t i = new_index[g.first[b]], j = new_index[g.second[b]];
    if (i > j) std::swap(i, j);
    g.first[b] = i;
    g.second[b] = j;
  }
  std::iota(bond_order.begin(), bond_order.end(), 0);
  std::sort(bond_order.begin(), bond_order.end(), [&](std::int64_t a, std::int64_t b) {
    return g.first[a] != g.first[b] ? g.first[a] < g.first[b] : g.second[a] < g.second[b];
  });
  apply_order(g.first, bond_order);
  apply_order(g.second, bond_order);
  apply_order(g.length, bond_order);
  g.build_adjacency(n);
}

void renumber_along_curve(Domain& d) { permute_elements(d, morton_order(d.x, d.y, d.z)); }

void require_bond_lengths(const Domain& d, const char* model) {
  const BondGraph& g = d.bonds;
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    const double l = g.length[b];
    if (l > 0 && std::isfinite(l)) continue;
    throw InputError(std::string(model) + ": bond " + std::to_string(b) + " between elements " +
                     std::to_string(g.first[b]) + " and " + std::to_string(g.second[b]) + " has length " +
                     std::to_string(l) + " m (coincident centres: a resistor of zero resistance); move the elements "
                     "apart or merge them");
  }
}

}  // namespace ohm

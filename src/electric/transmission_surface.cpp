#include "electric/transmission_surface.h"

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/parallel_for.h"

namespace ohm {

std::vector<SurfaceRow> terreros_table() {
  const double pi = std::numbers::pi;
  const double fv_bcc = pi * std::sqrt(3.0) / 8.0;
  return {{6, 4.0, pi / 6.0}, {8, 4.0 * pi / (8.0 * fv_bcc), fv_bcc}, {12, std::sqrt(2.0), pi / (3.0 * std::sqrt(2.0))}};
}

TableSurfaces::TableSurfaces(std::vector<SurfaceRow> rows) : rows_(std::move(rows)) {
  if (rows_.empty()) throw InputError("surface table: no rows");
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const SurfaceRow& r = rows_[k];
    const std::string row = "surface table row " + std::to_string(k + 1);
    if (!(r.n >= 0) || !std::isfinite(r.n)) throw InputError(row + ": n must be zero or positive");
    if (!(r.alpha > 0) || !std::isfinite(r.alpha)) throw InputError(row + ": alpha must be positive");
    if (!(r.fv > 0 && r.fv <= 1)) throw InputError(row + ": fv must lie in (0, 1]");
    if (k > 0 && !(r.n > rows_[k - 1].n)) throw InputError(row + ": rows must be sorted by increasing n");
  }
}

SurfaceRow TableSurfaces::at(double n) const {
  if (n <= rows_.front().n) return {n, rows_.front().alpha, rows_.front().fv};
  if (n >= rows_.back().n) return {n, rows_.back().alpha, rows_.back().fv};
  std::size_t k = 1;
  while (rows_[k].n < n) ++k;
  const SurfaceRow &a = rows_[k - 1], &b = rows_[k];
  const double t = (n - a.n) / (b.n - a.n);
  return {n, a.alpha + t * (b.alpha - a.alpha), a.fv + t * (b.fv - a.fv)};
}

SurfaceFields TableSurfaces::compute(const Domain& d) const {
  const std::size_t n = d.count(), m = d.bond_count();
  SurfaceFields f;
  f.element.resize(n);
  f.volume_fraction.resize(n);
  parallel_for(n, [&](std::size_t i) {
    const SurfaceRow row = at(d.degree(static_cast<index_t>(i)));
    f.element[i] = row.alpha * d.radius[i] * d.radius[i];
    f.volume_fraction[i] = row.fv;
  });
  f.bond.resize(m);
  f.first_fraction.resize(m);
  const BondGraph& g = d.bonds;
  parallel_for(m, [&](std::size_t b) {
    const index_t i = g.first[b], j = g.second[b];
    f.bond[b] = std::sqrt(f.element[i] * f.element[j]);
    f.first_fraction[b] = d.radius[i] / (d.radius[i] + d.radius[j]);
  });
  return f;
}

double TableSurfaces::face_section(const Domain& d, index_t i, Face) const {
  return at(d.degree(i)).alpha * d.radius[i] * d.radius[i];
}

std::string TableSurfaces::describe() const {
  std::string s = "table";
  for (const SurfaceRow& r : rows_)
    s += " (n=" + std::to_string(r.n) + ", alpha=" + std::to_string(r.alpha) + ", fv=" + std::to_string(r.fv) + ")";
  return s;
}

}  // namespace ohm

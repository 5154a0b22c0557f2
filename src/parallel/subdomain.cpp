#include "parallel/subdomain.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace ohm {

std::int64_t Subdomain::local(index_t j) const {
  const auto it = std::lower_bound(element.begin(), element.end(), j);
  if (it == element.end() || *it != j) return -1;
  return it - element.begin();
}

std::int64_t Subdomain::local_bond(index_t b) const {
  const auto it = std::lower_bound(bond.begin(), bond.end(), b);
  if (it == bond.end() || *it != b) return -1;
  return it - bond.begin();
}

std::vector<index_t> Subdomain::held(const std::vector<index_t>& elements, std::vector<std::int64_t>* position) const {
  std::vector<index_t> here;
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const std::int64_t l = local(elements[k]);
    if (l < 0) continue;
    here.push_back(static_cast<index_t>(l));
    if (position) position->push_back(static_cast<std::int64_t>(k));
  }
  return here;
}

void Subdomain::require_rank(int r, int size, const char* who) const {
  if (rank != r || partition.ranks() != size)
    throw InputError(std::string(who) + ": the share of rank " + std::to_string(rank) + " of " +
                     std::to_string(partition.ranks()) + " is not this rank's (" + std::to_string(r) + " of " +
                     std::to_string(size) + ")");
}

namespace {
// The local bonds whose first element this rank owns: a tail of the local
// bonds (a bond's first element is below its second, so none starts at a
// ghost above the owned range).
std::size_t first_owned_bond(const Subdomain& share) {
  const BondGraph& g = share.domain.bonds;
  std::size_t b = 0;
  while (b < g.bond_count() && static_cast<std::size_t>(g.first[b]) < share.owned_begin) ++b;
  return b;
}

void require_size(std::size_t have, std::size_t want, const char* what) {
  if (have != want)
    throw InputError(std::string("share field: ") + std::to_string(have) + " values for " + std::to_string(want) +
                     " " + what);
}

std::vector<double> concatenated(const std::vector<double>& mine, const Communicator& ranks, GatherTo to) {
  return to == GatherTo::every_rank ? ranks.concatenate(mine) : ranks.concatenate_on_first(mine);
}
}  // namespace

std::vector<double> whole_element_field(const Subdomain& share, const std::vector<double>& local,
                                        const Communicator& ranks, GatherTo to) {
  share.require_rank(ranks.rank(), ranks.size(), "whole_element_field");
  require_size(local.size(), share.element.size(), "elements of the share");
  const auto begin = local.begin() + static_cast<std::ptrdiff_t>(share.owned_begin);
  return concatenated(std::vector<double>(begin, begin + static_cast<std::ptrdiff_t>(share.owned())), ranks, to);
}

std::vector<double> whole_bond_field(const Subdomain& share, const std::vector<double>& local,
                                     const Communicator& ranks, GatherTo to) {
  share.require_rank(ranks.rank(), ranks.size(), "whole_bond_field");
  require_size(local.size(), share.bond.size(), "bonds of the share");
  return concatenated(
      std::vector<double>(local.begin() + static_cast<std::ptrdiff_t>(first_owned_bond(share)), local.end()), ranks,
      to);
}

std::vector<double> share_element_field(const Subdomain& share, const std::vector<double>& whole) {
  require_size(whole.size(), share.partition.start.back(), "elements of the whole domain");
  std::vector<double> v(share.element.size());
  for (std::size_t l = 0; l < v.size(); ++l) v[l] = whole[share.element[l]];
  return v;
}

std::vector<double> share_bond_field(const Subdomain& share, const std::vector<double>& whole) {
  require_size(whole.size(), share.whole_bonds, "bonds of the whole domain");
  std::vector<double> v(share.bond.size());
  for (std::size_t l = 0; l < v.size(); ++l) v[l] = whole[share.bond[l]];
  return v;
}

Subdomain extract_subdomain(const Domain& whole, const Partition& p, int rank) {
  const BondGraph& g = whole.bonds;
  const std::size_t n = whole.count();
  if (p.ranks() < 1 || p.start.back() != n)
    throw InputError("subdomain: the partition covers " + std::to_string(p.ranks() < 1 ? 0 : p.start.back()) +
                     " elements, the domain has " + std::to_string(n));
  if (rank < 0 || rank >= p.ranks())
    throw InputError("subdomain: rank " + std::to_string(rank) + " is not one of the partition's " +
                     std::to_string(p.ranks()));
  const std::size_t lo = p.begin(rank), hi = p.end(rank);

  // Ghosts and bonds, from the owned rows of the adjacency.
  Subdomain s;
  s.partition = p;
  s.rank = rank;
  s.whole_bonds = whole.bond_count();
  std::vector<index_t> ghosts;
  for (std::size_t i = lo; i < hi; ++i)
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(g.neighbor[k]);
      if (j < lo || j >= hi) ghosts.push_back(g.neighbor[k]);
      s.bond.push_back(g.bond[k]);
    }
  std::sort(ghosts.begin(), ghosts.end());
  ghosts.erase(std::unique(ghosts.begin(), ghosts.end()), ghosts.end());
  std::sort(s.bond.begin(), s.bond.end());
  s.bond.erase(std::unique(s.bond.begin(), s.bond.end()), s.bond.end());

  // Local numbering in global order: ghosts below, owned, ghosts above.
  const auto below = static_cast<std::size_t>(std::lower_bound(ghosts.begin(), ghosts.end(), static_cast<index_t>(lo)) -
                                              ghosts.begin());
  s.element.reserve(ghosts.size() + (hi - lo));
  s.element.insert(s.element.end(), ghosts.begin(), ghosts.begin() + static_cast<std::ptrdiff_t>(below));
  for (std::size_t i = lo; i < hi; ++i) s.element.push_back(static_cast<index_t>(i));
  s.element.insert(s.element.end(), ghosts.begin() + static_cast<std::ptrdiff_t>(below), ghosts.end());
  s.owned_begin = below;
  s.owned_end = below + (hi - lo);

  Domain& d = s.domain;
  const std::size_t m = s.element.size();
  d.x.resize(m);
  d.y.resize(m);
  d.z.resize(m);
  d.radius.resize(m);
  d.material.resize(m);
  d.whole_degree.resize(m);
  for (std::size_t l = 0; l < m; ++l) {
    const index_t i = s.element[l];
    d.x[l] = whole.x[i];
    d.y[l] = whole.y[i];
    d.z[l] = whole.z[i];
    d.radius[l] = whole.radius[i];
    d.material[l] = whole.material[i];
    d.whole_degree[l] = whole.degree(i);
  }
  d.materials = whole.materials;
  d.bond_tolerance = whole.bond_tolerance;
  d.container_bounds = whole.container_bounds;
  d.container_volume = whole.container_volume;
  d.container = whole.container;
  d.figures = whole.figures;

  // The map is increasing, so the local bonds stay sorted with first < second.
  BondGraph& b = d.bonds;
  b.first.resize(s.bond.size());
  b.second.resize(s.bond.size());
  b.length.resize(s.bond.size());
  for (std::size_t k = 0; k < s.bond.size(); ++k) {
    const index_t global = s.bond[k];
    b.first[k] = static_cast<index_t>(s.local(g.first[global]));
    b.second[k] = static_cast<index_t>(s.local(g.second[global]));
    b.length[k] = g.length[global];
  }
  b.build_adjacency(m);
  return s;
}

}  // namespace ohm

// A rank's share of a domain (parallel/subdomain.h): what it holds, and that
// the networks built on it are the whole domain's, bit for bit, on every
// element and bond it holds, for 1 to 4 ranks.
#include <catch2/catch.hpp>
#include <cstring>

#include "core/error.h"
#include "electric/network.h"
#include "parallel/partition.h"
#include "parallel/subdomain.h"
#include "test_domains.h"
#include "thermal/thermal_network.h"

using namespace ohm;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("a rank's share holds its elements, their ghosts and their bonds, numbered in global order") {
  const Domain whole = test::notched_two_materials(2e-4);
  const BondGraph& g = whole.bonds;
  const std::size_t n = whole.count();
  for (int ranks = 1; ranks <= 4; ++ranks) {
    const Partition p = make_partition(n, ranks);
    std::size_t owned_total = 0;
    std::vector<int> bond_holders(g.bond_count(), 0);
    for (int r = 0; r < ranks; ++r) {
      INFO(ranks << " ranks, rank " << r);
      const Subdomain s = extract_subdomain(whole, p, r);
      const Domain& d = s.domain;
      REQUIRE_NOTHROW(d.check_consistent());
      REQUIRE(s.owned() == p.count(r));
      REQUIRE(s.element[s.owned_begin] == static_cast<index_t>(p.begin(r)));
      REQUIRE(std::is_sorted(s.element.begin(), s.element.end()));
      REQUIRE(std::adjacent_find(s.element.begin(), s.element.end()) == s.element.end());
      owned_total += s.owned();
      // Every neighbour of an owned element is here, and every ghost is one.
      std::vector<char> needed(n, 0);
      for (std::size_t i = p.begin(r); i < p.end(r); ++i) {
        needed[i] = 1;
        for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) needed[g.neighbor[k]] = 1;
      }
      std::size_t held = 0;
      for (std::size_t j = 0; j < n; ++j) {
        if (!needed[j]) continue;
        ++held;
        REQUIRE(s.local(static_cast<index_t>(j)) >= 0);
      }
      REQUIRE(held == s.element.size());
      if (ranks == 1) REQUIRE(s.ghosts() == 0);
      // Elements copied, with the whole domain's bond counts.
      for (std::size_t l = 0; l < s.element.size(); ++l) {
        const index_t i = s.element[l];
        REQUIRE((d.x[l] == whole.x[i] && d.y[l] == whole.y[i] && d.z[l] == whole.z[i]));
        REQUIRE(d.radius[l] == whole.radius[i]);
        REQUIRE(d.material[l] == whole.material[i]);
        REQUIRE(d.degree(static_cast<index_t>(l)) == g.degree(i));
      }
      // Bonds: those with an owned end, mapped end for end; an owned row has
      // the whole row's neighbours in the same order.
      const BondGraph& h = d.bonds;
      REQUIRE(h.bond_count() == s.bond.size());
      for (std::size_t b = 0; b < h.bond_count(); ++b) {
        const index_t global = s.bond[b];
        REQUIRE(s.element[h.first[b]] == g.first[global]);
        REQUIRE(s.element[h.second[b]] == g.second[global]);
        REQUIRE(h.length[b] == g.length[global]);
        const bool owned_end = (s.local(g.first[global]) >= static_cast<std::int64_t>(s.owned_begin) &&
                                s.local(g.first[global]) < static_cast<std::int64_t>(s.owned_end)) ||
                               (s.local(g.second[global]) >= static_cast<std::int64_t>(s.owned_begin) &&
                                s.local(g.second[global]) < static_cast<std::int64_t>(s.owned_end));
        REQUIRE(owned_end);
        ++bond_holders[global];
      }
      for (std::size_t l = s.owned_begin; l < s.owned_end; ++l) {
        const index_t i = s.element[l];
        REQUIRE(h.degree(static_cast<index_t>(l)) == g.degree(i));
        for (std::int64_t k = 0; k < g.degree(i); ++k) {
          REQUIRE(s.element[h.neighbor[h.offset[l] + k]] == g.neighbor[g.offset[i] + k]);
          REQUIRE(s.bond[h.bond[h.offset[l] + k]] == g.bond[g.offset[i] + k]);
        }
      }
    }
    // Each element is owned once; each bond is held by the one or two ranks owning its ends.
    REQUIRE(owned_total == n);
    for (std::size_t b = 0; b < g.bond_count(); ++b) {
      const int expected = p.owner(g.first[b]) == p.owner(g.second[b]) ? 1 : 2;
      REQUIRE(bond_holders[b] == expected);
    }
  }
}

TEST_CASE("the networks built on a rank's share are the whole domain's, bit for bit, ghosts included") {
  const Domain whole = test::notched_two_materials(2e-4);
  const TableSurfaces surfaces(terreros_table());
  const ElectricalNetwork electric = build_network(whole, surfaces);
  const ThermalNetwork thermal = build_thermal_network(whole, surfaces);
  for (int ranks = 2; ranks <= 4; ++ranks)
    for (int r = 0; r < ranks; ++r) {
      INFO(ranks << " ranks, rank " << r);
      const Subdomain s = extract_subdomain(whole, make_partition(whole.count(), ranks), r);
      REQUIRE(s.ghosts() > 0);
      const ElectricalNetwork e = build_network(s.domain, surfaces);
      const ThermalNetwork t = build_thermal_network(s.domain, surfaces);
      for (std::size_t l = 0; l < s.element.size(); ++l) {
        const index_t i = s.element[l];
        REQUIRE(same_bits(e.surface[l], electric.surface[i]));
        REQUIRE(same_bits(e.volume_fraction[l], electric.volume_fraction[i]));
        REQUIRE(same_bits(e.resistivity[l], electric.resistivity[i]));
        REQUIRE(same_bits(t.capacity[l], thermal.capacity[i]));
      }
      for (std::size_t b = 0; b < s.bond.size(); ++b) {
        const index_t global = s.bond[b];
        REQUIRE(same_bits(e.conductance[b], electric.conductance[global]));
        REQUIRE(same_bits(e.first_share[b], electric.first_share[global]));
        REQUIRE(same_bits(t.conductance[b], thermal.conductance[global]));
      }
    }
}

TEST_CASE("a share of a partition that does not fit the domain is refused") {
  const Domain whole = test::cubic_block(6, 6, 6);
  REQUIRE_THROWS_AS(extract_subdomain(whole, make_partition(whole.count() + 1, 2), 0), InputError);
  REQUIRE_THROWS_WITH(extract_subdomain(whole, make_partition(whole.count(), 2), 2),
                      Catch::Contains("rank 2 is not one of the partition's 2"));
}

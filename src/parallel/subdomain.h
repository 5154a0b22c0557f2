#pragma once
// A rank's share of a domain (DESIGN 3): the elements it owns (its range of
// the partition, a compact slab along the Morton curve) and a ghost copy of
// every element of another rank that one of its elements is bonded to.
//
// The share is an ordinary Domain in its own numbering, which keeps the
// global order: ghosts below the owned range, the owned elements, ghosts
// above it. Numbering in the same order keeps what the physics relies on:
// each bond's first element stays below its second, bonds stay sorted, and
// every owned element's neighbours come in the same order as in the whole
// domain, so a row summed here gives the same bits as in the whole domain.
// Its bonds are those with at least one owned end, in global order (a ghost
// keeps only its bonds to owned elements; bonds between two ghosts are
// another rank's business). What the models need of a ghost's missing bonds
// is their number (its transmission surface S_j = alpha(n_j) r_j^2), kept
// in Domain::whole_degree.
//
// A script's domain is made on rank 0, which cuts every rank's share and
// sends it (parallel/distributed_domain.h); a domain whole on every rank (a
// checkpoint restarted, a Laguerre copy) is cut by each rank itself
// (O(its elements + ghosts + bonds), no message).
#include <cstdint>
#include <vector>

#include "core/domain.h"
#include "parallel/communicator.h"
#include "parallel/partition.h"

namespace ohm {

struct Subdomain {
  Domain domain;                         // this rank's elements and ghosts, in global order
  std::size_t owned_begin = 0, owned_end = 0;  // local range of the owned elements
  std::vector<index_t> element;          // global index of each local element, increasing
  std::vector<index_t> bond;             // global index of each local bond, increasing
  std::size_t whole_bonds = 0;           // bonds of the whole domain (to check a bond index given globally)
  Partition partition;                   // of the whole domain over the ranks
  int rank = 0;                          // whose share this is

  std::size_t owned() const { return owned_end - owned_begin; }
  std::size_t ghosts() const { return element.size() - owned(); }
  // Local index of global element j, or -1 if this rank holds no copy of it.
  std::int64_t local(index_t j) const;
  // Local index of global bond b, or -1 if this rank holds no copy of it.
  std::int64_t local_bond(index_t b) const;
  // The elements of a whole-domain set that this share holds, as local
  // indices in the set's order; with `position`, where each stands in the set.
  std::vector<index_t> held(const std::vector<index_t>& elements, std::vector<std::int64_t>* position = nullptr) const;
  // Throws InputError naming `who` unless this is the share of rank `rank` of `size`.
  void require_rank(int rank, int size, const char* who) const;
};

// A field over a share made whole on every rank (collective: every rank of
// the partition calls it). Per element: each rank's owned values; per bond:
// each rank's bonds whose first element it owns (each bond exactly once).
// Both come in rank order, which is the global order: the owned ranges
// increase with the rank and the bonds are sorted by their first element.
// O(N) or O(M) values received per rank; `local` is per element (or bond)
// of the share. With GatherTo::first_rank only rank 0 receives them (the
// others get an empty vector): what one writer needs.
enum class GatherTo { every_rank, first_rank };
std::vector<double> whole_element_field(const Subdomain& share, const std::vector<double>& local,
                                        const Communicator& ranks, GatherTo to = GatherTo::every_rank);
std::vector<double> whole_bond_field(const Subdomain& share, const std::vector<double>& local,
                                     const Communicator& ranks, GatherTo to = GatherTo::every_rank);
// The share's values of a whole-domain field (per element or per bond).
std::vector<double> share_element_field(const Subdomain& share, const std::vector<double>& whole);
std::vector<double> share_bond_field(const Subdomain& share, const std::vector<double>& whole);

// Rank `rank`'s share of `whole` under partition p (p over whole.count()).
// Throws InputError if p does not partition the whole domain or rank is not one of its ranks.
Subdomain extract_subdomain(const Domain& whole, const Partition& p, int rank);

}  // namespace ohm

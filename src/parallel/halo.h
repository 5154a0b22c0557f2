#pragma once
// Ghost copies of the elements a rank's bonds reach (DESIGN 3). A rank's
// local vectors hold its own elements first, [0, owned), then one ghost per
// element of another rank that one of its elements is bonded to, sorted by
// global index (so grouped by owner). The bond graph is symmetric, so the
// elements rank q needs from this rank are exactly this rank's elements with
// a neighbour on q: both sides derive their lists from the graph alone, with
// no setup messages.
//
// On a rank's share of the domain (parallel/subdomain.h) the vectors are in
// the share's own numbering instead: ghosts below the owned range, the owned
// elements, ghosts above, one slot per element it holds.
//
// begin_exchange posts the sends of owned values and the receives into the
// ghost slots; work that needs no ghost can run before finish_exchange.
#include <mpi.h>

#include <cstdint>
#include <map>
#include <vector>

#include "core/bond_graph.h"
#include "parallel/communicator.h"
#include "parallel/partition.h"
#include "parallel/subdomain.h"

namespace ohm {

class Halo {
 public:
  Halo(const BondGraph& g, const Partition& p, const Communicator& comm);
  // The ghosts of this rank's share s, exchanged in its numbering; s must
  // outlive the halo.
  Halo(const Subdomain& s, const Communicator& comm);
  Halo(const Halo&) = delete;
  Halo& operator=(const Halo&) = delete;

  std::size_t owned() const { return owned_; }
  std::size_t ghosts() const { return ghost_.size(); }
  std::size_t first_owned() const { return first_; }
  // Local slot of global element j: owned or ghost; -1 if this rank holds neither.
  // (On a share: its local index.)
  std::int64_t local(index_t j) const;
  // Global index of ghost k (its slot is owned() + k).
  index_t ghost(std::size_t k) const { return ghost_[k]; }

  void begin_exchange(std::vector<double>& x) const;  // x has owned() + ghosts() entries (a share's: one per element)
  void finish_exchange(std::vector<double>& x) const;
  // Values this rank sends and receives in one exchange, and its partners.
  std::size_t values_sent() const;
  std::size_t values_received() const { return ghost_.size(); }
  int partners() const { return static_cast<int>(peer_.size()); }

 private:
  const Communicator& comm_;
  std::size_t first_ = 0, owned_ = 0;
  std::vector<index_t> ghost_;  // global indices, sorted
  struct Peer {
    int rank;
    std::size_t ghost_begin, ghost_end;  // its elements among our ghosts
    std::vector<std::int64_t> send;      // our local slots it needs, ascending
    std::size_t receive_at;              // slot of its first element in x
  };
  // The peers, from what each needs of us (peer -> our slots, ascending),
  // once ghost_ is sorted; `slot` gives the slot of a ghost in x.
  template <class Slot>
  void add_peers(const Partition& p, std::map<int, std::vector<std::int64_t>>& sends, const Slot& slot);
  const Subdomain* share_ = nullptr;  // null: whole-domain numbering
  std::vector<Peer> peer_;
  mutable std::vector<std::vector<double>> send_buffer_;
  mutable std::vector<MPI_Request> requests_;
};

}  // namespace ohm

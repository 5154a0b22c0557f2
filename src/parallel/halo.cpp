#include "parallel/halo.h"

#include <algorithm>
#include <map>

namespace ohm {

Halo::Halo(const BondGraph& g, const Partition& p, const Communicator& comm) : comm_(comm) {
  const int me = comm.rank();
  first_ = p.begin(me);
  owned_ = p.count(me);
  const std::size_t last = first_ + owned_;
  std::map<int, std::vector<std::int64_t>> sends;  // peer -> our elements it needs
  for (std::size_t i = first_; i < last; ++i) {
    int previous = -1;
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
      const index_t j = g.neighbor[k];
      if (static_cast<std::size_t>(j) >= first_ && static_cast<std::size_t>(j) < last) continue;
      ghost_.push_back(j);
      // Neighbours come in increasing order, so the owners do too: each peer
      // is recorded once per element.
      const int q = p.owner(static_cast<std::size_t>(j));
      if (q != previous) sends[q].push_back(static_cast<std::int64_t>(i - first_));
      previous = q;
    }
  }
  std::sort(ghost_.begin(), ghost_.end());
  ghost_.erase(std::unique(ghost_.begin(), ghost_.end()), ghost_.end());
  add_peers(p, sends, [&](std::size_t ghost) { return owned_ + ghost; });
}

Halo::Halo(const Subdomain& s, const Communicator& comm) : comm_(comm), share_(&s) {
  const Partition& p = s.partition;
  s.require_rank(comm.rank(), comm.size(), "halo");
  first_ = p.begin(s.rank);
  owned_ = s.owned();
  const BondGraph& g = s.domain.bonds;
  auto is_owned = [&](index_t l) {
    return static_cast<std::size_t>(l) >= s.owned_begin && static_cast<std::size_t>(l) < s.owned_end;
  };
  std::map<int, std::vector<std::int64_t>> sends;
  for (std::size_t l = s.owned_begin; l < s.owned_end; ++l) {
    int previous = -1;
    for (std::int64_t k = g.offset[l]; k < g.offset[l + 1]; ++k) {
      const index_t m = g.neighbor[k];
      if (is_owned(m)) continue;
      const int q = p.owner(static_cast<std::size_t>(s.element[m]));
      if (q != previous) sends[q].push_back(static_cast<std::int64_t>(l));
      previous = q;
    }
  }
  ghost_.reserve(s.ghosts());
  for (std::size_t l = 0; l < s.element.size(); ++l)
    if (!is_owned(static_cast<index_t>(l))) ghost_.push_back(s.element[l]);
  // Ghosts below the owned range are the first slots, those above follow it.
  add_peers(p, sends, [&](std::size_t ghost) { return ghost < s.owned_begin ? ghost : ghost + owned_; });
}

template <class Slot>
void Halo::add_peers(const Partition& p, std::map<int, std::vector<std::int64_t>>& sends, const Slot& slot) {
  for (auto& [q, list] : sends) {
    Peer peer{q, 0, 0, std::move(list), 0};
    const index_t lo = static_cast<index_t>(p.begin(q)), hi = static_cast<index_t>(p.end(q));
    peer.ghost_begin = static_cast<std::size_t>(std::lower_bound(ghost_.begin(), ghost_.end(), lo) - ghost_.begin());
    peer.ghost_end = static_cast<std::size_t>(std::lower_bound(ghost_.begin(), ghost_.end(), hi) - ghost_.begin());
    peer.receive_at = slot(peer.ghost_begin);
    peer_.push_back(std::move(peer));
  }
  send_buffer_.resize(peer_.size());
  for (std::size_t k = 0; k < peer_.size(); ++k) send_buffer_[k].resize(peer_[k].send.size());
}

std::int64_t Halo::local(index_t j) const {
  if (share_) return share_->local(j);
  const std::size_t u = static_cast<std::size_t>(j);
  if (u >= first_ && u < first_ + owned_) return static_cast<std::int64_t>(u - first_);
  const auto it = std::lower_bound(ghost_.begin(), ghost_.end(), j);
  if (it == ghost_.end() || *it != j) return -1;
  return static_cast<std::int64_t>(owned_ + static_cast<std::size_t>(it - ghost_.begin()));
}

std::size_t Halo::values_sent() const {
  std::size_t total = 0;
  for (const Peer& peer : peer_) total += peer.send.size();
  return total;
}

void Halo::begin_exchange(std::vector<double>& x) const {
  requests_.assign(2 * peer_.size(), MPI_REQUEST_NULL);
  const int tag = 7301;
  for (std::size_t k = 0; k < peer_.size(); ++k) {
    const Peer& peer = peer_[k];
    MPI_Irecv(x.data() + peer.receive_at, static_cast<int>(peer.ghost_end - peer.ghost_begin), MPI_DOUBLE,
              peer.rank, tag, comm_.handle(), &requests_[k]);
  }
  for (std::size_t k = 0; k < peer_.size(); ++k) {
    const Peer& peer = peer_[k];
    std::vector<double>& buffer = send_buffer_[k];
    for (std::size_t s = 0; s < peer.send.size(); ++s) buffer[s] = x[peer.send[s]];
    MPI_Isend(buffer.data(), static_cast<int>(buffer.size()), MPI_DOUBLE, peer.rank, tag, comm_.handle(),
              &requests_[peer_.size() + k]);
  }
}

void Halo::finish_exchange(std::vector<double>& /*x*/) const {
  MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
}

}  // namespace ohm

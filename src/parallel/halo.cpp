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
  for (auto& [q, list] : sends) {
    Peer peer{q, 0, 0, std::move(list)};
    const index_t lo = static_cast<index_t>(p.begin(q)), hi = static_cast<index_t>(p.end(q));
    peer.ghost_begin = static_cast<std::size_t>(std::lower_bound(ghost_.begin(), ghost_.end(), lo) - ghost_.begin());
    peer.ghost_end = static_cast<std::size_t>(std::lower_bound(ghost_.begin(), ghost_.end(), hi) - ghost_.begin());
    peer_.push_back(std::move(peer));
  }
  send_buffer_.resize(peer_.size());
  for (std::size_t k = 0; k < peer_.size(); ++k) send_buffer_[k].resize(peer_[k].send.size());
}

std::int64_t Halo::local(index_t j) const {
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
    MPI_Irecv(x.data() + owned_ + peer.ghost_begin, static_cast<int>(peer.ghost_end - peer.ghost_begin), MPI_DOUBLE,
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

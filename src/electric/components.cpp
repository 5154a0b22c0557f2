#include "electric/components.h"

#include <algorithm>
#include <numeric>

namespace ohm {

namespace {
// Union-find over the bonds that conduct; the smaller index is the root.
class Forest {
 public:
  Forest(const BondGraph& g, std::size_t n, const std::vector<double>* conductance) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
    for (std::size_t b = 0; b < g.bond_count(); ++b) {
      if (conductance && (*conductance)[b] == 0.0) continue;
      const index_t a = root(g.first[b]), c = root(g.second[b]);
      if (a != c) parent_[std::max(a, c)] = std::min(a, c);
    }
  }
  index_t root(index_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];  // path halving
    return i;
  }

 private:
  std::vector<index_t> parent_;
};
}  // namespace

Components connected_components(const BondGraph& g, std::size_t n, const std::vector<double>* conductance) {
  Forest forest(g, n, conductance);
  auto root = [&](index_t i) { return forest.root(i); };
  Components out;
  out.id.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const index_t r = root(static_cast<index_t>(i));
    if (out.id[r] < 0) out.id[r] = static_cast<index_t>(out.count++);
    out.id[i] = out.id[r];
  }
  return out;
}

ShareComponents share_components(const Subdomain& share, const Halo* halo, const Communicator& ranks,
                                 const std::vector<double>* conductance) {
  const std::size_t n = share.element.size();
  Forest forest(share.domain.bonds, n, conductance);
  // A set's root keeps its label; the smallest global index of its members
  // to begin with (the map to global indices increases, so that is the root's).
  std::vector<std::int64_t> set_label(n, 0);
  for (std::size_t l = 0; l < n; ++l) set_label[l] = share.element[l];
  ShareComponents out;
  std::vector<double> sent(n);  // labels as doubles for the halo: exact below 2^53
  auto publish = [&] {
    for (std::size_t l = 0; l < n; ++l) sent[l] = static_cast<double>(set_label[forest.root(static_cast<index_t>(l))]);
  };
  publish();
  const bool lowers = ranks.distributed() && halo;
  while (lowers) {
    halo->begin_exchange(sent);
    halo->finish_exchange(sent);
    ++out.rounds;
    bool lowered = false;
    for (std::size_t l = 0; l < n; ++l) {
      if (l >= share.owned_begin && l < share.owned_end) continue;
      const auto theirs = static_cast<std::int64_t>(sent[l]);
      std::int64_t& ours = set_label[forest.root(static_cast<index_t>(l))];
      if (theirs < ours) {
        ours = theirs;
        lowered = true;
      }
    }
    if (!ranks.any(lowered)) break;
    publish();
  }
  out.label.resize(n);
  for (std::size_t l = 0; l < n; ++l) out.label[l] = set_label[forest.root(static_cast<index_t>(l))];
  return out;
}

}  // namespace ohm

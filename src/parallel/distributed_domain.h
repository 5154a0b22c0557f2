#pragma once
// A domain under mpirun that is not copied to every rank (DESIGN 3): rank 0
// holds it whole, because it generated or read it (packing and lattice
// generation run on one rank), and every rank holds its share of it
// (parallel/subdomain.h), which rank 0 cut and sent. A rank other than 0
// then holds O(its elements + ghosts + bonds), not O(N + M).
//
// What needs the whole domain on every rank (mechanics, the Laguerre
// tessellation, the beam calibration) asks for it with make_whole(): rank 0
// sends it to every rank, which from then on holds it as on one rank.
//
// On one rank the domain is simply whole and there is no share.
#include <cstring>
#include <functional>
#include <memory>
#include <type_traits>

#include "core/domain.h"
#include "parallel/communicator.h"
#include "parallel/subdomain.h"

namespace ohm {

class DistributedDomain {
 public:
  // A domain on one rank, or held whole on every rank.
  explicit DistributedDomain(Domain whole);
  explicit DistributedDomain(std::shared_ptr<Domain> whole);
  // Collective over `ranks`: rank 0 passes the whole domain (the others
  // null), cuts every rank's share and sends it. `container` is the shape
  // the script gave every rank (Domain::container; not sent).
  static std::shared_ptr<DistributedDomain> scatter(std::unique_ptr<Domain> whole_on_first, ShapePtr container,
                                                    const Communicator& ranks);

  // True if the domain lives as shares and not whole on every rank.
  bool distributed() const { return !whole_everywhere_; }
  // The whole domain: on rank 0 and wherever it is whole; null on the other
  // ranks of a distributed domain.
  const std::shared_ptr<Domain>& whole() const { return whole_; }
  // This rank's share; null when the domain is whole on every rank.
  const std::shared_ptr<Subdomain>& share() const { return share_; }
  const Communicator& ranks() const { return *ranks_; }

  std::size_t count() const;
  std::size_t bond_count() const;
  // The materials (the same on every rank).
  const std::vector<Material>& materials() const;

  // What `ask` finds on the whole domain, on every rank (collective): asked
  // where the domain is whole, or on rank 0 and sent to the others (O(the
  // answer)). If `ask` throws on rank 0, every rank throws its message.
  // `question` fingerprints its arguments (core/fingerprint.h): where they
  // differ between ranks, which would leave a rank with an answer to another
  // question, every rank is refused with a message naming `what`.
  template <class T>
  std::vector<T> answer(const char* what, std::uint64_t question,
                        const std::function<std::vector<T>(const Domain&)>& ask) const;

  // Collective: the whole domain on every rank (rank 0 sends it: O(N + M)
  // received per rank); from then on distributed() is false. The share is
  // kept: scenes made on it go on solving there, and d:set_material keeps
  // both alike. Does nothing where the domain is already whole everywhere.
  const std::shared_ptr<Domain>& make_whole();

  // d:set_material: `elements` (whole-domain indices, checked) are made of
  // `m` (added to the materials, or replacing the one of that name), in the
  // whole domain where it is held and in the share.
  void set_material(const std::vector<index_t>& elements, const Material& m, const std::string& who);

 private:
  DistributedDomain() = default;
  std::shared_ptr<Domain> whole_;
  std::shared_ptr<Subdomain> share_;
  bool whole_everywhere_ = true;
  ShapePtr container_;
  const Communicator* ranks_ = &Communicator::self();
};

template <class T>
std::vector<T> DistributedDomain::answer(const char* what, std::uint64_t question,
                                         const std::function<std::vector<T>(const Domain&)>& ask) const {
  static_assert(std::is_trivially_copyable_v<T>);
  if (!distributed()) return ask(*whole_);
  ranks_->check_same(question, what);
  std::vector<T> found;
  ranks_->on_first_rank([&] { found = ask(*whole_); }, "holds the whole domain");
  std::vector<std::byte> message(found.size() * sizeof(T));
  if (!message.empty()) std::memcpy(message.data(), found.data(), message.size());
  ranks_->broadcast(message);
  found.resize(message.size() / sizeof(T));
  if (!found.empty()) std::memcpy(found.data(), message.data(), message.size());
  return found;
}

// The byte messages that carry a share or a whole domain between ranks.
std::vector<std::byte> share_message(const Subdomain& share);
Subdomain read_share_message(const std::vector<std::byte>& message);
std::vector<std::byte> domain_message(const Domain& d);
Domain read_domain_message(const std::vector<std::byte>& message);

}  // namespace ohm

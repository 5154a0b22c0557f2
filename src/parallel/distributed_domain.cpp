#include "parallel/distributed_domain.h"

#include <cstring>
#include <string>
#include <type_traits>

#include "core/error.h"

namespace ohm {

namespace {
// A message written as a sequence of values and arrays, read back in the
// same order (both ends are this program: no versioning, native byte order).
class MessageWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&v, sizeof(T));
  }
  template <class T>
  void values(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(v.size());
    append(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value<std::uint64_t>(s.size());
    append(s.data(), s.size());
  }
  std::vector<std::byte> done() { return std::move(bytes_); }

 private:
  void append(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  std::vector<std::byte> bytes_;
};

class MessageReader {
 public:
  explicit MessageReader(const std::vector<std::byte>& bytes) : bytes_(bytes) {}
  template <class T>
  T value() {
    T v;
    take(&v, sizeof(T));
    return v;
  }
  template <class T>
  std::vector<T> values() {
    std::vector<T> v(length(sizeof(T)));
    take(v.data(), v.size() * sizeof(T));
    return v;
  }
  std::string text() {
    std::string s(length(1), '\0');
    take(s.data(), s.size());
    return s;
  }
  // The length of an array whose items take at least `item` bytes each,
  // checked against what is left before anything is allocated for it.
  std::size_t length(std::size_t item) {
    const auto n = value<std::uint64_t>();
    if (n > (bytes_.size() - at_) / item) fail();
    return static_cast<std::size_t>(n);
  }
  void finish() const {
    if (at_ != bytes_.size()) fail();
  }

 private:
  void take(void* p, std::size_t n) {
    if (n > bytes_.size() - at_) fail();
    if (n) std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  [[noreturn]] void fail() const {
    throw InputError("a domain message between ranks does not read back (" + std::to_string(bytes_.size()) +
                     " bytes): every rank must run the same ohmdem");
  }
  const std::vector<std::byte>& bytes_;
  std::size_t at_ = 0;
};

void write_domain(MessageWriter& w, const Domain& d) {
  for (const std::vector<double>* v : {&d.x, &d.y, &d.z, &d.radius}) w.values(*v);
  w.values(d.material);
  w.value<std::uint64_t>(d.materials.size());
  for (const Material& m : d.materials) {
    w.text(m.name);
    for (const MaterialProperty& p : material_properties) w.value(m.*p.member);
  }
  w.values(d.bonds.first);
  w.values(d.bonds.second);
  w.values(d.bonds.length);
  w.values(d.whole_degree);
  w.value(d.bond_tolerance);
  for (const Vec3* corner : {&d.container_bounds.min, &d.container_bounds.max})
    for (int k = 0; k < 3; ++k) w.value((*corner)[k]);
  w.value(d.container_volume);
  w.value<std::uint64_t>(d.figures.size());
  for (const auto& [name, value] : d.figures) {
    w.text(name);
    w.value(value);
  }
}

Domain read_domain(MessageReader& r) {
  Domain d;
  for (std::vector<double>* v : {&d.x, &d.y, &d.z, &d.radius}) *v = r.values<double>();
  d.material = r.values<std::int32_t>();
  d.materials.resize(r.length(sizeof(std::uint64_t)));
  for (Material& m : d.materials) {
    m.name = r.text();
    for (const MaterialProperty& p : material_properties) m.*p.member = r.value<double>();
  }
  d.bonds.first = r.values<index_t>();
  d.bonds.second = r.values<index_t>();
  d.bonds.length = r.values<double>();
  d.whole_degree = r.values<index_t>();
  d.bond_tolerance = r.value<double>();
  for (Vec3* corner : {&d.container_bounds.min, &d.container_bounds.max})
    for (int k = 0; k < 3; ++k) (*corner)[k] = r.value<double>();
  d.container_volume = r.value<double>();
  d.figures.resize(r.length(sizeof(std::uint64_t)));
  for (auto& [name, value] : d.figures) {
    name = r.text();
    value = r.value<double>();
  }
  // The adjacency is rebuilt, as extract_subdomain builds it: the same bits.
  d.bonds.build_adjacency(d.count());
  return d;
}
}  // namespace

std::vector<std::byte> domain_message(const Domain& d) {
  MessageWriter w;
  write_domain(w, d);
  return w.done();
}

Domain read_domain_message(const std::vector<std::byte>& message) {
  MessageReader r(message);
  Domain d = read_domain(r);
  r.finish();
  return d;
}

std::vector<std::byte> share_message(const Subdomain& share) {
  MessageWriter w;
  write_domain(w, share.domain);
  w.value<std::uint64_t>(share.owned_begin);
  w.value<std::uint64_t>(share.owned_end);
  w.values(share.element);
  w.values(share.bond);
  w.value<std::uint64_t>(share.whole_bonds);
  w.value<std::uint64_t>(share.partition.block);
  w.values(share.partition.start);
  w.value(share.rank);
  return w.done();
}

Subdomain read_share_message(const std::vector<std::byte>& message) {
  MessageReader r(message);
  Subdomain s;
  s.domain = read_domain(r);
  s.owned_begin = r.value<std::uint64_t>();
  s.owned_end = r.value<std::uint64_t>();
  s.element = r.values<index_t>();
  s.bond = r.values<index_t>();
  s.whole_bonds = r.value<std::uint64_t>();
  s.partition.block = r.value<std::uint64_t>();
  s.partition.start = r.values<std::size_t>();
  s.rank = r.value<int>();
  r.finish();
  return s;
}

DistributedDomain::DistributedDomain(Domain whole) : whole_(std::make_shared<Domain>(std::move(whole))) {}

DistributedDomain::DistributedDomain(std::shared_ptr<Domain> whole) : whole_(std::move(whole)) {}

std::shared_ptr<DistributedDomain> DistributedDomain::scatter(std::unique_ptr<Domain> whole_on_first,
                                                              ShapePtr container, const Communicator& ranks) {
  const bool first = ranks.rank() == 0;
  if (first != static_cast<bool>(whole_on_first))
    throw InputError("DistributedDomain::scatter: rank 0, and it alone, passes the whole domain");
  if (!ranks.distributed()) return std::make_shared<DistributedDomain>(std::move(*whole_on_first));
  std::shared_ptr<DistributedDomain> held(new DistributedDomain);
  held->ranks_ = &ranks;
  held->container_ = std::move(container);
  held->whole_everywhere_ = false;
  if (first) {
    const Partition p = ranks.partition(whole_on_first->count());
    // One share at a time: rank 0 holds the whole domain and one message more.
    for (int r = 1; r < ranks.size(); ++r) ranks.send(r, share_message(extract_subdomain(*whole_on_first, p, r)));
    held->share_ = std::make_shared<Subdomain>(extract_subdomain(*whole_on_first, p, 0));
    held->whole_ = std::move(whole_on_first);
  } else {
    held->share_ = std::make_shared<Subdomain>(read_share_message(ranks.receive(0)));
    held->share_->domain.container = held->container_;
  }
  return held;
}

std::size_t DistributedDomain::count() const { return whole_ ? whole_->count() : share_->partition.start.back(); }

std::size_t DistributedDomain::bond_count() const { return whole_ ? whole_->bond_count() : share_->whole_bonds; }

const std::vector<Material>& DistributedDomain::materials() const {
  return whole_ ? whole_->materials : share_->domain.materials;
}

const std::shared_ptr<Domain>& DistributedDomain::make_whole() {
  if (whole_everywhere_) return whole_;
  std::vector<std::byte> message;
  if (ranks_->rank() == 0) message = domain_message(*whole_);
  ranks_->broadcast(message);
  if (ranks_->rank() != 0) {
    whole_ = std::make_shared<Domain>(read_domain_message(message));
    whole_->container = container_;
  }
  whole_everywhere_ = true;
  return whole_;
}

namespace {
// The index of material m in `materials`, added or replaced by name.
std::int32_t material_id(std::vector<Material>& materials, const Material& m) {
  for (std::size_t k = 0; k < materials.size(); ++k)
    if (materials[k].name == m.name) {
      materials[k] = m;
      return static_cast<std::int32_t>(k);
    }
  materials.push_back(m);
  return static_cast<std::int32_t>(materials.size() - 1);
}
}  // namespace

void DistributedDomain::set_material(const std::vector<index_t>& elements, const Material& m, const std::string& who) {
  for (index_t i : elements)
    if (i < 0 || static_cast<std::size_t>(i) >= count())
      throw InputError(who + ": element " + std::to_string(i) + " is not in this domain");
  if (whole_) {
    const std::int32_t id = material_id(whole_->materials, m);
    for (index_t i : elements) whole_->material[i] = id;
  }
  if (share_) {
    Domain& d = share_->domain;
    const std::int32_t id = material_id(d.materials, m);
    for (index_t l : share_->held(elements)) d.material[l] = id;
  }
}

}  // namespace ohm

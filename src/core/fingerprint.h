#pragma once
// A 64-bit FNV-1a hash of values mixed in order: what ranks compare to be
// sure they run the same script on the same data (Communicator::check_same).
// Not cryptographic; two inputs that differ collide with probability ~2^-64.
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "core/bond_graph.h"

namespace ohm {

class Fingerprint {
 public:
  void mix(std::uint64_t v) {
    h_ ^= v;
    h_ *= 1099511628211ull;
  }
  void number(double v) { mix(std::bit_cast<std::uint64_t>(v)); }
  void doubles(const std::vector<double>& v) {
    for (double a : v) number(a);
  }
  void text(const std::string& s) {
    mix(s.size());
    for (unsigned char c : s) mix(c);
  }
  void set(const std::vector<index_t>& elements) {
    mix(elements.size());
    for (index_t i : elements) mix(static_cast<std::uint64_t>(i));
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

}  // namespace ohm

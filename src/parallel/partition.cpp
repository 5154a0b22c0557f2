#include "parallel/partition.h"

#include <algorithm>

namespace ohm {

std::size_t reduction_block(std::size_t n) {
  std::size_t b = 256;
  while (b * 1024 < n) b *= 2;
  return b;
}

Partition make_partition(std::size_t n, int ranks) {
  Partition p;
  p.block = reduction_block(n);
  const std::size_t blocks = (n + p.block - 1) / p.block;
  p.start.resize(static_cast<std::size_t>(ranks) + 1);
  for (int r = 0; r <= ranks; ++r)
    p.start[r] = std::min(n, p.block * (blocks * static_cast<std::size_t>(r) / static_cast<std::size_t>(ranks)));
  return p;
}

int Partition::owner(std::size_t i) const {
  return static_cast<int>(std::upper_bound(start.begin(), start.end(), i) - start.begin()) - 1;
}

}  // namespace ohm

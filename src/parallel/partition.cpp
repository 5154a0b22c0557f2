#include "parallel/partition.h"

#include <algorithm>

namespace ohm {

std::size_t reduction_block(std::size_t n) {
  std::size_t b = 256;
  while (b * 1024 < n) b *= 2;
  return b;
}

std::size_t partition_start(std::size_t n, int ranks, int r) {
  const std::size_t block = reduction_block(n), blocks = (n + block - 1) / block;
  return std::min(n, block * (blocks * static_cast<std::size_t>(r) / static_cast<std::size_t>(ranks)));
}

Partition make_partition(std::size_t n, int ranks) {
  Partition p;
  p.block = reduction_block(n);
  p.start.resize(static_cast<std::size_t>(ranks) + 1);
  for (int r = 0; r <= ranks; ++r) p.start[r] = partition_start(n, ranks, r);
  return p;
}

int Partition::owner(std::size_t i) const {
  return static_cast<int>(std::upper_bound(start.begin(), start.end(), i) - start.begin()) - 1;
}

}  // namespace ohm

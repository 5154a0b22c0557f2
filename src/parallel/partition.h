#pragma once
// Which rank owns which elements (DESIGN 3): contiguous ranges of the
// element numbering, which follows the Morton curve, so each range is a
// compact slab of space; balanced by element count. Range boundaries fall
// on multiples of the reduction block (reduction_block(n)), so that every
// rank sums whole blocks and the reductions come out bit for bit as on one
// rank (core/block_sums.h, parallel/communicator.h).
#include <cstddef>
#include <vector>

namespace ohm {

// The block of a reduction over n entries: a power of two, at least 256, and
// no more than ~1024 blocks in all, so a gather of every block's partial
// stays small whatever n.
std::size_t reduction_block(std::size_t n);

struct Partition {
  std::size_t block = 1;            // the alignment of the boundaries
  std::vector<std::size_t> start;   // rank r owns [start[r], start[r + 1])
  int ranks() const { return static_cast<int>(start.size()) - 1; }
  std::size_t begin(int r) const { return start[r]; }
  std::size_t end(int r) const { return start[r + 1]; }
  std::size_t count(int r) const { return start[r + 1] - start[r]; }
  int owner(std::size_t i) const;  // binary search
};

// n elements over `ranks` ranks: whole blocks, as even as they can be (a
// rank gets none only when there are fewer blocks than ranks).
Partition make_partition(std::size_t n, int ranks);
// The first element of rank r in that partition (r = ranks: n), without
// building it.
std::size_t partition_start(std::size_t n, int ranks, int r);

}  // namespace ohm

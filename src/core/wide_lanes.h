#pragma once
// Four doubles at a time in one 256-bit vector, for the hot loops that take
// them: the SSOR sweeps (electric/ssor_cg.cpp) and the DEM contact sums
// (dem/dem_system.cpp). Each such loop is compiled for AVX2 alone
// ([[gnu::target("avx2")]]: no fused multiply-adds, so a lane makes the
// plain loop's operations and gives its bits) and chosen at run time by
// cpu_has_wide_lanes(), so that one build runs on every x86-64 CPU.
#include <cstdint>

#include "core/bond_graph.h"

namespace ohm {

#if defined(__x86_64__) || defined(__i386__)
using WideLanes = double __attribute__((vector_size(4 * sizeof(double))));
using WideMask = std::int64_t __attribute__((vector_size(4 * sizeof(std::int64_t))));  // a comparison's lanes
inline bool cpu_has_wide_lanes() { return __builtin_cpu_supports("avx2"); }
#else
inline bool cpu_has_wide_lanes() { return false; }
#endif

// These pass 256-bit vectors by value, but are always inlined into the AVX2
// loops, so the calling convention gcc warns of never applies: the warning
// is off in the files that include this (gcc gives it where a template is
// instantiated, at the end of the file, so a push and pop here would not
// hold it).
#pragma GCC diagnostic ignored "-Wpsabi"
// a in every lane.
template <class P>
[[gnu::always_inline]] inline P splat(double a) {
  return P{a, a, a, a};
}
// a at four indices: four loads (AMD's gather instruction was slower in the sweeps).
template <class P>
[[gnu::always_inline]] inline P gather(const double* a, const index_t* at) {
  return P{a[at[0]], a[at[1]], a[at[2]], a[at[3]]};
}

}  // namespace ohm

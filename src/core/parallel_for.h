#pragma once
// Loops shared among the OpenMP threads, or run on the calling thread when
// they are too short to pay for it. Entering an `omp parallel for` costs
// about 1.5 us on one thread and 3.5 to 4 us on two on this machine (a futex
// call per region; bench_electric regions), while a CG vector pass over 5000
// rows takes 2 to 5 us: at 5000 elements the regions were a fifth of an
// ssor-cg solve. Every loop here gives each index to one thread and its
// result does not depend on which thread, so running it on one thread gives
// the same bits.
#include <omp.h>

#include <cstddef>
#include <utility>

namespace ohm {

// Loops over fewer rows than this run on the calling thread (a variable so
// that the tests of thread-count invariance can share short loops too).
inline std::size_t serial_below_rows = 8192;

// While one lives, every loop is shared among the threads, however short.
struct ShareEveryLoop {
  std::size_t before = serial_below_rows;
  ShareEveryLoop() { serial_below_rows = 0; }
  ~ShareEveryLoop() { serial_below_rows = before; }
  ShareEveryLoop(const ShareEveryLoop&) = delete;
  ShareEveryLoop& operator=(const ShareEveryLoop&) = delete;
};

// Whether a loop over `rows` rows is worth sharing among the threads.
inline bool share_among_threads(std::size_t rows) {
  return rows >= serial_below_rows && omp_get_max_threads() > 1 && !omp_in_parallel();
}

// body(k) for k in [0, count), the iterations shared statically among the
// threads when the loop touches `rows` rows (count blocks of rows, or count
// rows) and share_among_threads(rows).
template <class Body>
void parallel_for(std::size_t count, std::size_t rows, Body&& body) {
  if (count < 2 || !share_among_threads(rows)) {  // one iteration (one SSOR block) is one thread's anyway
    for (std::size_t k = 0; k < count; ++k) body(k);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < count; ++k) body(k);
}

// The same over count rows.
template <class Body>
void parallel_for(std::size_t count, Body&& body) {
  parallel_for(count, count, std::forward<Body>(body));
}

}  // namespace ohm

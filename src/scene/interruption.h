#pragma once
// SIGINT and SIGTERM during a run: instead of dying mid-write, the run
// finishes the step it is in, writes it, closes its output and stops with
// an Interrupted error (scene/time_loop.cpp). The handlers are installed
// only while a run lasts (the previous ones come back after), so Ctrl-C
// anywhere else still stops the program at once.
namespace ohm {

class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // The signal received since the guard was made (on any rank of a
  // distributed run: a collective, so every rank stops at the same step),
  // or 0.
  int received() const;
};

const char* signal_name(int signal);

}  // namespace ohm

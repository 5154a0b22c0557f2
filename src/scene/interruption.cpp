#include "scene/interruption.h"

#include <csignal>

#include "parallel/communicator.h"

namespace ohm {

namespace {
volatile std::sig_atomic_t pending = 0;
extern "C" void remember(int signal) { pending = signal; }

struct sigaction previous_int, previous_term;
}  // namespace

InterruptGuard::InterruptGuard() {
  pending = 0;
  struct sigaction action = {};
  action.sa_handler = remember;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int InterruptGuard::received() const {
  int signal = pending;
  const Communicator& world = Communicator::world();
  if (world.distributed()) MPI_Allreduce(MPI_IN_PLACE, &signal, 1, MPI_INT, MPI_MAX, world.handle());
  return signal;
}

const char* signal_name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace ohm

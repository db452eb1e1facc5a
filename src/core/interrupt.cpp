#include "headstart/core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace headstart {

namespace {
std::atomic<bool> requested{false};
std::atomic<int> count{0};
extern "C" void onSignal(int sig) {
  requested = true;
  // A second signal means "now": restore the default and re-raise.
  if (++count > 1) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
// A worker's handler only records: its parent forwards SIGTERM and the terminal sends SIGINT
// to the whole group, so two signals do not mean "now" there; a parent that dies takes its
// workers along (PR_SET_PDEATHSIG).
extern "C" void onWorkerSignal(int) {
  requested = true;
}
}  // namespace

void installWorkerInterruptHandlers() {
  std::signal(SIGINT, onWorkerSignal);
  std::signal(SIGTERM, onWorkerSignal);
}

void installInterruptHandlers() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

bool interruptRequested() {
  return requested.load();
}
void setInterruptRequested(bool value) {
  requested = value;
  count = value ? 1 : 0;
}

}  // namespace headstart

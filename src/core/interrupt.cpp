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
}  // namespace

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

#include "headstart/core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace headstart {

namespace {
std::atomic<bool> requested{false};
std::atomic<int> count{0};
std::atomic<int> first{0};
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void onSignal(int sig) {
  requested = true;
  int none = 0;
  first.compare_exchange_strong(none, sig);
  // The first signal asks for a clean stop, the second for an urgent one (both write the best
  // schedule); a third restores the default action and re-raises it.
  if (++count > 2) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
// A worker's handler only records: its parent forwards SIGTERM and the terminal sends SIGINT
// to the whole group, so two signals do not mean "now" there; a parent that dies takes its
// workers along (PR_SET_PDEATHSIG).
extern "C" void onWorkerSignal(int sig) {
  requested = true;
  int none = 0;
  first.compare_exchange_strong(none, sig);
}
}  // namespace

void installWorkerInterruptHandlers() {
  for (const int s : kSignals) std::signal(s, onWorkerSignal);
}

void installInterruptHandlers() {
  for (const int s : kSignals) std::signal(s, onSignal);
}

bool interruptRequested() {
  return requested.load();
}

bool interruptUrgent() {
  return count.load() > 1;
}

int interruptExitCode() {
  const int sig = first.load();
  return sig > 0 ? 128 + sig : 130;
}

void setInterruptRequested(bool value) {
  requested = value;
  count = value ? 1 : 0;
  first = 0;
}

}  // namespace headstart

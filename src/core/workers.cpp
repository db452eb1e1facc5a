#include "headstart/core/workers.hpp"

#include <fmt/format.h>
#include <sys/prctl.h>
#include <sys/wait.h>

#include <unistd.h>
#include <csignal>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

#include "headstart/core/interrupt.hpp"

namespace headstart {

void runWorkerProcesses(int jobs, const std::function<void(int)>& work,
                        const std::function<void()>& poll, const char* what) {
  if (jobs <= 1) {
    work(0);
    return;
  }
  std::fflush(nullptr);  // nothing buffered is written twice
  std::vector<pid_t> children;
  const pid_t parent = ::getpid();
  for (int j = 0; j < jobs; ++j) {
    const pid_t pid = fork();
    if (pid < 0) {
      for (const pid_t c : children) ::kill(c, SIGKILL);
      for (const pid_t c : children) ::waitpid(c, nullptr, 0);
      throw std::runtime_error(fmt::format("{}: fork failed", what));
    }
    if (pid == 0) {
      // A worker dies with its parent, even when the parent is killed (SIGKILL); if the
      // parent died before this line, getppid() no longer names it.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) _exit(1);
      installWorkerInterruptHandlers();
      int rc = 0;
      try {
        work(j);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "headstart: %s worker %d: %s\n", what, j, e.what());
        rc = 2;
      }
      std::fflush(nullptr);
      _exit(rc);
    }
    children.push_back(pid);
  }
  int running = static_cast<int>(children.size()), failed = 0;
  bool forwarded = false;
  while (running > 0) {
    int status = 0;
    pid_t pid = 0;
    for (const pid_t c : children)
      if (::waitpid(c, &status, WNOHANG) == c) {
        pid = c;
        break;
      }
    if (pid > 0) {
      --running;
      std::erase(children, pid);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
      continue;
    }
    if (interruptRequested() && !forwarded) {
      // SIGTERM (or SIGINT) reached the parent: the workers stop at their next safe point,
      // keeping what they finished. A second signal kills the parent, and with it them.
      for (const pid_t c : children) ::kill(c, SIGTERM);
      forwarded = true;
    }
    if (poll) poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (failed) throw std::runtime_error(fmt::format("{}: {} worker(s) failed", what, failed));
}

}  // namespace headstart

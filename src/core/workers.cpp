#include "headstart/core/workers.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

namespace headstart {

void runWorkerProcesses(int jobs, const std::function<void(int)>& work,
                        const std::function<void()>& poll, const char* what) {
  if (jobs <= 1) {
    work(0);
    return;
  }
  std::fflush(nullptr);  // nothing buffered is written twice
  std::vector<pid_t> children;
  for (int j = 0; j < jobs; ++j) {
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(fmt::format("{}: fork failed", what));
    if (pid == 0) {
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
  int running = jobs, failed = 0;
  while (running > 0) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      --running;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
      continue;
    }
    if (poll) poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (failed) throw std::runtime_error(fmt::format("{}: {} worker(s) failed", what, failed));
}

}  // namespace headstart

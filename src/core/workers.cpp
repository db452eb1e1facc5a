#include "headstart/core/workers.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <unistd.h>
#include <csignal>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

#include "headstart/core/bytes.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"

namespace headstart {

void runWorkerProcesses(int jobs, const std::function<void(int)>& work,
                        const std::function<void()>& poll, const char* what) {
  if (jobs <= 1) {
    work(0);
    return;
  }
  std::fflush(nullptr);  // nothing buffered is written twice
  // A failed worker's message travels back on this pipe (one write each, under PIPE_BUF, so
  // the lines of several do not mix), so that the parent's error says why: a caller whose
  // standard error is elsewhere (Python) sees it too.
  int why[2] = {-1, -1};
  if (::pipe2(why, O_CLOEXEC) != 0) why[0] = why[1] = -1;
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
      if (why[0] >= 0) ::close(why[0]);
      int rc = 0;
      try {
        work(j);
      } catch (const std::exception& e) {
        rc = dynamic_cast<const InputError*>(&e) ? 4 : 2;
        std::string line = fmt::format("worker {}: {}", j, e.what());
        if (line.size() > 1000) line = line.substr(0, 1000) + "...";
        line += '\n';
        if (why[1] < 0 || ::write(why[1], line.data(), line.size()) < 0)
          std::fprintf(stderr, "headstart: %s %s", what, line.c_str());
      }
      std::fflush(nullptr);
      _exit(rc);
    }
    children.push_back(pid);
  }
  if (why[1] >= 0) ::close(why[1]);
  int running = static_cast<int>(children.size()), failed = 0;
  bool badInput = false;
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
      badInput = badInput || (WIFEXITED(status) && WEXITSTATUS(status) == 4);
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
  // Every worker has ended: what they said is all in the pipe (read without blocking, in
  // case a process they started still holds its end).
  std::string said;
  if (why[0] >= 0) {
    ::fcntl(why[0], F_SETFL, O_NONBLOCK);
    char buf[4096];
    for (ssize_t n; (n = ::read(why[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR);)
      if (n > 0) said.append(buf, static_cast<std::size_t>(n));
    ::close(why[0]);
  }
  while (!said.empty() && said.back() == '\n') said.pop_back();
  if (!failed) return;
  std::string text = fmt::format("{}: {} worker(s) failed", what, failed);
  if (!said.empty()) text += ": " + said;
  // A worker's bad input is the caller's bad input (exit 2), with the worker's own words.
  if (badInput) throw InputError(text);
  throw std::runtime_error(text);
}

std::vector<std::string> mapInWorkerProcesses(int count, int jobs,
                                              const std::function<std::string(int)>& work) {
  std::vector<std::string> out(static_cast<std::size_t>(std::max(0, count)));
  jobs = std::clamp(jobs, 1, std::max(1, count / 2));
  struct Block {
    int from = 0, to = 0;
    pid_t pid = -1;
    int fd = -1;
    bool done = false;
  };
  std::vector<Block> blocks;
  for (int j = 0; j < jobs; ++j) blocks.push_back({count * j / jobs, count * (j + 1) / jobs});
  if (jobs > 1) {
    std::fflush(nullptr);
    const pid_t parent = ::getpid();
    for (Block& b : blocks) {
      int sv[2];
      if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) continue;
      const pid_t pid = ::fork();
      if (pid < 0) {
        ::close(sv[0]);
        ::close(sv[1]);
        continue;
      }
      if (pid == 0) {
        ::close(sv[0]);
        for (const Block& other : blocks)
          if (other.fd >= 0) ::close(other.fd);
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) _exit(1);
        installWorkerInterruptHandlers();
        int rc = 0;
        try {
          ByteWriter w;
          for (int i = b.from; i < b.to; ++i) w.put(work(i));
          rc = sendMessage(sv[1], w.bytes) ? 0 : 3;
        } catch (const std::exception& e) {
          std::fprintf(stderr, "headstart: worker %d: %s\n", b.from, e.what());
          rc = 2;
        }
        std::fflush(nullptr);
        _exit(rc);
      }
      ::close(sv[1]);
      b.pid = pid;
      b.fd = sv[0];
    }
    for (Block& b : blocks) {
      if (b.pid < 0) continue;
      std::string bytes;
      if (receiveMessage(b.fd, bytes)) {
        try {
          ByteReader r(bytes);
          for (int i = b.from; i < b.to; ++i) r.get(out[static_cast<std::size_t>(i)]);
          b.done = r.atEnd();
        } catch (const std::exception&) {
          b.done = false;
        }
      }
      ::close(b.fd);
      int status = 0;
      while (::waitpid(b.pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  for (const Block& b : blocks)
    if (!b.done)
      for (int i = b.from; i < b.to; ++i) out[static_cast<std::size_t>(i)] = work(i);
  return out;
}

}  // namespace headstart

// headstart-cpsat: one CP-SAT solve per process (OR-Tools' libortools.so.9 from the pinned
// ortools wheel, loaded with dlopen through its C entry points), for `--solver cpsat`.
// src/milp/cpsat_solver.cpp builds the model, starts this program and is its only client.
// The library brings its own protobuf and abseil: they live in this process only, never in
// headstart's, and a crash inside CP-SAT ends this process only (the parent names it).
//
// Input, on standard input: a u32 byte length and a serialized CpModelProto, then a u32 byte
// length and a serialized SatParameters (little-endian lengths).
//
// Output, on file descriptor 4: frames of a u32 kind, a u32 byte length and the payload:
//   1 an incumbent: f64 seconds, objective, bound (read off CP-SAT's search log as it is
//     written: the C entry points have no solution callback; the solution itself comes with
//     the response)
//   2 progress: f64 seconds, objective, bound (a new bound in the log)
//   3 the result: the serialized CpSolverResponse
// File descriptor 3 is the control socket, non-blocking: any byte there, or its end, stops
// the search (SolveCpStopSearch); CP-SAT then returns its best. Standard error carries
// CP-SAT's log with `--log` (the search log is always read, for the incumbents) and
// this program's errors.
//
// `headstart-cpsat --version` prints the OR-Tools version this build pinned and exits;
// `headstart-cpsat --check` loads the library and says whether its entry points are there.
#include <dlfcn.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "frames.hpp"

#ifndef HEADSTART_ORTOOLS_BUILD
#define HEADSTART_ORTOOLS_BUILD ""
#endif
#ifndef HEADSTART_ORTOOLS_INSTALL
#define HEADSTART_ORTOOLS_INSTALL ""
#endif
#ifndef HEADSTART_ORTOOLS_VERSION
#define HEADSTART_ORTOOLS_VERSION "unknown"
#endif

namespace {

using headstart::worker::seconds;
using headstart::worker::writeAll;
using headstart::worker::writeFrame;

bool readExactly(int fd, char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

std::string readBlock(const char* what) {
  uint32_t length = 0;
  if (!readExactly(0, reinterpret_cast<char*>(&length), 4))
    throw std::runtime_error(std::string("the ") + what + " arrived truncated");
  std::string out(length, '\0');
  if (!readExactly(0, out.data(), length))
    throw std::runtime_error(std::string("the ") + what + " arrived truncated");
  return out;
}

using NewEnv = void* (*)();
using EnvFn = void (*)(void*);
using Interruptible = void (*)(void*, const void*, int, const void*, int, void**, int*);

struct Library {
  void* handle = nullptr;
  NewEnv newEnv = nullptr;
  EnvFn destroyEnv = nullptr;
  EnvFn stopSearch = nullptr;
  Interruptible solve = nullptr;
  std::string path;
};

Library load() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("HEADSTART_ORTOOLS_LIB"); env && *env) {
    paths.push_back(env);
  } else {
    for (const char* p : {HEADSTART_ORTOOLS_BUILD, HEADSTART_ORTOOLS_INSTALL})
      if (*p && ::access(p, R_OK) == 0) paths.push_back(p);
  }
  if (paths.empty())
    throw std::runtime_error(std::string("libortools.so.9 is in neither ") +
                             HEADSTART_ORTOOLS_INSTALL + " nor " + HEADSTART_ORTOOLS_BUILD +
                             " (run make deps, or set HEADSTART_ORTOOLS_LIB)");
  Library lib;
  lib.path = paths.front();
  // Local: the library's protobuf and abseil resolve among themselves, not into this program.
  lib.handle = ::dlopen(lib.path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib.handle) throw std::runtime_error(std::string("dlopen: ") + ::dlerror());
  const auto symbol = [&](const char* name) {
    void* s = ::dlsym(lib.handle, name);
    if (!s)
      throw std::runtime_error(lib.path + " has no " + name +
                               " (another OR-Tools than the pinned one?)");
    return s;
  };
  lib.newEnv = reinterpret_cast<NewEnv>(symbol("SolveCpNewEnv"));
  lib.destroyEnv = reinterpret_cast<EnvFn>(symbol("SolveCpDestroyEnv"));
  lib.stopSearch = reinterpret_cast<EnvFn>(symbol("SolveCpStopSearch"));
  lib.solve = reinterpret_cast<Interruptible>(symbol("SolveCpInterruptible"));
  return lib;
}

// One line of CP-SAT's search log: "#12  1.23s best:456 next:[400,455] ..." (a solution) or
// "#Bound 1.50s best:456 next:[410,455] ..." (a better bound). Objectives are in the model's
// integer units; the parent scales them.
void parseLogLine(const std::string& line) {
  if (line.size() < 3 || line[0] != '#') return;
  const bool bound = line.compare(0, 6, "#Bound") == 0;
  const bool solution = std::isdigit(static_cast<unsigned char>(line[1])) != 0;
  if (!bound && !solution) return;
  const auto best = line.find("best:");
  if (best == std::string::npos) return;
  char* end = nullptr;
  const double objective = std::strtod(line.c_str() + best + 5, &end);
  if (end == line.c_str() + best + 5) return;
  double lower = -std::numeric_limits<double>::infinity();
  if (const auto next = line.find("next:[", best); next != std::string::npos) {
    char* e2 = nullptr;
    const double v = std::strtod(line.c_str() + next + 6, &e2);
    if (e2 != line.c_str() + next + 6) lower = v;
  }
  writeFrame(solution ? 1 : 2, std::vector<double>{seconds(), objective, lower});
}

int solve(bool echo) {
  const std::string model = readBlock("model");
  const std::string params = readBlock("parameters");
  Library lib = load();

  // CP-SAT writes its log to this process's standard output (std::cout, the one libstdc++):
  // a pipe read line by line here, unbuffered so that each line arrives as it is written.
  int logPipe[2];
  if (::pipe(logPipe) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::cout.flush();
  const int savedOut = ::dup(1);
  ::dup2(logPipe[1], 1);
  ::close(logPipe[1]);
  std::cout << std::unitbuf;
  std::thread reader([&] {
    std::string pending;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(logPipe[0], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      if (echo) writeAll(2, buf, static_cast<std::size_t>(n));
      pending.append(buf, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
        parseLogLine(pending.substr(0, nl));
        pending.erase(0, nl + 1);
      }
    }
  });

  void* env = lib.newEnv();
  std::atomic<bool> done{false};
  std::thread control([&] {
    while (!done.load()) {
      pollfd p{3, POLLIN, 0};
      const int ready = ::poll(&p, 1, 20);
      if (ready < 0 && errno == EINTR) continue;
      if (ready < 0 || (p.revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL))) {
        lib.stopSearch(env);  // a byte, or the parent gone
        return;
      }
    }
  });
  void* response = nullptr;
  int responseLength = 0;
  lib.solve(env, model.data(), static_cast<int>(model.size()), params.data(),
            static_cast<int>(params.size()), &response, &responseLength);
  done = true;
  control.join();
  std::cout.flush();
  ::dup2(savedOut, 1);  // closes the pipe's last write end: the reader ends
  ::close(savedOut);
  reader.join();
  ::close(logPipe[0]);
  writeFrame(3, response, static_cast<std::size_t>(responseLength));
  std::free(response);
  lib.destroyEnv(env);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  (void)headstart::worker::seconds();  // the clock starts with the program
  if (argc > 1 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("%s\n", HEADSTART_ORTOOLS_VERSION);
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "--check") == 0) {
    try {
      const Library lib = load();
      std::printf("OR-Tools %s: %s\n", HEADSTART_ORTOOLS_VERSION, lib.path.c_str());
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "headstart-cpsat: %s\n", e.what());
      return 1;
    }
  }
  const bool echo = argc > 1 && std::strcmp(argv[1], "--log") == 0;
  if (argc > 2 || (argc > 1 && !echo)) {
    std::fprintf(stderr,
                 "headstart-cpsat: headstart's CP-SAT worker (one solve per process, started by "
                 "headstart --solver cpsat); takes only --log, --version or --check\n");
    return 2;
  }
  try {
    const int rc = solve(echo);
    std::fflush(nullptr);
    ::_exit(rc);  // the library's static destructors are not ours to run
  } catch (const std::exception& e) {
    std::fprintf(stderr, "headstart-cpsat: %s\n", e.what());
    return 1;
  }
}

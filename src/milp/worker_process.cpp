#include "worker_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "headstart/core/interrupt.hpp"
#include "solvers.hpp"

namespace headstart::detail {

bool sendAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

Worker::~Worker() {
  for (int fd : {input, control, frames, errors})
    if (fd >= 0) ::close(fd);
  if (pid > 0) {
    ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

// Starts the worker; "" on success, else why not.
std::string spawn(Worker& w, const std::vector<std::string>& args, bool logToStderr) {
  int in[2], ctl[2], fr[2], er[2] = {-1, -1};
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in) != 0)
    return std::string("socketpair: ") + std::strerror(errno);
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ctl) != 0) {
    ::close(in[0]), ::close(in[1]);
    return std::string("socketpair: ") + std::strerror(errno);
  }
  if (::pipe2(fr, O_CLOEXEC) != 0 || (!logToStderr && ::pipe2(er, O_CLOEXEC) != 0)) {
    for (int fd : {in[0], in[1], ctl[0], ctl[1]}) ::close(fd);
    return std::string("pipe: ") + std::strerror(errno);
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {in[0], in[1], ctl[0], ctl[1], fr[0], fr[1], er[0], er[1]})
      if (fd >= 0) ::close(fd);
    return std::string("fork: ") + std::strerror(errno);
  }
  if (pid == 0) {
    // Only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    // The control socket is read without blocking: the flag belongs to the open file, so the
    // worker's reads see it.
    ::fcntl(ctl[1], F_SETFL, ::fcntl(ctl[1], F_GETFL) | O_NONBLOCK);
    // Copies above every target first, so that no dup2 overwrites a source still needed;
    // dup2 clears FD_CLOEXEC on its copies, and the originals close at exec.
    const int a = ::fcntl(in[1], F_DUPFD_CLOEXEC, 10), b = ::fcntl(ctl[1], F_DUPFD_CLOEXEC, 10);
    const int c = ::fcntl(fr[1], F_DUPFD_CLOEXEC, 10);
    const int out = ::fcntl(er[1] >= 0 ? er[1] : 2, F_DUPFD_CLOEXEC, 10);
    if (a < 0 || b < 0 || c < 0 || out < 0) ::_exit(126);
    ::dup2(a, 0);
    ::dup2(b, 3);
    ::dup2(c, 4);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::signal(SIGINT, SIG_IGN);  // the parent stops it through the control socket
    ::signal(SIGPIPE, SIG_DFL);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(in[1]);
  ::close(ctl[1]);
  ::close(fr[1]);
  if (er[1] >= 0) ::close(er[1]);
  w.pid = pid;
  w.input = in[0];
  w.control = ctl[0];
  w.frames = fr[0];
  w.errors = er[0];
  return "";
}

std::vector<double> readDoubles(const std::string& bytes, std::size_t offset) {
  std::vector<double> v((bytes.size() - std::min(offset, bytes.size())) / sizeof(double));
  if (!v.empty()) std::memcpy(v.data(), bytes.data() + offset, v.size() * sizeof(double));
  return v;
}

WorkerLocation locateWorker(const char* variable, const std::string& program,
                            const std::string& built, const std::string& installDir,
                            const std::string& missing, const std::string& whatToDo) {
  WorkerLocation where;
  if (const char* env = std::getenv(variable); env && *env) {
    if (::access(env, X_OK) == 0)
      where.path = env;
    else
      where.problem = fmt::format("{}={} is not an executable", variable, env);
    return where;
  }
  std::string tried;
  for (const std::string& p :
       {built, installDir.empty() ? std::string() : installDir + "/" + program}) {
    if (p.empty()) continue;
    if (::access(p.c_str(), X_OK) == 0) {
      where.path = p;
      return where;
    }
    tried += (tried.empty() ? "" : ", ") + p;
  }
  where.problem = fmt::format("{} (looked for its worker in {}): {}", missing,
                              tried.empty() ? "no folder" : tried, whatToDo);
  return where;
}

std::string workerVersion(const std::string& path) {
  Worker w;
  if (path.empty() || !spawn(w, {path, "--version"}, false).empty()) return "";
  ::close(w.input);
  w.input = -1;
  std::string out;
  char buf[256];
  for (ssize_t n; (n = ::read(w.errors, buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR);)
    if (n > 0) out.append(buf, static_cast<std::size_t>(n));
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return !out.empty() && out.size() < 40 && out.find('\n') == std::string::npos ? out : "";
}

void WorkerWatch::askStop() {
  if (stopSent_) return;
  stopSent_ = true;
  const char byte = 's';
  (void)::send(w_.control, &byte, 1, MSG_NOSIGNAL);
}

void WorkerWatch::run(const std::function<void(uint32_t, const std::string&)>& onFrame) {
  const bool budgeted = o_.killAfterSeconds >= 0.0;
  const double askAfter = o_.timeLimitSeconds + 0.05;
  const double killAfter =
      budgeted ? o_.timeLimitSeconds + o_.killAfterSeconds : o_.timeLimitSeconds * 1.5 + 10.0;
  FrameReader reader;
  std::string payload;
  char buf[1 << 16];
  double interruptedAt = 0.0;
  while (w_.frames >= 0) {
    if (interruptRequested() && !interrupted) {
      interrupted = true;
      interruptedAt = elapsed();
      askStop();
    }
    if (interrupted && !killed &&
        (interruptUrgent() || elapsed() > interruptedAt + kInterruptGraceSeconds)) {
      ::kill(w_.pid, SIGKILL);
      killed = killedForSignal = true;
    }
    if (!stopSent_ && elapsed() > askAfter) {
      limitAsked = true;
      askStop();
    }
    if (!killed && elapsed() > killAfter) {
      ::kill(w_.pid, SIGKILL);
      killed = true;
    }
    pollfd p[2] = {{w_.frames, POLLIN, 0}, {w_.errors, POLLIN, 0}};
    const int ready = ::poll(p, w_.errors >= 0 ? 2 : 1, 100);
    if (ready < 0 && errno == EINTR) continue;
    reportWhileSilent(o_, last, elapsed(), lastReport);
    if (ready <= 0) continue;
    if (w_.errors >= 0 && (p[1].revents & (POLLIN | POLLHUP))) {
      const ssize_t n = ::read(w_.errors, buf, sizeof buf);
      if (n > 0) {
        errorText.append(buf, static_cast<std::size_t>(n));
        if (errorText.size() > 8192) errorText.erase(0, errorText.size() - 8192);
      } else if (n == 0 || errno != EINTR) {
        ::close(w_.errors);
        w_.errors = -1;
      }
    }
    if (p[0].revents & (POLLIN | POLLHUP)) {
      const ssize_t n = ::read(w_.frames, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        ::close(w_.frames);
        w_.frames = -1;
        break;
      }
      reader.append(buf, static_cast<std::size_t>(n));
      uint32_t kind = 0;
      while (reader.next(kind, payload)) onFrame(kind, payload);
    }
  }
  // The rest of its messages, then its end.
  if (w_.errors >= 0) {
    ::fcntl(w_.errors, F_SETFL, O_NONBLOCK);
    for (ssize_t n; (n = ::read(w_.errors, buf, sizeof buf)) > 0;)
      errorText.append(buf, static_cast<std::size_t>(n));
  }
  while (::waitpid(w_.pid, &waitStatus, 0) < 0 && errno == EINTR) {
  }
  w_.pid = -1;
  while (!errorText.empty() && (errorText.back() == '\n' || errorText.back() == '\r'))
    errorText.pop_back();
}

std::string endedHow(int waitStatus) {
  return WIFSIGNALED(waitStatus)
             ? std::string(::strsignal(WTERMSIG(waitStatus)))
             : fmt::format("exit status {}", WIFEXITED(waitStatus) ? WEXITSTATUS(waitStatus) : -1);
}

}  // namespace headstart::detail

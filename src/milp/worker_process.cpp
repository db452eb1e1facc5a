#include "worker_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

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

}  // namespace headstart::detail

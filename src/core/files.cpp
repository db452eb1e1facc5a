#include "headstart/core/files.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"

namespace headstart {

namespace {

[[noreturn]] void cannotWrite(const std::string& path, const std::string& why) {
  throw InputError("cannot write " + path + ": " + why);
}

}  // namespace

bool writeAll(int fd, const std::string& content) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  if (path == "-") {
    if (!writeAll(STDOUT_FILENO, content)) cannotWrite("standard output", std::strerror(errno));
    return;
  }
  std::error_code ec;
  fs::path target(path);
  // A symlink is followed: the real file is replaced (or made, for a dangling link), in its
  // own folder, and the link stays.
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) cannotWrite(path, "too many levels of symbolic links");
    const fs::path to = fs::read_symlink(target, ec);
    if (ec) cannotWrite(path, "cannot resolve the symbolic link: " + ec.message());
    target = to.is_absolute() ? to : target.parent_path() / to;
  }
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && fs::is_directory(st)) cannotWrite(path, "is a folder");
  // Devices, FIFOs and sockets are written in place: renaming over them would replace, say,
  // /dev/null with a regular file.
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    // Without blocking: a FIFO with no reader yet is retried until one comes or SIGINT or
    // SIGTERM arrives; a full pipe is waited on the same way.
    int fd = -1;
    for (;;) {
      fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
      if (fd >= 0 || (errno != ENXIO && errno != EINTR)) break;
      if (interruptRequested()) cannotWrite(path, "interrupted while waiting for a reader");
      ::poll(nullptr, 0, 50);
    }
    if (fd < 0) cannotWrite(path, std::strerror(errno));
    std::size_t done = 0;
    bool ok = true;
    int err = 0;
    while (done < content.size()) {
      const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        if (interruptRequested()) {
          ok = false;
          err = EINTR;
          break;
        }
        pollfd p = {fd, POLLOUT, 0};
        ::poll(&p, 1, 200);
        continue;
      }
      ok = false;
      err = errno;
      break;
    }
    if (::close(fd) != 0 && ok) {
      ok = false;
      err = errno;
    }
    if (!ok) cannotWrite(path, err == EINTR ? "interrupted" : std::strerror(err));
    return;
  }
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) cannotWrite(path, "cannot create its folder: " + ec.message());
  }
  const std::string tmp =
      target.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) cannotWrite(path, std::strerror(errno));
  const bool ok = writeAll(fd, content) && ::fsync(fd) == 0;
  const int err = errno;
  const bool closed = ::close(fd) == 0;
  if (!ok || !closed) {
    ::unlink(tmp.c_str());
    cannotWrite(path, std::strerror(ok ? errno : err));
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const int renameErr = errno;
    ::unlink(tmp.c_str());
    cannotWrite(path, std::strerror(renameErr));
  }
}

void requireOutputNotInput(const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (output == "-" || output.empty()) return;
  std::error_code ec;
  if (!fs::exists(output, ec)) return;
  for (const std::string& input : inputs) {
    if (input.empty() || input == "-") continue;
    if (fs::equivalent(output, input, ec))
      throw InputError("--out: " + output + " is also an input (" + input +
                       "); writing it would destroy the input");
    // A folder of inputs (a CSV import, a folder of instances): none of its files either.
    if (!fs::is_directory(input, ec) || fs::is_directory(output, ec)) continue;
    int seen = 0;
    for (auto it = fs::recursive_directory_iterator(
             input, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator() && ++seen <= 100000; it.increment(ec)) {
      std::error_code e2;
      if (it->is_regular_file(e2) && fs::equivalent(output, it->path(), e2))
        throw InputError("--out: " + output + " is one of the input files of " + input + " (" +
                         it->path().string() + "); writing it would destroy the input");
    }
  }
}

void requireWritableOutput(const std::string& path, const std::string& option, bool folder) {
  namespace fs = std::filesystem;
  if (path.empty() || path == "-") return;
  const auto fail = [&](const std::string& why) {
    throw InputError(option + " " + path + ": " + why);
  };
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::exists(st)) {
    if (!folder && fs::is_directory(st)) fail("is a folder (give a file name)");
    if (folder && !fs::is_directory(st)) fail("is a file (give a folder; it is created)");
    if (::access(path.c_str(), W_OK) != 0)
      fail(std::string("cannot be written (") + std::strerror(errno) + ")");
    return;
  }
  // The nearest existing folder on the way: it must be a folder, and writable.
  fs::path up = fs::path(path).parent_path();
  while (!up.empty() && !fs::exists(up, ec)) up = up.parent_path();
  const fs::path at = up.empty() ? fs::path(".") : up;
  if (!fs::is_directory(at, ec)) fail(at.string() + " is a file, not a folder");
  if (::access(at.c_str(), W_OK | X_OK) != 0)
    fail("cannot write in " + at.string() + " (" + std::strerror(errno) + ")");
}

std::string readFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path == "-") {
    std::ostringstream buffer;
    buffer << std::cin.rdbuf();
    return buffer.str();
  }
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder, not a file");
  constexpr std::uintmax_t kMaxBytes = 2ull << 30;
  if (const auto size = fs::file_size(path, ec); !ec && size > kMaxBytes)
    throw InputError(path + ": " + std::to_string(size) +
                     " bytes exceed the 2 GiB limit for input files");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace headstart

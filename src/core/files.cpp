#include "headstart/core/files.hpp"

#include <fcntl.h>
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
  // A symlink is followed: the real file is replaced, in its own folder, and the link stays.
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    target = fs::weakly_canonical(target, ec);
    if (ec) cannotWrite(path, "cannot resolve the symbolic link: " + ec.message());
  }
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && fs::is_directory(st)) cannotWrite(path, "is a folder");
  // Devices, FIFOs and sockets are written in place: renaming over them would replace, say,
  // /dev/null with a regular file.
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) cannotWrite(path, std::strerror(errno));
    const bool ok = writeAll(fd, content);
    const int err = errno;
    if (::close(fd) != 0 || !ok) cannotWrite(path, std::strerror(ok ? errno : err));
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
  for (const std::string& input : inputs) {
    if (input.empty() || input == "-") continue;
    std::error_code ec;
    if (fs::exists(output, ec) && fs::equivalent(output, input, ec))
      throw InputError("--out: " + output + " is also an input (" + input +
                       "); writing it would destroy the input");
  }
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

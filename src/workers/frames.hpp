// What the engines' worker programs share: their clock, and the frames they write to their
// parent on file descriptor 4 (a u32 kind, a u32 byte length, the payload; the parent's reader
// is headstart::detail::FrameReader, src/milp/worker_process.hpp).
#pragma once

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace headstart::worker {

/// Seconds since its first call (each worker makes it first thing in main).
inline double seconds() {
  static const auto started = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

/// Writes all of it; throws std::runtime_error when the other end is gone.
inline void writeAll(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (w <= 0)
      throw std::runtime_error(std::string("write to the parent: ") + std::strerror(errno));
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

/// One frame to the parent (descriptor 4).
inline void writeFrame(uint32_t kind, const void* data, std::size_t size) {
  char head[8];
  const auto length = static_cast<uint32_t>(size);
  std::memcpy(head, &kind, 4);
  std::memcpy(head + 4, &length, 4);
  writeAll(4, head, 8);
  writeAll(4, static_cast<const char*>(data), size);
}

inline void writeFrame(uint32_t kind, const std::string& payload) {
  writeFrame(kind, payload.data(), payload.size());
}

inline void writeFrame(uint32_t kind, const std::vector<double>& values) {
  writeFrame(kind, values.data(), values.size() * sizeof(double));
}

}  // namespace headstart::worker

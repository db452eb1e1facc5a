// Internal: an engine's worker program run as a child process (HiGHS's and CP-SAT's workers,
// src/workers/): its channels, its start, and the frames it sends back.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace headstart::detail {

// The worker process and the three channels to it.
struct Worker {
  pid_t pid = -1;
  int input = -1;    ///< its standard input (a socket: no SIGPIPE if it is gone)
  int control = -1;  ///< its descriptor 3: a byte asks it to stop
  int frames = -1;   ///< its descriptor 4, read here
  int errors = -1;   ///< its standard output and error, read here ("" with the log on)

  Worker() = default;
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  /// Closes the channels, kills the process if it still runs, and reaps it.
  ~Worker();
};

/// Starts the program args[0] with its standard input, descriptors 3 (control) and 4
/// (frames), and its standard output and error (read here, or the parent's stderr with
/// logToStderr); "" on success, else why not. The child dies with this process.
std::string spawn(Worker& w, const std::vector<std::string>& args, bool logToStderr);

/// Sends all of `data` on a socket; false when the other end is gone.
bool sendAll(int fd, const void* data, std::size_t size);

// Frames read off the worker's pipe: (kind, payload).
class FrameReader {
 public:
  void append(const char* data, std::size_t n) { buffer_.append(data, n); }
  bool next(uint32_t& kind, std::string& payload) {
    if (buffer_.size() < 8) return false;
    uint32_t length = 0;
    std::memcpy(&kind, buffer_.data(), 4);
    std::memcpy(&length, buffer_.data() + 4, 4);
    if (buffer_.size() < 8 + static_cast<std::size_t>(length)) return false;
    payload.assign(buffer_, 8, length);
    buffer_.erase(0, 8 + static_cast<std::size_t>(length));
    return true;
  }

 private:
  std::string buffer_;
};

/// The doubles of `bytes` from `offset` on.
std::vector<double> readDoubles(const std::string& bytes, std::size_t offset);

}  // namespace headstart::detail

// Internal: an engine's worker program run as a child process (HiGHS's and CP-SAT's workers,
// src/workers/): its channels, its start, and the frames it sends back.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "headstart/milp/solve_types.hpp"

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

/// Where an engine's worker program is, or why it is not there.
struct WorkerLocation {
  std::string path;     ///< "" when not found
  std::string problem;  ///< why not ("" when found)
};

/// The program named by the environment variable `variable` when it is set (an error when it
/// is not executable), else the build's own copy `built` while it is there, else
/// `installDir`/`program`. Not found: "`missing` (looked for its worker in FOLDERS):
/// `whatToDo`".
WorkerLocation locateWorker(const char* variable, const std::string& program,
                            const std::string& built, const std::string& installDir,
                            const std::string& missing, const std::string& whatToDo);

/// The one line the worker at `path` prints for `--version` ("" when it does not run).
std::string workerVersion(const std::string& path);

/// A worker's solve watched from this process: its frames handed on as they arrive, a stop
/// asked on an interrupt (the process killed kInterruptGraceSeconds later, or at once on a
/// second signal, where it has not ended), at the time limit (0.05 s past it, on the clock started
/// at `t0`) or by the frame handler, the process killed past the budget's kill margin
/// (SolverOptions::killAfterSeconds; half the limit plus 10 s without one), progress reported
/// with the last figures while it is silent, its output kept, and the process reaped.
class WorkerWatch {
 public:
  using Clock = std::chrono::steady_clock;
  WorkerWatch(Worker& worker, const SolverOptions& options, Clock::time_point t0)
      : w_(worker), o_(options), t0_(t0) {}
  /// Seconds on the watch's clock.
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  /// Sends the stop byte once.
  void askStop();
  /// Until the worker closes its frames, each (kind, payload) to onFrame; then its exit.
  void run(const std::function<void(uint32_t, const std::string&)>& onFrame);

  ProgressEvent last;       ///< the latest figures, kept up to date by the frame handler
  double lastReport = 0.0;  ///< when progress was last reported
  bool limitAsked = false, interrupted = false, killed = false;
  /// Killed because it had not stopped kInterruptGraceSeconds after a signal's stop (or at a
  /// second signal): the solve was interrupted, its last streamed incumbent its result.
  bool killedForSignal = false;
  std::string errorText;  ///< the last 8 KiB of its standard output and error
  int waitStatus = 0;     ///< waitpid's status

 private:
  Worker& w_;
  const SolverOptions& o_;
  Clock::time_point t0_;
  bool stopSent_ = false;
};

/// "Killed" or "exit status 3": how a reaped worker ended.
std::string endedHow(int waitStatus);

}  // namespace headstart::detail

// A progress bar with an estimate of the time left on a terminal; plain lines otherwise.
#pragma once

#include <chrono>
#include <string>

namespace headstart {

class Progress {
 public:
  Progress(std::string label, long total);
  ~Progress();
  /// Marks `done` of `total` items as finished (monotone).
  void update(long done);
  void finish();

 private:
  std::string label_;
  long total_;
  long done_ = 0;
  bool tty_;
  bool finished_ = false;
  int lastDecile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace headstart

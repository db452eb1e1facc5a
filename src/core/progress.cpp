#include "headstart/core/progress.hpp"

#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <cstdio>

namespace headstart {

Progress::Progress(std::string label, long total)
    : label_(std::move(label)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  finish();
}

void Progress::update(long done) {
  done_ = done;
  // Progress is information: quiet (--quiet, --log-level warn and above) silences it too.
  if (!spdlog::should_log(spdlog::level::info)) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double doneD = static_cast<double>(done_), totalD = static_cast<double>(total_);
  const double share = total_ > 0 ? doneD / totalD : 1.0;
  const double left = done_ > 0 ? elapsed * (totalD - doneD) / doneD : 0.0;
  if (tty_) {
    const int width = 30;
    const int filled = static_cast<int>(share * width);
    std::fprintf(stderr, "\r%s [%s%s] %ld/%ld  %.0f s elapsed, about %.0f s left ", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done_,
                 total_, elapsed, left);
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(share * 10);
    if (decile != lastDecile_) {
      lastDecile_ = decile;
      std::fprintf(stderr, "%s: %ld/%ld done, %.0f s elapsed, about %.0f s left\n", label_.c_str(),
                   done_, total_, elapsed, left);
    }
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_ && done_ > 0 && spdlog::should_log(spdlog::level::info)) std::fprintf(stderr, "\n");
}

}  // namespace headstart

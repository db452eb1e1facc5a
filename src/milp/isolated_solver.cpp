// A solver backend behind a process boundary: the solve runs in a forked child that sends
// its result back through a pipe. CBC 2.10.8 can crash (a segfault in
// CglPreProcess::postProcess when the time limit ends a large solve at the root with a MIP
// start); here such a crash becomes an `error` status with a message, never a dead program.
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "headstart/core/bytes.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "solvers.hpp"

namespace headstart::detail {

namespace {

// The result as bytes: fixed fields, then vectors and strings with their lengths.
std::string encode(const SolveResult& r) {
  ByteWriter w;
  w.put(static_cast<int>(r.status));
  w.put(r.objective);
  w.put(r.bound);
  w.put(r.gap);
  w.put(r.nodes);
  w.put(r.seconds);
  w.put(r.secondsToFirst);
  w.put(r.secondsToBest);
  w.put(r.secondsToProof);
  w.put(r.trajectory.size());
  for (const auto& e : r.trajectory) {
    w.put(e.seconds);
    w.put(e.objective);
    w.put(e.bound);
  }
  w.put(r.solution.size());
  for (double v : r.solution) w.put(v);
  w.put(r.startGiven);
  w.put(static_cast<int>(r.startAccepted ? (*r.startAccepted ? 1 : 0) : -1));
  w.put(r.startNote);
  w.put(r.message);
  w.put(r.stoppedByGap);
  return w.bytes;
}

SolveResult decode(const std::string& bytes) {
  ByteReader rd(bytes);
  SolveResult r;
  int status = 0, accepted = -1;
  rd.get(status);
  r.status = static_cast<SolveStatus>(status);
  rd.get(r.objective);
  rd.get(r.bound);
  rd.get(r.gap);
  rd.get(r.nodes);
  rd.get(r.seconds);
  rd.get(r.secondsToFirst);
  rd.get(r.secondsToBest);
  rd.get(r.secondsToProof);
  std::size_t n = 0;
  rd.get(n);
  r.trajectory.resize(n);
  for (auto& e : r.trajectory) {
    rd.get(e.seconds);
    rd.get(e.objective);
    rd.get(e.bound);
  }
  rd.get(n);
  r.solution.resize(n);
  for (double& v : r.solution) rd.get(v);
  rd.get(r.startGiven);
  rd.get(accepted);
  if (accepted >= 0) r.startAccepted = accepted == 1;
  rd.get(r.startNote);
  rd.get(r.message);
  rd.get(r.stoppedByGap);
  return r;
}

class IsolatedSolver : public MilpSolver {
 public:
  explicit IsolatedSolver(std::unique_ptr<MilpSolver> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }

  SolveResult solve(const MilpModel& model, const SolverOptions& options,
                    const MilpStart* start) override {
    const auto t0 = std::chrono::steady_clock::now();
    int fds[2], evs[2] = {-1, -1};
    if (::pipe(fds) != 0) return inner_->solve(model, options, start);  // no isolation then
    // Incumbent and progress events travel on a second pipe, as they happen, to the
    // caller's callbacks: five doubles each, (kind, seconds, objective, bound, nodes), kind 0
    // an incumbent, 1 a progress report, 2 an incumbent's column values (then the count in
    // place of the seconds, and that many doubles after the five). Solutions always travel
    // where the solver can give them: a child killed past its time limit leaves its best.
    const bool events = true;
    if (events && ::pipe(evs) != 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return inner_->solve(model, options, start);
    }
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (int fd : {fds[0], fds[1], evs[0], evs[1]})
        if (fd >= 0) ::close(fd);
      return inner_->solve(model, options, start);
    }
    if (pid == 0) {
      ::close(fds[0]);
      if (evs[0] >= 0) ::close(evs[0]);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // a killed parent takes its solve along
      // A SIGINT from the parent (its interrupt, or its callback asking to stop) only
      // records, whatever the parent's own handlers are (an embedding program may have none).
      installWorkerInterruptHandlers();
      SolverOptions childOptions = options;
      if (evs[1] >= 0) {
        const int ev = evs[1];
        childOptions.onIncumbent = [ev](const IncumbentEvent& e) {
          const double v[5] = {0.0, e.seconds, e.objective, e.bound, 0.0};
          (void)writeAll(ev, std::string(reinterpret_cast<const char*>(v), sizeof v));
          return true;  // the parent decides, and stops the child by SIGINT
        };
        if (options.onProgress)
          childOptions.onProgress = [ev](const ProgressEvent& e) {
            const double v[5] = {1.0, e.seconds, e.objective, e.bound, e.nodes};
            (void)writeAll(ev, std::string(reinterpret_cast<const char*>(v), sizeof v));
          };
        childOptions.onSolution = [ev](const std::vector<double>& x) {
          const double v[5] = {2.0, static_cast<double>(x.size()), 0.0, 0.0, 0.0};
          std::string msg(reinterpret_cast<const char*>(v), sizeof v);
          msg.append(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(double));
          (void)writeAll(ev, msg);
        };
      }
      int rc = 0;
      try {
        rc = writeAll(fds[1], encode(inner_->solve(model, childOptions, start))) ? 0 : 3;
      } catch (const std::exception& e) {
        SolveResult r;
        r.status = SolveStatus::Error;
        r.message = e.what();
        rc = writeAll(fds[1], encode(r)) ? 0 : 3;
      }
      std::fflush(nullptr);
      ::_exit(rc);
    }
    ::close(fds[1]);
    if (evs[1] >= 0) ::close(evs[1]);
    std::string bytes, pending;
    // The last figures heard, for the reports made while the solver is silent.
    ProgressEvent last;
    double lastReport = 0.0;
    char buf[1 << 16];
    bool forwarded = false, killed = false, stopAsked = false, limitAsked = false;
    // A user's signal is passed on as SIGINT; a child still running kInterruptGraceSeconds
    // later (CBC in its root LP or cuts looks at no flag), or at a second signal, is killed,
    // and its last streamed incumbent is the result.
    bool killedForSignal = false;
    double forwardedAt = kInf;
    // The incumbents heard and the last solution streamed: what a killed child leaves.
    std::vector<IncumbentEvent> heard;
    std::vector<double> lastSolution;
    // A child still running at its time limit is asked to stop (SIGINT), and killed when it
    // outlives the limit by killAfterSeconds: the solver overshoots (CBC by about a quarter
    // at 20 x 100, more in its root LP and cuts, where it looks at no clock) and a child can
    // also hang (a forked process that inherited a broken thread pool).
    const bool budgeted = options.killAfterSeconds >= 0.0;
    const double askAfter = budgeted ? options.timeLimitSeconds + 0.05 : kInf;
    const double killAfter = budgeted ? options.timeLimitSeconds + options.killAfterSeconds
                                      : options.timeLimitSeconds * 1.5 + 10.0;
    // Passes the complete events read so far to the callback; closes the pipe at its end.
    const auto readEvents = [&] {
      const ssize_t n = ::read(evs[0], buf, sizeof buf);
      if (n > 0) {
        pending.append(buf, static_cast<std::size_t>(n));
        constexpr std::size_t kEvent = 5 * sizeof(double);
        std::size_t used = 0;
        for (; used + kEvent <= pending.size(); used += kEvent) {
          double v[5];
          std::memcpy(v, pending.data() + used, kEvent);
          if (v[0] == 2.0) {
            const auto count = static_cast<std::size_t>(v[1]);
            if (used + kEvent + count * sizeof(double) > pending.size()) break;  // not all here
            lastSolution.resize(count);
            std::memcpy(lastSolution.data(), pending.data() + used + kEvent,
                        count * sizeof(double));
            used += count * sizeof(double);
            continue;
          }
          if (v[0] == 0.0) {
            heard.push_back({v[1], v[2], v[3]});
            last.objective = v[2];
            if (std::isfinite(v[3])) last.bound = std::max(last.bound, v[3]);
            if (options.onIncumbent && !stopAsked && !options.onIncumbent({v[1], v[2], v[3]})) {
              stopAsked = true;
              ::kill(pid, SIGINT);
            }
          } else {
            last = {v[1], v[2], v[3], v[4]};
            lastReport = v[1];
            if (options.onProgress) options.onProgress(last);
          }
        }
        pending.erase(0, used);
      } else if (n == 0 || errno != EINTR) {
        ::close(evs[0]);
        evs[0] = -1;
      }
    };
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    for (;;) {
      // A signal that reached only this process is passed on, so the solve stops cleanly.
      if (interruptRequested() && !forwarded) {
        ::kill(pid, SIGINT);
        forwarded = true;
        forwardedAt = elapsed();
      }
      if (forwarded && !killed &&
          (interruptUrgent() || elapsed() > forwardedAt + kInterruptGraceSeconds)) {
        ::kill(pid, SIGKILL);
        killed = killedForSignal = true;
      }
      if (!limitAsked && !forwarded && elapsed() > askAfter) {
        ::kill(pid, SIGINT);
        limitAsked = true;
      }
      if (!killed && elapsed() > killAfter) {
        ::kill(pid, SIGKILL);
        killed = true;
      }
      pollfd p[2] = {{fds[0], POLLIN, 0}, {evs[0], POLLIN, 0}};
      const int ready = ::poll(p, evs[0] >= 0 ? 2 : 1, 200);
      if (ready < 0 && errno == EINTR) continue;
      // A solver silent for a whole interval (CBC in its root cuts sends nothing) still gets
      // its line, with the last figures heard and the time now.
      reportWhileSilent(options, last, elapsed(), lastReport);
      if (ready <= 0) continue;
      if (evs[0] >= 0 && (p[1].revents & (POLLIN | POLLHUP))) readEvents();
      if (!(p[0].revents & (POLLIN | POLLHUP))) continue;
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      bytes.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fds[0]);
    // Events written just before the result (already in the pipe: the child writes them
    // before its result); without blocking, in case another process holds the write end.
    if (evs[0] >= 0) ::fcntl(evs[0], F_SETFL, O_NONBLOCK);
    while (evs[0] >= 0) readEvents();
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      try {
        SolveResult r = decode(bytes);
        if (stopAsked && r.status == SolveStatus::Interrupted) {
          // The child stopped because the callback asked, not because of a user's signal.
          r.stoppedByCallback = true;
          r.status = r.solution.empty() ? SolveStatus::NoSolution : SolveStatus::Feasible;
          r.message = "stopped by the incumbent callback";
        } else if (limitAsked && !forwarded && !interruptRequested() &&
                   r.status == SolveStatus::Interrupted) {
          // Asked to stop at its time limit: a time limit, not a user's signal.
          r.status = r.solution.empty() ? SolveStatus::NoSolution : SolveStatus::Feasible;
          r.message = fmt::format(
              "the {} solver ran past its time limit of {:.2f} s and was "
              "stopped",
              inner_->name(), options.timeLimitSeconds);
        }
        return r;
      } catch (const std::exception&) {
      }
    }
    SolveResult r;
    r.status = SolveStatus::Error;
    r.startGiven = start && !start->empty();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.startGiven) r.startNote = "unknown (the solver process ended without a result)";
    if (killedForSignal) {
      // Stopped for the user's signal: interrupted, with the last incumbent it streamed.
      r.killed = true;
      r.status = SolveStatus::Interrupted;
      r.trajectory = heard;
      r.bound = last.bound;
      if (lastSolution.size() == model.columns.size()) {
        r.solution = lastSolution;
        r.objective = model.objectiveValue(r.solution);
        if (std::isfinite(r.bound))
          r.gap = std::max(0.0, (r.objective - r.bound) / std::max(1e-9, std::abs(r.objective)));
      }
      r.message = fmt::format(
          "interrupted: the {} solver process did not stop within {:.0f} s of the signal and "
          "was killed{}",
          inner_->name(), kInterruptGraceSeconds,
          r.solution.empty() ? " (no incumbent of its own)" : "; its last incumbent is kept");
      finishTimes(r);
      return r;
    }
    if (killed && budgeted) {
      // Killed at the budget's end: a time limit, and its best streamed solution the result.
      r.killed = true;
      r.trajectory = heard;
      r.bound = last.bound;
      if (lastSolution.size() == model.columns.size()) {
        r.solution = lastSolution;
        r.objective = model.objectiveValue(r.solution);
        r.status = SolveStatus::Feasible;
        if (std::isfinite(r.bound))
          r.gap = std::max(0.0, (r.objective - r.bound) / std::max(1e-9, std::abs(r.objective)));
      } else {
        r.status = SolveStatus::NoSolution;
      }
      r.message = fmt::format(
          "the {} solver process did not stop at its time limit of {:.2f} s and was killed "
          "after {:.2f} s{}",
          inner_->name(), options.timeLimitSeconds, r.seconds,
          r.solution.empty() ? " (no incumbent of its own)" : "; its last incumbent is kept");
      finishTimes(r);
      return r;
    }
    // A crash shows as a signal, or as an exit status where a sanitizer caught it.
    const std::string how =
        WIFSIGNALED(status)
            ? std::string(::strsignal(WTERMSIG(status)))
            : fmt::format("exit status {}", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    r.message = killed ? fmt::format(
                             "the {} solver process outlived its time limit of {} s by more than "
                             "half and was killed after {:.1f} s",
                             inner_->name(), options.timeLimitSeconds, r.seconds)
                       : fmt::format(
                             "the {} solver process ended without a result ({}): a crash inside "
                             "the solver library; a shorter or longer time limit, or "
                             "--formulation paper, may avoid it",
                             inner_->name(), how);
    return r;
  }

 private:
  std::unique_ptr<MilpSolver> inner_;
};

}  // namespace

std::unique_ptr<MilpSolver> isolated(std::unique_ptr<MilpSolver> inner) {
  return std::make_unique<IsolatedSolver>(std::move(inner));
}

}  // namespace headstart::detail

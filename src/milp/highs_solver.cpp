// HiGHS backend: native HiGHS (highsbox's libhighs.so from PyPI, pinned in deps/engines.txt)
// run by headstart's worker program (src/workers/highs_worker.cpp, `headstart-highs`) in a
// process of its own, one process per solve, so that a crash inside HiGHS is an error naming
// it. The model goes to the worker as binary arrays on its standard input; incumbents,
// progress and the result come back as frames on a pipe (the worker's file descriptor 4); a
// byte on a control socket (its descriptor 3) asks it to stop. The worker is a child of this
// process, so the time limit, the kill past it and the interrupts are handled here, as the
// isolated solver handles them for CBC and GLPK: a worker killed past its limit leaves its
// last incumbent.
#include <fmt/format.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "headstart/core/interrupt.hpp"
#include "solvers.hpp"
#include "worker_process.hpp"

#ifndef HEADSTART_HIGHS_WORKER_BUILD
#define HEADSTART_HIGHS_WORKER_BUILD ""
#endif
#ifndef HEADSTART_WORKER_INSTALL_DIR
#define HEADSTART_WORKER_INSTALL_DIR ""
#endif

namespace headstart {

namespace {

using Clock = std::chrono::steady_clock;
using detail::finishTimes;
using detail::readDoubles;
using detail::sendAll;
using detail::spawn;
using detail::Worker;
using detail::WorkerWatch;

// Looked up at each solve (a few file checks): HEADSTART_HIGHS_WORKER may change.
detail::WorkerLocation locate() {
  return detail::locateWorker(
      "HEADSTART_HIGHS_WORKER", "headstart-highs", HEADSTART_HIGHS_WORKER_BUILD,
      HEADSTART_WORKER_INSTALL_DIR, "--solver highs needs native HiGHS, which this build left out",
      "run make deps (it fetches the highsbox wheel pinned in deps/engines.txt into "
      "deps/engines/highs) and build again, or set HEADSTART_HIGHS_WORKER to a headstart-highs "
      "program");
}

template <class T>
void appendArray(std::string& out, const std::vector<T>& v) {
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// The request: the settings line, then the model's arrays and the start.
std::string encodeRequest(const MilpModel& m, const SolverOptions& o, const MilpStart* start) {
  const std::size_t n = m.columns.size(), rows = m.rows.size();
  std::vector<double> cost(n), lower(n), upper(n), rowLower(rows), rowUpper(rows), values;
  std::vector<int32_t> integer(n), starts{0}, indices;
  values.reserve(m.numNonzeros());
  indices.reserve(m.numNonzeros());
  for (std::size_t c = 0; c < n; ++c) {
    cost[c] = m.columns[c].objective;
    lower[c] = m.columns[c].lower;
    upper[c] = m.columns[c].upper;
    integer[c] = m.columns[c].integer ? 1 : 0;
  }
  for (std::size_t r = 0; r < rows; ++r) {
    rowLower[r] = m.rows[r].lower;
    rowUpper[r] = m.rows[r].upper;
    indices.insert(indices.end(), m.rows[r].columns.begin(), m.rows[r].columns.end());
    values.insert(values.end(), m.rows[r].coefficients.begin(), m.rows[r].coefficients.end());
    starts.push_back(static_cast<int32_t>(indices.size()));
  }
  // A start of every column goes as a dense vector, else as sparse entries (HiGHS completes
  // a partial one by solving the LP with its integer values fixed).
  std::vector<double> dense;
  std::vector<int32_t> sparseIndex;
  std::vector<double> sparseValue;
  std::string kind = "none";
  if (start && !start->empty()) {
    std::vector<char> given(n, 0);
    dense.assign(n, 0.0);
    for (auto [c, v] : *start) {
      if (c < 0 || static_cast<std::size_t>(c) >= n) continue;
      given[c] = 1;
      dense[c] = v;
      sparseIndex.push_back(c);
      sparseValue.push_back(v);
    }
    const bool complete = std::all_of(given.begin(), given.end(), [](char g) { return g; });
    kind = complete ? "dense" : "sparse";
  }
  const nlohmann::json settings = {
      {"numCols", n},
      {"numRows", rows},
      {"nnz", indices.size()},
      {"timeLimit", o.timeLimitSeconds},
      {"seed", o.seed},
      {"nodeLimit", o.nodeLimit},
      {"relativeGap", o.relativeGap},
      {"cutoff", std::isfinite(o.cutoff) ? nlohmann::json(o.cutoff) : nlohmann::json(nullptr)},
      {"presolve", o.preprocess},
      {"log", o.logLevel},
      {"progressInterval", o.onProgress ? o.progressIntervalSeconds : 0.0},
      {"threads", std::max(1, o.threads)},
      {"start", kind},
      {"startCount", sparseIndex.size()},
  };
  std::string out = settings.dump() + "\n";
  appendArray(out, cost);
  appendArray(out, lower);
  appendArray(out, upper);
  appendArray(out, integer);
  appendArray(out, rowLower);
  appendArray(out, rowUpper);
  appendArray(out, starts);
  appendArray(out, indices);
  appendArray(out, values);
  if (kind == "dense") appendArray(out, dense);
  if (kind == "sparse") {
    appendArray(out, sparseIndex);
    appendArray(out, sparseValue);
  }
  return out;
}

class HighsSolverBackend : public MilpSolver {
 public:
  std::string name() const override { return "highs"; }

  SolveResult solve(const MilpModel& m, const SolverOptions& options,
                    const MilpStart* start) override {
    const auto t0 = Clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
    SolveResult result;
    result.startGiven = start && !start->empty();
    const detail::WorkerLocation s = locate();
    if (!s.problem.empty()) {
      result.status = SolveStatus::Error;
      result.message = s.problem;
      return result;
    }
    if (!options.branching.empty()) {
      result.status = SolveStatus::Error;
      result.message =
          "HiGHS takes no branching priorities (they are CBC's: --proof-branching needs "
          "--solver cbc)";
      return result;
    }
    std::string request = encodeRequest(m, options, start);
    Worker w;
    if (const std::string why = spawn(w, {s.path}, options.logLevel > 0); !why.empty()) {
      result.status = SolveStatus::Error;
      result.message = "cannot start the HiGHS worker: " + why;
      return result;
    }
    // The model goes first (the worker reads all of it before it writes anything back).
    const bool sent = sendAll(w.input, request.data(), request.size());
    ::close(w.input);
    w.input = -1;
    request = std::string();

    WorkerWatch watch(w, options, t0);
    bool callbackAsked = false;
    nlohmann::json final;
    std::vector<double> finalSolution, lastSolution;
    ProgressEvent& last = watch.last;
    const auto handle = [&](uint32_t kind, const std::string& p) {
      if (kind == 1 && p.size() >= 24) {
        const std::vector<double> v = readDoubles(p, 0);
        std::vector<double> x(v.begin() + 3, v.end());
        if (x.size() != m.columns.size()) return;
        const double objective = m.objectiveValue(x);
        if (!result.trajectory.empty() && objective >= result.trajectory.back().objective - 1e-9)
          return;
        result.trajectory.push_back({elapsed(), objective, v[2]});
        last.objective = objective;
        if (std::isfinite(v[2])) last.bound = std::max(last.bound, v[2]);
        lastSolution = x;
        if (options.onSolution) options.onSolution(x);
        if (options.onIncumbent && !callbackAsked &&
            !options.onIncumbent(result.trajectory.back())) {
          callbackAsked = true;
          watch.askStop();
        }
      } else if (kind == 2 && p.size() >= 32) {
        const std::vector<double> v = readDoubles(p, 0);
        last = {elapsed(), last.objective, std::max(last.bound, v[2]), v[3]};
        watch.lastReport = last.seconds;
        if (options.onProgress) options.onProgress(last);
      } else if (kind == 3) {
        try {
          final = nlohmann::json::parse(p);
        } catch (const std::exception&) {
          final = {{"error", "the worker's result is not JSON"}};
        }
      } else if (kind == 4) {
        finalSolution = readDoubles(p, 0);
      }
    };
    watch.run(handle);
    const bool killed = watch.killed, interrupted = watch.interrupted;
    const bool limitAsked = watch.limitAsked;
    std::string& errorText = watch.errorText;
    const int status = watch.waitStatus;
    result.seconds = elapsed();
    finishTimes(result);
    if (killed || final.is_null() || final.contains("error")) {
      // Killed past its limit, or it died: its last incumbent, if any, is the result.
      result.bound = last.bound;
      if (!lastSolution.empty()) {
        result.solution = lastSolution;
        result.objective = m.objectiveValue(lastSolution);
      }
      if (watch.killedForSignal) {
        result.killed = true;
        result.status = SolveStatus::Interrupted;
        result.message = fmt::format(
            "interrupted: the HiGHS worker did not stop within {:.0f} s of the signal and was "
            "killed{}",
            kInterruptGraceSeconds,
            result.solution.empty() ? " (no incumbent of its own)"
                                    : "; its last incumbent is kept");
      } else if (killed && options.killAfterSeconds >= 0.0) {
        result.killed = true;
        result.status = result.solution.empty() ? SolveStatus::NoSolution : SolveStatus::Feasible;
        result.message = fmt::format(
            "the HiGHS worker did not stop at its time limit of {:.2f} s and was killed after "
            "{:.2f} s{}",
            options.timeLimitSeconds, result.seconds,
            result.solution.empty() ? " (no incumbent of its own)"
                                    : "; its last incumbent is kept");
      } else {
        result.status = SolveStatus::Error;
        const std::string how = detail::endedHow(status);
        std::string detail = final.is_object() && final.contains("error")
                                 ? final["error"].get<std::string>()
                                 : errorText;
        if (const auto nl = detail.find('\n'); nl != std::string::npos && nl > 0)
          detail = detail.substr(0, nl);
        result.message = fmt::format("the HiGHS worker ended without a result ({}{}){}", how,
                                     sent ? "" : ", the model could not be sent",
                                     detail.empty() ? "" : ": " + detail);
        if (!result.solution.empty()) {
          result.status = SolveStatus::Feasible;
          result.message += "; its last incumbent is kept";
        }
      }
      if (!result.solution.empty() && std::isfinite(result.bound))
        result.gap = std::max(
            0.0, (result.objective - result.bound) / std::max(1e-9, std::abs(result.objective)));
      if (result.startGiven) result.startNote = "unknown (the HiGHS worker ended without a result)";
      return result;
    }
    const auto number = [&](const char* key, double otherwise) {
      const auto it = final.find(key);
      return it != final.end() && it->is_number() ? it->get<double>() : otherwise;
    };
    const int modelStatus = static_cast<int>(number("status", 15));
    if (finalSolution.size() == m.columns.size()) {
      result.solution = finalSolution;
      result.objective = m.objectiveValue(finalSolution);
      if (result.trajectory.empty() ||
          result.objective < result.trajectory.back().objective - 1e-9) {
        // A solution found where no callback saw it (presolve, or the start itself).
        result.trajectory.push_back({result.seconds, result.objective, number("bound", -kInf)});
        finishTimes(result);
      }
    }
    const bool have = !result.solution.empty();
    result.startupSeconds = std::max(0.0, result.seconds - number("runTime", result.seconds));
    result.nodes = static_cast<long long>(number("nodes", 0));
    result.bound = number("bound", -kInf);
    if (!std::isfinite(result.bound)) result.bound = last.bound;
    const double absGap = 1e-6;
    switch (modelStatus) {
      case 7:  // optimal (within mip_rel_gap / mip_abs_gap)
        if (have && options.relativeGap > 0 &&
            result.objective - result.bound >
                std::max(absGap, 1e-9 * std::max(1.0, std::abs(result.objective)))) {
          result.status = SolveStatus::Feasible;
          result.stoppedByGap = true;
          result.message = fmt::format("stopped within the relative gap {}", options.relativeGap);
        } else if (have) {
          result.status = SolveStatus::Optimal;
          result.bound = std::min(result.bound, result.objective);
          result.secondsToProof = result.seconds;
        } else {
          result.status = SolveStatus::Error;
          result.message = "HiGHS said optimal without a solution";
        }
        break;
      case 8:  // infeasible (under the cutoff, with one)
      case 9:  // infeasible or unbounded: the formulations are bounded below
        result.status = SolveStatus::Infeasible;
        if (std::isfinite(options.cutoff))
          result.message = fmt::format("no solution better than the cutoff {:.6g}", options.cutoff);
        break;
      case 17:  // interrupted: by the control socket
        if (callbackAsked) {
          result.stoppedByCallback = true;
          result.status = have ? SolveStatus::Feasible : SolveStatus::NoSolution;
          result.message = "stopped by the incumbent callback";
        } else if (interrupted || interruptRequested()) {
          result.status = SolveStatus::Interrupted;
        } else {
          result.status = have ? SolveStatus::Feasible : SolveStatus::NoSolution;
          if (limitAsked)
            result.message =
                fmt::format("the HiGHS worker ran past its time limit of {:.2f} s and was stopped",
                            options.timeLimitSeconds);
        }
        break;
      case 11:  // objective bound
      case 12:  // objective target
      case 13:  // time limit
      case 14:  // iteration limit
      case 16:  // solution limit: the node limit among them
        result.status = have ? SolveStatus::Feasible : SolveStatus::NoSolution;
        break;
      default:
        result.status = SolveStatus::Error;
        result.message = fmt::format("HiGHS ended with model status {}", modelStatus);
        break;
    }
    if (have && std::isfinite(result.bound))
      result.gap = std::max(
          0.0, (result.objective - result.bound) / std::max(1e-9, std::abs(result.objective)));
    if (result.startGiven) noteStart(m, *start, final, result);
    return result;
  }

 private:
  // What HiGHS's log said of the start (the worker reads it): "MIP start solution is
  // feasible" (a complete start, or a partial one it completed by a small MIP or LP over the
  // columns the start leaves free), or nothing (it could not use it).
  static void noteStart(const MilpModel& m, const MilpStart& start, const nlohmann::json& final,
                        SolveResult& r) {
    const std::size_t n = m.columns.size();
    std::vector<double> x(n, 0.0);
    std::vector<char> given(n, 0);
    for (auto [c, v] : start)
      if (c >= 0 && static_cast<std::size_t>(c) < n) x[c] = v, given[c] = 1;
    const bool complete = std::all_of(given.begin(), given.end(), [](char g) { return g; });
    const auto flag = [&final](const char* key) {
      const auto it = final.find(key);
      return it != final.end() && it->is_boolean() && it->get<bool>();
    };
    const bool accepted = flag("startAccepted"), completed = flag("startCompleting");
    r.startAccepted = accepted;
    if (accepted) {
      const auto cost = final.find("startCost");
      const double value = cost != final.end() && cost->is_number() ? cost->get<double>() : kInf;
      r.startNote = complete && !completed
                        ? fmt::format("HiGHS accepted the start (cost {:.6g})", value)
                        : fmt::format("HiGHS completed the {} start into a solution (cost {:.6g})",
                                      complete ? "infeasible" : "partial", value);
      // The start is the first incumbent, dated at the first one HiGHS reported.
      if (std::isfinite(value) &&
          (r.trajectory.empty() || r.trajectory.front().objective > value + 1e-6))
        r.trajectory.insert(
            r.trajectory.begin(),
            {r.trajectory.empty() ? r.seconds : r.trajectory.front().seconds, value, -kInf});
      finishTimes(r);
    } else if (const auto [worst, where] = m.worstViolation(x); complete && worst > 1e-6) {
      r.startNote = "HiGHS could not use the start: it violates " + where +
                    " and no solution has its integer values";
    } else {
      r.startNote = complete ? "HiGHS did not take the start (not better than the cutoff?)"
                             : "HiGHS could not complete the partial start";
    }
  }
};

}  // namespace

std::string highsWorkerPath() {
  return locate().path;
}

std::string highsUnavailable() {
  return locate().problem;
}

std::string highsVersion() {
  static std::once_flag once;
  static std::string version;
  std::call_once(once, [] { version = detail::workerVersion(locate().path); });
  return version;
}

namespace detail {
std::unique_ptr<MilpSolver> makeHighsSolver() {
  return std::make_unique<HighsSolverBackend>();
}
}  // namespace detail

}  // namespace headstart

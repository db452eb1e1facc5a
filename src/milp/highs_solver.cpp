// HiGHS backend. HiGHS is not a Debian 12 package; its WebAssembly build from the npm registry
// (package `highs`, installed into tools/highs by scripts/install-deps.sh) is run by Node in a
// worker process of its own (tools/highs/worker.mjs), one process per solve. The model goes
// to the worker as binary arrays on its standard input; incumbents, progress and the result
// come back as frames on a pipe (the worker's file descriptor 4); a byte on a control socket
// (its descriptor 3) asks it to stop. The worker is a child of this process, so the time
// limit, the kill past it and the interrupts are handled here, as the isolated solver handles
// them for CBC and GLPK: a worker killed past its limit leaves its last incumbent.
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "headstart/core/interrupt.hpp"
#include "solvers.hpp"

#ifndef HEADSTART_SOURCE_HIGHS_DIR
#define HEADSTART_SOURCE_HIGHS_DIR ""
#endif
#ifndef HEADSTART_INSTALL_HIGHS_DIR
#define HEADSTART_INSTALL_HIGHS_DIR ""
#endif

namespace headstart {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
using detail::finishTimes;
using detail::reportWhileSilent;

// Where the worker and its node_modules are, or why they are not there.
struct HighsSetup {
  std::string node;     ///< the Node executable ("" when not found)
  std::string worker;   ///< tools/highs/worker.mjs or its installed copy ("" when not found)
  std::string problem;  ///< why HiGHS cannot run ("" when it can)
};

std::string findOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string all = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t from = 0;
  while (from <= all.size()) {
    const std::size_t to = std::min(all.find(':', from), all.size());
    const fs::path p = fs::path(all.substr(from, to - from)) / name;
    if (to > from && ::access(p.c_str(), X_OK) == 0) return p.string();
    from = to + 1;
  }
  return "";
}

HighsSetup locate() {
  HighsSetup s;
  if (const char* env = std::getenv("HEADSTART_NODE"); env && *env) {
    if (::access(env, X_OK) == 0)
      s.node = env;
    else
      s.problem = fmt::format("HEADSTART_NODE={} is not an executable", env);
  } else {
    s.node = findOnPath("node");
    if (s.node.empty()) s.node = findOnPath("nodejs");
    if (s.node.empty())
      s.problem =
          "--solver highs needs Node.js (18 or newer), which is not on PATH: install it "
          "(Debian: apt-get install nodejs npm, or make deps) or set HEADSTART_NODE";
  }
  std::vector<std::string> dirs, tried;
  if (const char* env = std::getenv("HEADSTART_HIGHS_DIR"); env && *env) dirs.push_back(env);
  for (const char* d : {HEADSTART_SOURCE_HIGHS_DIR, HEADSTART_INSTALL_HIGHS_DIR})
    if (*d) dirs.push_back(d);
  for (const auto& d : dirs) {
    const fs::path worker = fs::path(d) / "worker.mjs";
    const fs::path module = fs::path(d) / "node_modules" / "highs" / "package.json";
    std::error_code ec;
    if (fs::exists(worker, ec) && fs::exists(module, ec)) {
      s.worker = worker.string();
      break;
    }
    tried.push_back(d);
  }
  if (s.worker.empty() && s.problem.empty()) {
    std::string where;
    for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
    s.problem = fmt::format(
        "--solver highs needs the npm package highs next to headstart's worker (looked in {}): "
        "run make deps (it runs npm ci in tools/highs), or set HEADSTART_HIGHS_DIR to a folder "
        "with worker.mjs and node_modules/highs",
        where.empty() ? "no folder" : where);
  }
  return s;
}

// Looked up at each solve (a few file checks): HEADSTART_NODE and PATH may change.
HighsSetup setup() {
  return locate();
}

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

// The worker process and the three channels to it.
struct Worker {
  pid_t pid = -1;
  int input = -1;    ///< its standard input (a socket: no SIGPIPE if it is gone)
  int control = -1;  ///< its descriptor 3: a byte asks it to stop
  int frames = -1;   ///< its descriptor 4, read here
  int errors = -1;   ///< its standard output and error, read here ("" with the log on)

  ~Worker() {
    for (int fd : {input, control, frames, errors})
      if (fd >= 0) ::close(fd);
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      int status = 0;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
};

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

std::vector<double> readDoubles(const std::string& bytes, std::size_t offset) {
  std::vector<double> v((bytes.size() - std::min(offset, bytes.size())) / sizeof(double));
  if (!v.empty()) std::memcpy(v.data(), bytes.data() + offset, v.size() * sizeof(double));
  return v;
}

// What HiGHS's WebAssembly build can hold: 4 GiB of linear memory, of which the model, its
// presolved copy, the LP's factorisation, the cut pool and the search's nodes take a share.
// Measured (docs/milp.md): 126 MiB for a 15 x 50 model of 53,823 nonzeros after 20 s at its
// root, about 2.5 kB per nonzero; a model over 4 GiB at that rate (1.7 million nonzeros) is
// refused before the worker starts.
constexpr double kBytesPerNonzero = 2500.0;
constexpr double kWasmMemory = 4.0 * 1024 * 1024 * 1024;

class HighsSolverBackend : public MilpSolver {
 public:
  std::string name() const override { return "highs"; }

  SolveResult solve(const MilpModel& m, const SolverOptions& options,
                    const MilpStart* start) override {
    const auto t0 = Clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
    SolveResult result;
    result.startGiven = start && !start->empty();
    const HighsSetup s = setup();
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
    const double estimate = kBytesPerNonzero * static_cast<double>(m.numNonzeros());
    if (estimate > kWasmMemory) {
      result.status = SolveStatus::Error;
      result.message = fmt::format(
          "the model ({} columns, {} rows, {} nonzeros) would need about {:.1f} GiB in HiGHS, "
          "more than the 4 GiB its WebAssembly build can address: use --solver cbc",
          m.columns.size(), m.rows.size(), m.numNonzeros(), estimate / (1024.0 * 1024 * 1024));
      return result;
    }
    std::string request = encodeRequest(m, options, start);
    Worker w;
    if (const std::string why = spawn(w, {s.node, s.worker}, options.logLevel > 0); !why.empty()) {
      result.status = SolveStatus::Error;
      result.message = "cannot start the HiGHS worker: " + why;
      return result;
    }
    // The model goes first (the worker reads all of it before it writes anything back).
    const bool sent = sendAll(w.input, request.data(), request.size());
    ::close(w.input);
    w.input = -1;
    request = std::string();

    const bool budgeted = options.killAfterSeconds >= 0.0;
    const double askAfter = options.timeLimitSeconds + 0.05;
    const double killAfter = budgeted ? options.timeLimitSeconds + options.killAfterSeconds
                                      : options.timeLimitSeconds * 1.5 + 10.0;
    bool stopSent = false, limitAsked = false, callbackAsked = false, interrupted = false;
    bool killed = false;
    const auto askStop = [&] {
      if (stopSent) return;
      stopSent = true;
      const char byte = 's';
      (void)::send(w.control, &byte, 1, MSG_NOSIGNAL);
    };
    FrameReader reader;
    std::string errorText, payload;
    nlohmann::json final;
    std::vector<double> finalSolution, lastSolution;
    ProgressEvent last;
    double lastReport = 0.0;
    char buf[1 << 16];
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
          askStop();
        }
      } else if (kind == 2 && p.size() >= 32) {
        const std::vector<double> v = readDoubles(p, 0);
        last = {elapsed(), last.objective, std::max(last.bound, v[2]), v[3]};
        lastReport = last.seconds;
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
    while (w.frames >= 0) {
      if (interruptRequested() && !interrupted) {
        interrupted = true;
        askStop();
      }
      if (!stopSent && elapsed() > askAfter) {
        limitAsked = true;
        askStop();
      }
      if (!killed && elapsed() > killAfter) {
        ::kill(w.pid, SIGKILL);
        killed = true;
      }
      pollfd p[2] = {{w.frames, POLLIN, 0}, {w.errors, POLLIN, 0}};
      const int ready = ::poll(p, w.errors >= 0 ? 2 : 1, 100);
      if (ready < 0 && errno == EINTR) continue;
      reportWhileSilent(options, last, elapsed(), lastReport);
      if (ready <= 0) continue;
      if (w.errors >= 0 && (p[1].revents & (POLLIN | POLLHUP))) {
        const ssize_t n = ::read(w.errors, buf, sizeof buf);
        if (n > 0) {
          errorText.append(buf, static_cast<std::size_t>(n));
          if (errorText.size() > 8192) errorText.erase(0, errorText.size() - 8192);
        } else if (n == 0 || errno != EINTR) {
          ::close(w.errors);
          w.errors = -1;
        }
      }
      if (p[0].revents & (POLLIN | POLLHUP)) {
        const ssize_t n = ::read(w.frames, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          ::close(w.frames);
          w.frames = -1;
          break;
        }
        reader.append(buf, static_cast<std::size_t>(n));
        uint32_t kind = 0;
        while (reader.next(kind, payload)) handle(kind, payload);
      }
    }
    // The rest of its messages, then its end.
    if (w.errors >= 0) {
      ::fcntl(w.errors, F_SETFL, O_NONBLOCK);
      for (ssize_t n; (n = ::read(w.errors, buf, sizeof buf)) > 0;)
        errorText.append(buf, static_cast<std::size_t>(n));
    }
    int status = 0;
    while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
    w.pid = -1;
    result.seconds = elapsed();
    finishTimes(result);
    if (killed || final.is_null() || final.contains("error")) {
      // Killed past its limit, or it died: its last incumbent, if any, is the result.
      result.bound = last.bound;
      if (!lastSolution.empty()) {
        result.solution = lastSolution;
        result.objective = m.objectiveValue(lastSolution);
      }
      while (!errorText.empty() && (errorText.back() == '\n' || errorText.back() == '\r'))
        errorText.pop_back();
      if (killed && budgeted) {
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
        const std::string how =
            WIFSIGNALED(status)
                ? std::string(::strsignal(WTERMSIG(status)))
                : fmt::format("exit status {}", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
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
    if (options.threads > 1 && result.message.empty())
      result.message = "HiGHS ran one thread (its WebAssembly build has no threads)";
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

std::string highsUnavailable() {
  return setup().problem;
}

std::string highsVersion() {
  static std::once_flag once;
  static std::string version;
  std::call_once(once, [] {
    const HighsSetup s = setup();
    if (!s.problem.empty()) return;
    Worker w;
    if (!spawn(w, {s.node, s.worker, "--version"}, false).empty()) return;
    ::close(w.input);
    w.input = -1;
    std::string out;
    char buf[256];
    for (ssize_t n; (n = ::read(w.errors, buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR);)
      if (n > 0) out.append(buf, static_cast<std::size_t>(n));
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    if (!out.empty() && out.size() < 40 && out.find('\n') == std::string::npos) version = out;
  });
  return version;
}

namespace detail {
std::unique_ptr<MilpSolver> makeHighsSolver() {
  return std::make_unique<HighsSolverBackend>();
}
}  // namespace detail

}  // namespace headstart

// CBC backend. The MIP start is honoured only on the CbcMain1 driver path (the `cbc`
// program's), so the solve goes through it with command-line style arguments. New incumbents
// are recorded by an event handler; what happened to the start is read off CBC's messages.
#include <CbcEventHandler.hpp>
#include <CbcModel.hpp>
#include <CbcSolver.hpp>
#include <CoinMessageHandler.hpp>
#include <CoinPackedMatrix.hpp>
#include <OsiClpSolverInterface.hpp>

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "headstart/core/interrupt.hpp"
#include "solvers.hpp"

namespace headstart::detail {

namespace {

using Clock = std::chrono::steady_clock;

// CBC's driver prints what it read from a priority file with printf, whatever its log
// level: with the log off, standard output is pointed at /dev/null for the solve. (The
// default isolated solve runs in a child process of its own; in-process, other threads'
// output to stdout is silenced too for that time.)
struct QuietStdout {
  int saved = -1;
  explicit QuietStdout(bool on) {
    if (!on) return;
    std::fflush(stdout);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null < 0) return;
    saved = ::dup(STDOUT_FILENO);
    if (saved >= 0) ::dup2(null, STDOUT_FILENO);
    ::close(null);
  }
  ~QuietStdout() {
    if (saved < 0) return;
    std::fflush(stdout);
    ::dup2(saved, STDOUT_FILENO);
    ::close(saved);
  }
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;
};

// A temporary folder of this process, removed with everything in it at scope exit.
struct PrivateFolder {
  std::filesystem::path dir;
  bool create() {
    std::error_code ec;
    std::string name = (std::filesystem::temp_directory_path(ec) / "headstart-cbc-XXXXXX").string();
    if (!ec && ::mkdtemp(name.data())) dir = name;
    return !dir.empty();
  }
  ~PrivateFolder() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

struct SharedState {
  Clock::time_point start;
  std::vector<IncumbentEvent> trajectory;
  long long preSearchIncumbents = 0;
  std::function<bool(const IncumbentEvent&)> onIncumbent;
  std::function<void(const ProgressEvent&)> onProgress;
  std::function<void(const std::vector<double>&)> onSolution;
  double progressInterval = 5.0;
  double lastProgress = 0.0;
  const MilpModel* model = nullptr;  ///< set when CBC works in the original space
  bool stoppedByCallback = false;
  double preSearchSeconds = kInf;  ///< first incumbent event before the search (the start)
  bool interrupted = false;
};

// CBC clones handlers, so the state lives behind a shared pointer.
class IncumbentRecorder : public CbcEventHandler {
 public:
  explicit IncumbentRecorder(std::shared_ptr<SharedState> s) : state_(std::move(s)) {}
  IncumbentRecorder(const IncumbentRecorder& o) : CbcEventHandler(o), state_(o.state_) {}
  CbcEventHandler* clone() const override { return new IncumbentRecorder(*this); }

  CbcAction event(CbcEvent which) override {
    if (interruptRequested()) {
      state_->interrupted = true;
      return stop;
    }
    if (state_->stoppedByCallback) return stop;
    if ((which == node || which == treeStatus) && state_->onProgress && model_ &&
        model_->parentModel() == nullptr) {
      const double t = std::chrono::duration<double>(Clock::now() - state_->start).count();
      if (t - state_->lastProgress >= state_->progressInterval) {
        state_->lastProgress = t;
        const auto& tr = state_->trajectory;
        state_->onProgress({t, tr.empty() ? kInf : tr.back().objective,
                            model_->getBestPossibleObjValue(),
                            static_cast<double>(model_->getNodeCount())});
      }
    }
    if (which != solution && which != heuristicSolution) return noAction;
    if (!model_ || model_->parentModel() != nullptr) return noAction;  // sub-MIP heuristics
    const double t = std::chrono::duration<double>(Clock::now() - state_->start).count();
    if (!model_->bestSolution()) {
      // Before branch-and-bound (the MIP start's injection): only the time is usable.
      if (state_->preSearchIncumbents++ == 0) state_->preSearchSeconds = t;
      return noAction;
    }
    double obj = model_->getObjValue();
    std::vector<double> values;
    if (state_->model && model_->getNumCols() == static_cast<int>(state_->model->columns.size())) {
      const double* x = model_->bestSolution();
      values.assign(x, x + model_->getNumCols());
      obj = state_->model->objectiveValue(values);
    }
    const double bound = model_->getBestPossibleObjValue();
    auto& tr = state_->trajectory;
    if (tr.empty() || obj < tr.back().objective - 1e-9) {
      tr.push_back({t, obj, bound});
      if (state_->onSolution && !values.empty()) state_->onSolution(values);
      if (state_->onIncumbent && std::isfinite(obj) && !state_->onIncumbent(tr.back())) {
        state_->stoppedByCallback = true;
        return stop;
      }
    }
    return noAction;
  }

 private:
  std::shared_ptr<SharedState> state_;
};

// What CBC's messages said about the MIP start. CBC clones message handlers for its sub
// models, so the findings live behind a shared pointer.
struct StartFindings {
  bool accepted = false;
  bool rejected = false;
  bool partial = false;  ///< CBC reported a partial start, which it completes by a small search
  double cost = kInf;
  bool echo = false;
  Clock::time_point start;        ///< the solve's clock
  double acceptedSeconds = kInf;  ///< when CBC said it took the start
  double ownCost = kInf;          ///< the start's objective from its own values, where known
  /// Told when CBC takes the start: from then on it is the solve's incumbent.
  std::function<void(double seconds, double cost)> onAccepted;
};

// Keeps CBC's messages off stdout (echoing them to stderr at log level 1) and notes what
// became of the MIP start.
class MessageCatcher : public CoinMessageHandler {
 public:
  explicit MessageCatcher(std::shared_ptr<StartFindings> f) : findings_(std::move(f)) {
    setLogLevel(1);
  }
  MessageCatcher(const MessageCatcher& o) : CoinMessageHandler(o), findings_(o.findings_) {}
  CoinMessageHandler* clone() const override { return new MessageCatcher(*this); }
  int print() override {
    const std::string line = messageBuffer();
    if (findings_->echo) std::fprintf(stderr, "%s\n", line.c_str());
    if (line.find("MIPStart provided solution") != std::string::npos) {
      findings_->accepted = true;
      findings_->acceptedSeconds =
          std::chrono::duration<double>(Clock::now() - findings_->start).count();
      const auto pos = line.find("cost");
      if (pos != std::string::npos) findings_->cost = std::atof(line.c_str() + pos + 4);
      if (findings_->onAccepted)
        findings_->onAccepted(findings_->acceptedSeconds, std::isfinite(findings_->ownCost)
                                                              ? findings_->ownCost
                                                              : findings_->cost);
    }
    if (line.find("mipstart values could not be used") != std::string::npos)
      findings_->rejected = true;
    if (line.find("MIPStart solution provided values for") != std::string::npos)
      findings_->partial = true;
    return 0;
  }

 private:
  std::shared_ptr<StartFindings> findings_;
};

int noCallback(CbcModel*, int) {
  return 0;
}

class CbcSolverBackend : public MilpSolver {
 public:
  std::string name() const override { return "cbc"; }

  SolveResult solve(const MilpModel& m, const SolverOptions& options,
                    const MilpStart* start) override {
    // CBC factorises small LPs densely through LAPACK; with the OpenMP build of OpenBLAS that
    // starts a thread pool, and a process forked afterwards (the isolated solver's child)
    // deadlocks in it. One BLAS thread for the solve keeps the pool from ever starting.
    // OpenMP is looked up at run time: it is there when the OpenMP OpenBLAS is loaded, and a
    // build without it needs nothing.
    struct OneBlasThread {
      using Get = int (*)();
      using Set = void (*)(int);
      Get get = reinterpret_cast<Get>(::dlsym(RTLD_DEFAULT, "omp_get_max_threads"));
      Set set = reinterpret_cast<Set>(::dlsym(RTLD_DEFAULT, "omp_set_num_threads"));
      int previous = get ? get() : 1;
      OneBlasThread() {
        if (set) set(1);
      }
      ~OneBlasThread() {
        if (set) set(previous);
      }
    } oneBlasThread;
    SolveResult result;
    const int n = static_cast<int>(m.columns.size());
    OsiClpSolverInterface osi;
    loadIntoClp(m, osi);

    CbcModel model(osi);
    CbcSolverUsefulData data;
    data.noPrinting_ = options.logLevel == 0;
    CbcMain0(model, data);
    auto findings = std::make_shared<StartFindings>();
    findings->echo = options.logLevel > 0;
    MessageCatcher messages(findings);
    model.passInMessageHandler(&messages);
    auto shared = std::make_shared<SharedState>();
    shared->onIncumbent = options.onIncumbent;
    shared->onProgress = options.onProgress;
    shared->onSolution = options.onSolution;
    shared->progressInterval = options.progressIntervalSeconds;
    if (!options.preprocess) shared->model = &m;
    IncumbentRecorder recorder(shared);
    model.passInEventHandler(&recorder);
    if (start && !start->empty()) {
      std::vector<std::pair<std::string, double>> named;
      for (auto [c, v] : *start) named.emplace_back(m.columns[c].name, v);
      model.setMIPStart(named);
      result.startGiven = true;
      // The start's cost from its own values, where they cover the objective.
      std::vector<char> given(m.columns.size(), 0);
      double own = 0.0;
      for (auto [c, v] : *start) given[c] = 1, own += m.columns[c].objective * v;
      bool covers = true;
      for (std::size_t c = 0; c < m.columns.size(); ++c)
        covers = covers && (m.columns[c].objective == 0.0 || given[c]);
      if (covers) findings->ownCost = own;
      if (options.onIncumbent)
        findings->onAccepted = [cb = options.onIncumbent](double t, double cost) {
          if (std::isfinite(cost)) (void)cb({t, cost, -kInf});
        };
    }
    const int threads = std::max(1, options.threads);
    const std::string threadArg =
        threads == 1 ? "0" : std::to_string(options.deterministic ? 100 + threads : threads);
    std::vector<std::string> args = {"headstart",
                                     "-sec",
                                     fmt::format("{}", options.timeLimitSeconds),
                                     "-timeMode",
                                     "elapsed",
                                     "-randomCbcSeed",
                                     std::to_string(options.seed),
                                     "-randomSeed",
                                     std::to_string(options.seed),
                                     "-threads",
                                     threadArg,
                                     "-log",
                                     "1"};  // the start's fate is read off level-1 messages
    if (options.nodeLimit > 0) {
      args.push_back("-maxNodes");
      args.push_back(std::to_string(options.nodeLimit));
    }
    if (options.relativeGap > 0) {
      args.push_back("-ratioGap");
      args.push_back(fmt::format("{:.17g}", options.relativeGap));
    }
    if (!options.preprocess) {
      args.push_back("-preprocess");
      args.push_back("off");
    }
    if (std::isfinite(options.cutoff)) {
      args.push_back("-cutoff");
      args.push_back(fmt::format("{:.17g}", options.cutoff));
    }
    args.insert(args.end(), options.cbcArguments.begin(), options.cbcArguments.end());
    // Branching hints go through CBC's own priority file (csv: name, priority, direction),
    // the driver's documented way; the file lives in a private folder for the solve.
    PrivateFolder hints;
    if (!options.branching.empty()) {
      const std::string path =
          hints.create() ? (hints.dir / "priorities.csv").string() : std::string();
      std::ofstream csv;
      if (!path.empty()) csv.open(path);
      csv << "name,priority,direction\n";
      for (const BranchHint& h : options.branching) {
        if (h.column < 0 || h.column >= n || !m.columns[h.column].integer) continue;
        csv << m.columns[h.column].name << ',' << h.priority << ','
            << (h.direction > 0   ? 'U'
                : h.direction < 0 ? 'D'
                                  : 'N')
            << '\n';
      }
      csv.close();
      if (!csv) {
        result.status = SolveStatus::Error;
        result.message = "CBC: cannot write the branching priorities to a temporary file " + path;
        return result;
      }
      args.push_back("-priorityIn");
      args.push_back(path);
    }
    args.push_back("-solve");
    args.push_back("-quit");
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    shared->start = Clock::now();
    findings->start = shared->start;
    int rc = 0;
    try {
      const QuietStdout quiet(!options.branching.empty() && options.logLevel == 0);
      rc = CbcMain1(static_cast<int>(argv.size()), argv.data(), model, noCallback, data);
    } catch (const CoinError& e) {
      result.status = SolveStatus::Error;
      result.message = "CBC: " + e.message();
      return result;
    }
    result.seconds = std::chrono::duration<double>(Clock::now() - shared->start).count();
    result.trajectory = shared->trajectory;
    result.nodes = model.getNodeCount();
    if (rc != 0) result.message = fmt::format("CbcMain1 returned {}", rc);

    const double* best = model.bestSolution();
    if (best) {
      result.solution.assign(best, best + n);
      result.objective = m.objectiveValue(result.solution);
    }
    // CBC's events read the objective of the model they come from; with a cutoff (and its
    // preprocessing) some report values no solution has, 0 among them. An incumbent better
    // than the best solution returned is impossible: such events are dropped.
    std::erase_if(result.trajectory, [&](const IncumbentEvent& e) {
      return !std::isfinite(e.objective) ||
             e.objective < result.objective - 1e-6 * std::max(1.0, std::abs(result.objective));
    });
    result.bound = model.getBestPossibleObjValue();
    // CBC calls a search that ended on its gap tolerance optimal (secondary status 2): it is
    // not a proof unless the bound met the incumbent.
    const bool gapStop =
        best && options.relativeGap > 0 && model.secondaryStatus() == 2 &&
        result.objective - result.bound > 1e-9 * std::max(1.0, std::abs(result.objective));
    if (gapStop) {
      result.status = SolveStatus::Feasible;
      result.stoppedByGap = true;
      result.message = fmt::format("stopped within the relative gap {}", options.relativeGap);
    } else if (model.isProvenOptimal() && best) {
      result.status = SolveStatus::Optimal;
      result.bound = std::min(result.bound, result.objective);
      result.secondsToProof = result.seconds;
    } else if (model.isProvenInfeasible() && result.seconds < 0.98 * options.timeLimitSeconds) {
      result.status = SolveStatus::Infeasible;
    } else if (model.isProvenInfeasible()) {
      // CBC 2.10.8 reports a feasible model infeasible when its time limit ends it during
      // preprocessing (seen on a 12 x 30 instance with a 1 s limit under ASan): at the
      // limit, "infeasible" is not a proof.
      result.status = best ? SolveStatus::Feasible : SolveStatus::NoSolution;
      result.message = "CBC stopped at its time limit saying infeasible: not counted as a proof";
    } else if (shared->stoppedByCallback) {
      result.stoppedByCallback = true;
      result.status = best ? SolveStatus::Feasible : SolveStatus::NoSolution;
      result.message = "stopped by the incumbent callback";
    } else if (shared->interrupted || interruptRequested()) {
      result.status = SolveStatus::Interrupted;
    } else if (best) {
      result.status = SolveStatus::Feasible;
    } else if (model.status() == 2) {
      result.status = SolveStatus::Error;
    } else {
      result.status = SolveStatus::NoSolution;
    }
    if (best && std::isfinite(result.bound))
      result.gap = std::max(
          0.0, (result.objective - result.bound) / std::max(1e-9, std::abs(result.objective)));
    // A start injected before the search is seen only through its message and an event
    // whose model has no solution yet: add it to the trajectory at that event's time.
    if (result.startGiven) {
      if (findings->accepted) {
        // The start's cost, from its own values where they cover the objective: the cost
        // CBC prints is off under a cutoff (seen below the start's true makespan).
        std::vector<double> value(m.columns.size(), 0.0);
        std::vector<bool> given(m.columns.size(), false);
        for (auto [c, v] : *start) value[c] = v, given[c] = true;
        bool covers = true;
        double own = 0.0;
        for (std::size_t c = 0; c < m.columns.size(); ++c)
          if (m.columns[c].objective != 0.0) {
            covers = covers && given[c];
            own += m.columns[c].objective * value[c];
          }
        if (covers) findings->cost = own;
        result.startAccepted = true;
        result.startNote = fmt::format("CBC accepted the start (cost {:.6g})", findings->cost);
        if (result.trajectory.empty() ||
            result.trajectory.front().objective > findings->cost + 1e-6)
          result.trajectory.insert(
              result.trajectory.begin(),
              // Dated when CBC took it: its injection event, else its message (never the
              // end of the solve, which would make the start look useless until then).
              {std::min(shared->preSearchSeconds, findings->acceptedSeconds), findings->cost,
               -kInf});
      } else if (findings->partial && !findings->rejected) {
        // A completed partial start arrives as an incumbent before the search proper.
        result.startAccepted = shared->preSearchIncumbents > 0;
        result.startNote = *result.startAccepted ? "CBC completed the partial start into a solution"
                                                 : "CBC could not complete the partial start";
      } else if (findings->rejected) {
        result.startAccepted = false;
        result.startNote = "CBC could not use the start values";
      } else {
        // CBC injects the start after preprocessing; when preprocessing already solved the
        // model, the start never came into play: neither accepted nor rejected.
        result.startNote = "CBC finished before it used the start (solved in preprocessing)";
      }
    }
    finishTimes(result);
    return result;
  }
};

}  // namespace

std::unique_ptr<MilpSolver> makeCbcSolver() {
  return std::make_unique<CbcSolverBackend>();
}

}  // namespace headstart::detail

// One interface for every MILP solver backend (CBC, GLPK, HiGHS): options in, a status and
// statistics out. Outcomes a user must handle are statuses, never exceptions.
#pragma once

#include "headstart/core/names.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "headstart/milp/model.hpp"

namespace headstart {

enum class SolveStatus {
  Optimal,      ///< proven optimal
  Feasible,     ///< stopped (time limit) with an incumbent
  Infeasible,   ///< proven infeasible
  NoSolution,   ///< stopped (time limit) without an incumbent
  Interrupted,  ///< stopped by SIGINT or SIGTERM
  Error,        ///< the solver failed
};
template <>
struct EnumNames<SolveStatus> {
  static constexpr std::array table = {std::pair{SolveStatus::Optimal, "optimal"},
                                       std::pair{SolveStatus::Feasible, "feasible"},
                                       std::pair{SolveStatus::Infeasible, "infeasible"},
                                       std::pair{SolveStatus::NoSolution, "no-solution"},
                                       std::pair{SolveStatus::Interrupted, "interrupted"},
                                       std::pair{SolveStatus::Error, "error"}};
};
const char* toString(SolveStatus s);

/// A new incumbent: when (seconds since the solve started), its objective, the bound then.
struct IncumbentEvent {
  double seconds = 0.0;
  double objective = 0.0;
  double bound = 0.0;
};

/// A periodic report of a running solve (SolverOptions::onProgress).
struct ProgressEvent {
  double seconds = 0.0;     ///< since the solve started
  double objective = kInf;  ///< the incumbent's (kInf: none yet)
  double bound = -kInf;     ///< the best proven bound (-kInf: none yet)
  double nodes = 0;         ///< branch-and-bound nodes so far
};

/// A branching hint for one integer column (SolverOptions::branching): the solver branches
/// on columns of lower `priority` first (CBC's default priority is 1000; columns without a
/// hint keep it) and, on this column, tries the up branch first for direction +1, the down
/// branch for -1 (0: the solver's choice).
struct BranchHint {
  int column = -1;
  int priority = 1000;
  int direction = 0;
};

struct SolverOptions {
  double timeLimitSeconds = 60.0;
  int threads = 1;
  int seed = 1;               ///< CBC's -randomCbcSeed (GLPK has no seed)
  bool deterministic = true;  ///< with threads > 1, CBC's deterministic parallel mode
  int logLevel = 0;           ///< 0 quiet; 1 the solver's log on stderr
  /// Stop after this many branch-and-bound nodes (0: no limit). A deterministic effort cap,
  /// unlike the time limit; a run stopped by it reports Feasible or NoSolution.
  long long nodeLimit = 0;
  /// Stop when the incumbent is within this relative gap of the bound,
  /// (objective - bound) / |objective| <= relativeGap (0: prove optimality); a run stopped
  /// by it reports Feasible with SolveResult::stoppedByGap (CBC -ratioGap, GLPK mip_gap).
  double relativeGap = 0.0;
  /// CBC's preprocessing (CglPreProcess). Off for the search's small sub-MILPs: it buys
  /// little there, and CBC 2.10.8 crashes in CglPreProcess::postProcess on some of them.
  bool preprocess = true;
  /// Solutions must be better than this objective (CBC -cutoff; kInf: none).
  double cutoff = kInf;
  /// More arguments for CBC's driver, in its own syntax (e.g. {"-cuts", "off"}); GLPK ignores them.
  std::vector<std::string> cbcArguments;
  /// Branching priorities and preferred directions (CBC's -priorityIn; GLPK ignores them).
  std::vector<BranchHint> branching;
  /// Called on each new incumbent (seconds since the solve started, objective, bound then);
  /// return false to stop the solve (SolveResult::stoppedByCallback). In an isolated solve it
  /// runs in the calling process, which receives the events from the solver's process. With
  /// CBC's preprocessing on, the objective is CBC's own report of the incumbent (CBC 2.10.8
  /// was seen to report values no solution has under a cutoff; SolveResult::trajectory drops
  /// those afterwards); with it off, the objective is computed from the incumbent's values.
  std::function<bool(const IncumbentEvent&)> onIncumbent;
  /// Called about every progressIntervalSeconds while the solve runs (CBC: from its node
  /// events; GLPK: from its search callback; an isolated solve also reports, with the last
  /// known figures, while the solver is silent, e.g. in CBC's root cuts).
  std::function<void(const ProgressEvent&)> onProgress;
  double progressIntervalSeconds = 5.0;
  /// Called with the column values of each new incumbent where the solver works in the
  /// model's own columns (CBC with preprocessing off; GLPK), right after onIncumbent. An
  /// isolated solve streams them to the calling process as they are found, so that a solver
  /// process killed past its time limit still leaves its best solution.
  std::function<void(const std::vector<double>&)> onSolution;
  /// An isolated solve still running at its time limit is asked to stop (SIGINT: the solver
  /// returns its best at its next event) and its process is killed this many seconds after
  /// the limit; its best streamed solution is then the result (status Feasible, or
  /// NoSolution without one, SolveResult::killed). Negative: half the time limit plus 10 s.
  /// A command's budget sets it from its grace (docs/limits.md).
  double killAfterSeconds = -1.0;
};

struct SolveResult {
  SolveStatus status = SolveStatus::Error;
  double objective = kInf;  ///< of the best solution (kInf when none)
  double bound = -kInf;     ///< best proven lower bound
  double gap = kInf;        ///< (objective - bound) / max(1e-9, |objective|)
  long long nodes = 0;
  double seconds = 0.0;  ///< wall time of the whole solve
  /// Of that wall time, the solver process's start before the solver ran (HiGHS: Node, the
  /// WebAssembly module and the model's transfer; 0 for CBC and GLPK).
  double startupSeconds = 0.0;
  double secondsToFirst = kInf;  ///< first incumbent
  double secondsToBest = kInf;   ///< the final incumbent
  double secondsToProof = kInf;  ///< proof of optimality (kInf when not proven)
  std::vector<IncumbentEvent> trajectory;
  std::vector<double> solution;  ///< column values of the best solution (empty when none)
  bool startGiven = false;
  /// Whether the solver took the warm start as a solution (unknown for some paths).
  std::optional<bool> startAccepted;
  std::string startNote;           ///< what happened to the start, in words
  std::string message;             ///< solver error or note
  bool stoppedByCallback = false;  ///< SolverOptions::onIncumbent asked to stop
  bool stoppedByGap = false;       ///< within SolverOptions::relativeGap, not proven optimal
  /// The isolated solver's process did not stop at its time limit and was killed
  /// (SolverOptions::killAfterSeconds): `solution` is its last streamed incumbent, if any.
  bool killed = false;
};

class MilpSolver {
 public:
  virtual ~MilpSolver() = default;
  virtual std::string name() const = 0;
  /// Solves `model`; `start` (may be partial) is a warm start.
  virtual SolveResult solve(const MilpModel& model, const SolverOptions& options,
                            const MilpStart* start) = 0;
};

/// "cbc", "glpk" or "highs"; nullptr for other names. Isolated (the default), each CBC or GLPK
/// solve runs in a child process, so that a crash inside the solver library is reported as an
/// Error status (CBC 2.10.8 has been seen to segfault in its post-processing at 20 x 100).
/// HiGHS always runs in a process of its own: its WebAssembly build under Node (docs/milp.md).
std::unique_ptr<MilpSolver> makeSolver(const std::string& name, bool isolate = true);

/// The solver names makeSolver knows, in the order the documentation lists them.
inline const std::vector<std::string>& solverNames() {
  static const std::vector<std::string> names = {"cbc", "glpk", "highs"};
  return names;
}

/// Why `--solver highs` cannot run here (Node or the npm package highs missing, with what to
/// install), or "" when it can.
std::string highsUnavailable();
/// The HiGHS version of the installed worker ("1.15.1"), "" when it is not installed. The
/// first call starts the worker once (about 0.3 s).
std::string highsVersion();

/// "CBC 2.10.8, GLPK 5.0, HiGHS 1.15.1": the solver libraries this build uses.
std::string solverVersions();

/// Writes the model as MPS (.mps) or LP (.lp) with its column and row names.
void writeModelFile(const MilpModel& model, const std::string& path);

}  // namespace headstart

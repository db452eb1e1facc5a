// The MILP layer's value types: the formulation, objective and warm-start choices, a solve's
// options and result, and the scheduling solve's options and result. Plain data, no solver:
// what the method layer (methods/method.hpp) and reports need without the solver seam
// (solver.hpp's MilpSolver) or the model builder (formulation.hpp's SchedulingMilp).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "headstart/core/names.hpp"
#include "headstart/milp/model.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

enum class Formulation {
  Paper,   ///< C1-C10 as printed (+ the missing sequencing row), per-row big-M
  Strong,  ///< + fixings from windows, capabilities and order; tight bounds; valid inequalities
};
template <>
struct EnumNames<Formulation> {
  static constexpr std::array table = {std::pair{Formulation::Paper, "paper"},
                                       std::pair{Formulation::Strong, "strong"}};
};
const char* toString(Formulation f);
std::optional<Formulation> formulationFromString(const std::string& name);

/// Makespan: min Cmax. TotalCompletion: min the sum of finish times. OnTime (best effort for
/// over-constrained sites, the paper's quality score): as many tasks on time as possible,
/// then the makespan. Deadlines become soft (a binary L_k per task with
/// t^F_k <= e_k + M_k L_k) and the objective is W * sum L_k + Cmax, W above any makespan the
/// model allows; releases, capabilities and order constraints stay hard.
enum class MilpObjective { Makespan, TotalCompletion, OnTime };
template <>
struct EnumNames<MilpObjective> {
  static constexpr std::array table = {
      std::pair{MilpObjective::Makespan, "makespan"},
      std::pair{MilpObjective::TotalCompletion, "total-completion"},
      std::pair{MilpObjective::OnTime, "on-time"}};
};
const char* toString(MilpObjective o);
std::optional<MilpObjective> objectiveFromString(const std::string& name);

enum class WarmStartMode {
  Full,        ///< every A, S and time value of the schedule
  Assignment,  ///< only the A values: the solver completes (and repairs) the rest
};
template <>
struct EnumNames<WarmStartMode> {
  static constexpr std::array table = {std::pair{WarmStartMode::Full, "full"},
                                       std::pair{WarmStartMode::Assignment, "assignment"}};
};
const char* toString(WarmStartMode m);
std::optional<WarmStartMode> warmStartModeFromString(const std::string& name);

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
  /// CP-SAT: end by its deterministic time (max_deterministic_time: work units of about a
  /// second each on a fast core) instead of the clock, on one worker, so that a run repeats on
  /// any machine (0: the clock; the time limit stays as a safety, and a run it ends is not
  /// repeatable). MethodContext's --deterministic sets it; the other engines ignore it.
  double workLimit = 0.0;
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

/// Instances whose MILP would exceed this many S columns (agents x tasks^2) are refused.
inline constexpr double kMaxMilpSequencingColumns = 4e6;

struct MilpSolveOptions {
  std::string solver = "cbc";
  Formulation formulation = Formulation::Strong;
  MilpObjective objective = MilpObjective::Makespan;
  SolverOptions solverOptions;
  /// An upper bound on the optimal makespan (an incumbent's), applied to the strong model as
  /// SchedulingMilp's makespanBound; infinite: none.
  double makespanBound = kInf;
  /// Branching hints on assignment columns by (agent, task), mapped onto the model once it
  /// is built (assignments it fixed to zero are skipped) and added to
  /// solverOptions.branching: CBC branches on them before every other column.
  struct AssignmentHint {
    int agent = -1, task = -1;
    int priority = 1;
    int direction = 1;
  };
  std::vector<AssignmentHint> assignmentHints;
  /// Extra rows over assignment cells, lower <= sum of A[agent][task] <= upper, added to the
  /// model once built (cells it fixed to zero count 0): local branching's cuts.
  struct AssignmentRow {
    std::vector<std::pair<int, int>> cells;  ///< (agent, task)
    double lower = -kInf, upper = kInf;
    std::string name;
  };
  std::vector<AssignmentRow> assignmentRows;
};

struct WarmStart {
  Schedule schedule;
  WarmStartMode mode = WarmStartMode::Full;
  std::string source;  ///< method name or file, for reports
};

struct MilpScheduleResult {
  SolveResult solve;
  std::optional<Schedule> schedule;  ///< the best schedule found, timed by the engine
  std::string readBackProblem;       ///< why no schedule could be read back, if so
  bool startGiven = false;
  bool startFeasible = false;  ///< the validator's verdict on the warm-start schedule
  std::string startNote;
  int numColumns = 0, numRows = 0, numIntegers = 0;
  int numBranchingHints = 0;  ///< assignment hints that reached the solver
  /// Building the model and the start's values: counted against the time limit (the
  /// solver's own limit is what is left of it).
  double buildSeconds = 0.0;
  /// The time limit this solve had, building included (a method's MILP gets what is left of
  /// its budget); 0 where none was run.
  double timeLimitSeconds = 0.0;
};

}  // namespace headstart

// The exact method: build the scheduling MILP, hand it a warm start if any, solve it with a
// backend, read the schedule back through the timing engine and check it with the validator.
#pragma once

#include <optional>
#include <string>

#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/schedule.hpp"

namespace headstart {

class Instance;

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
};

/// Adds each row over assignment cells to `model` (a copy of milp.model()), cells the model
/// fixed to zero counting 0. Throws std::invalid_argument for a cell out of range.
void addAssignmentRows(const SchedulingMilp& milp,
                       const std::vector<MilpSolveOptions::AssignmentRow>& rows, MilpModel& model);

/// Throws InputError when the instance's MILP would be over kMaxMilpSequencingColumns.
void requireMilpSize(const Instance& instance);

/// Throws InputError for an unknown solver name or an instance too large for the MILP.
MilpScheduleResult solveSchedulingMilp(const Instance& instance, const MilpSolveOptions& options,
                                       const WarmStart* start = nullptr);

}  // namespace headstart

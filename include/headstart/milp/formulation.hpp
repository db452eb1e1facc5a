// The paper's task-allocation-and-scheduling MILP (constraints C1-C10, eq. 2 of the paper),
// with the constraint the printed model omits, per-row big-M, and a strengthened variant.
// docs/milp.md maps every row family to the paper's equations.
#pragma once

#include "headstart/core/names.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "headstart/milp/model.hpp"
#include "headstart/milp/solve_types.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;

/// Travel times in the MILPs (the full model and the search's sub-problems) are capped at
/// this: 2 x the latest deadline + 1 s.
double milpTravelCap(const Instance& instance);

/// A lower bound on the makespan of every feasible schedule: the latest over tasks of its
/// earliest start (release, the quickest able agent's travel from its start, predecessors'
/// earliest finish plus waits, propagated in order) plus its fastest duration, or the sum of
/// the fastest durations over the number of agents (the work shared evenly), whichever is
/// higher. A schedule that reaches it is optimal.
double makespanLowerBound(const Instance& instance);

/// Bound propagation alone, without building the model (O(agents x tasks + order)): why the
/// instance is infeasible (a task whose earliest start lies after its latest start, or one
/// no able agent can reach and finish within its window), or empty when it proves nothing.
/// The strong formulation finds the same (SchedulingMilp::infeasibility); the search methods
/// check it first.
std::string boundPropagationInfeasibility(const Instance& instance);

/// The on-time objective's horizon: every task after the latest release, one after another,
/// each with its slowest able duration, its longest way in and its waits (rounded up). The
/// MILP's late weight is this plus 1, above any makespan it allows; CP-SAT's model uses it too.
double onTimeHorizon(const Instance& instance);

class SchedulingMilp {
 public:
  /// Needs travel data. `instance` must outlive this object. `makespanBound` (strong
  /// formulation, makespan objective; infinite: none) is a makespan no better schedule
  /// exceeds, typically an incumbent's: every task's latest finish becomes at most that and
  /// is propagated back through the order constraints, so more assignments and sequences
  /// are fixed to zero and the big-M constants shrink. Valid for every schedule of makespan
  /// <= makespanBound, the incumbent's own included.
  SchedulingMilp(const Instance& instance, Formulation formulation, MilpObjective objective,
                 double makespanBound = kInf);

  const MilpModel& model() const { return model_; }
  Formulation formulation() const { return formulation_; }
  MilpObjective objective() const { return objective_; }

  /// True when bound propagation alone proves the instance infeasible (a task's earliest
  /// start lies after its latest start); the model is then not worth handing to a solver.
  bool provenInfeasible() const { return !infeasibility_.empty(); }
  const std::string& infeasibility() const { return infeasibility_; }

  /// The column values a schedule implies (every column), and whether they exist at all:
  /// a schedule can use an assignment the strong formulation fixed to zero.
  struct StartVector {
    std::vector<double> x;
    std::string problem;  ///< non-empty when the schedule cannot be written in this model
  };
  StartVector valuesOf(const Schedule& schedule) const;
  /// The warm start for a schedule: all columns (Full) or only the assignment (Assignment).
  MilpStart startFrom(const Schedule& schedule, WarmStartMode mode) const;

  /// The schedule a solver's solution encodes: the assignment and each agent's order, read
  /// off x, timed by the timing engine. Empty `problem` on success.
  struct ReadBack {
    Schedule schedule;
    std::string problem;
  };
  ReadBack scheduleFrom(const std::vector<double>& x) const;

  /// Rows per family (C1, C2, ...), for the docs and `export-milp`.
  const std::map<std::string, int>& rowFamilies() const { return families_; }
  int fixedAssignments() const { return fixedA_; }
  int fixedSequences() const { return fixedS_; }

  int numAgents() const;
  int numTasks() const { return numTasks_; }
  int assignmentColumn(int agent, int task) const { return a_[agent * numTasks_ + task]; }
  /// OnTime: the column L_k (1: task k finishes after its deadline), or -1 when the task
  /// cannot be late in this model (or another objective).
  int lateColumn(int task) const { return late_.empty() ? -1 : late_[task]; }
  /// OnTime: the weight W of one late task in the objective (0 otherwise).
  double lateWeight() const { return lateWeight_; }
  /// OnTime: the horizon the deadlines were relaxed to (0 otherwise).
  double horizon() const { return horizon_; }
  int sequenceColumn(int agent, int before, int after) const {
    return s_[(static_cast<std::size_t>(agent) * numTasks_ + before) * numTasks_ + after];
  }

 private:
  /// The constructor's steps, one per column or row family, sharing the names and windows.
  struct Build;
  void propagateWindows(Build& b, double makespanBound);
  void addColumns(const Build& b, double makespanBound);
  void addOneAgentRows(const Build& b);           ///< C1
  void addPairRows(const Build& b);               ///< C2, C3, SEQ (the printed model omits), PAIR
  void addTravelRows(const Build& b);             ///< C4, C5
  void addTimeRows(const Build& b);               ///< C6, C7, C9
  void addOnTimeRows(const Build& b);             ///< LATE (the on-time objective)
  void addMakespanAndStrongRows(const Build& b);  ///< MS; strong: ARR, STA, WL
  /// Travel times as the model uses them: capped just past the horizon (finite always).
  double travelIn(int agent, int task) const;
  double travelVia(int agent, int from, int to) const;
  void addRow(const std::string& family, std::string name,
              std::vector<std::pair<int, double>> terms, double lower, double upper);

  /// OnTime: the instance with every deadline at the horizon (the model's time bounds and
  /// fixings come from it); `instance_` then refers to it.
  std::unique_ptr<const Instance> relaxed_;
  const Instance& instance_;
  const Instance& given_;  ///< the instance as given (its deadlines)
  Formulation formulation_;
  MilpObjective objective_;
  int numTasks_;
  MilpModel model_;
  std::vector<int> a_, s_, tA_, tS_, tF_;
  int cmax_ = -1;
  std::vector<int> late_;
  double lateWeight_ = 0.0, horizon_ = 0.0;
  std::map<std::string, int> families_;
  int fixedA_ = 0, fixedS_ = 0;
  std::string infeasibility_;
};

}  // namespace headstart

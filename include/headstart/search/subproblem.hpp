// The search's mutable state and its sub-problems. A SearchState holds per-agent sequences
// (loaded from and written back to the immutable Schedule, timed by the one timing engine).
// A sub-problem frees a set of tasks and keeps every other task on its agent, in its order;
// its MILP has binaries only for the freed tasks (their agent and their place relative to
// the other tasks that agent could do), so it stays small whatever the instance's size: the
// full 20 x 100 model has about 200,000 sequencing columns, a sub-problem of 10 freed tasks
// a few thousand. Times of all tasks stay free, so fixed tasks shift to make room.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "headstart/core/random.hpp"
#include "headstart/milp/model.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;

/// Per-agent task sequences, re-timed through the timing engine after each change.
class SearchState {
 public:
  /// Every task unscheduled.
  explicit SearchState(const Instance& instance);
  /// The sequences of `schedule` (each agent's tasks by start time); tasks the schedule
  /// leaves unscheduled, or gives to an agent unable to do them, stay out.
  SearchState(const Instance& instance, const Schedule& schedule);

  const Instance& instance() const { return *instance_; }
  const std::vector<std::vector<int>>& sequences() const { return sequences_; }
  /// The agent of a task, -1 while it is out of every sequence.
  int agentOf(int task) const { return agentOf_[task]; }
  /// The tasks out of every sequence, by index.
  std::vector<int> unscheduled() const;

  /// Takes the task out of its agent's sequence (no-op when it is out).
  void remove(int task);
  /// Puts the task (which must be out) at `position` of `agent`'s sequence.
  void insert(int agent, std::size_t position, int task);

  /// Times the sequences (order constraints respected) through the timing engine. Tasks out
  /// of the sequences are unscheduled in the result; `complete` is false when a task is out,
  /// a leg is unreachable, or the sequences deadlock with the order constraints.
  TimingResult timed() const;

 private:
  const Instance* instance_;
  std::vector<std::vector<int>> sequences_;
  std::vector<int> agentOf_;
};

/// What insertion minimises, in this order: the total lateness of the timed tasks (each task
/// left out or blocked counts kUnplacedSeconds), the makespan, the total finish time.
struct InsertionCost {
  double late = kInf;
  double span = kInf;
  double total = kInf;
  bool operator<(const InsertionCost& other) const;  ///< lexicographic, 1e-9 s tolerance
};
inline constexpr double kUnplacedSeconds = 1e6;
InsertionCost insertionCost(const Instance& instance, const Schedule& timed);

/// The InsertionCost of putting one task (out of the state) at each position, found by
/// re-timing only what the insertion moves: from the state's timing without the task, the
/// tasks after it on its agent and its order successors, onwards while their times change,
/// and the tasks that waited for it. The same cost as timing the whole state (to rounding),
/// at a fraction of the work on large instances (the whole state is 2,000 tasks at
/// 500 x 2000). Where it cannot tell cheaply (a task's times would move earlier, a leg turns
/// unreachable, a cycle or a zero-length tie in the order of re-timing) it says Unknown and the
/// caller times the whole state.
class InsertionEvaluator {
 public:
  /// `state` without `task` (out of every sequence); `current` is its timing.
  InsertionEvaluator(const SearchState& state, const Schedule& current, int task);
  enum class Outcome {
    Cost,     ///< `cost` is set
    Untimed,  ///< the task cannot be timed there (what comes before it is not timed)
    Unknown,  ///< time the whole state to know
  };
  Outcome evaluate(int agent, std::size_t position, InsertionCost& cost);

 private:
  const SearchState& state_;
  const Schedule& current_;
  const int task_;
  InsertionCost base_;
  std::vector<int> positionOf_;
  std::vector<double> newStart_, newFinish_;  // NaN where not re-timed
  std::vector<int> touched_;
  std::vector<char> queued_;
};

/// Puts `task` (which must be out of the state) at the position of an able agent where the
/// timed state's InsertionCost is least. Looks only at positions that can matter: not before
/// a task that ends before the task's release, not after the first one that ends past its
/// deadline. `noise` > 0 scales each candidate's cost by a random factor in [1, 1 + noise)
/// (diversification, drawn from `rng`). False, and the state unchanged, when no position
/// times at all.
bool insertCheapest(SearchState& state, int task, double noise, Rng& rng);

enum class SubproblemEngine { Cbc, CpSat };

/// Caps and settings of one sub-solve.
struct SubproblemOptions {
  long long nodeLimit = 1000;
  double timeLimitSeconds = 10.0;
  int seed = 1;
  /// Objective weight per freed task moved off the agent it had in the base sequences
  /// (ties between equal makespans go to the original assignment). Seconds.
  double changePenaltySeconds = 1e-4;
  /// Objective weight of the total finish time divided by the number of tasks: a small pull
  /// that makes room on a makespan plateau (the makespan still decides acceptance).
  double totalFinishWeight = 1e-3;
  /// > 0: deadlines become soft, each second late costs this much (repair from an infeasible
  /// start); 0: deadlines are hard.
  double lateWeight = 0.0;
  /// With soft deadlines and a start: no task may finish later than its deadline or than it
  /// does in the start, whichever is later (a smaller model: the windows prune it; lateness
  /// then only moves down, task by task).
  bool capLateness = false;
  /// Run the solver in a child process (crash-safe, a few milliseconds more per solve).
  bool isolate = false;
  /// The engine: CBC (the sub-MILP, in this process unless isolated) or CP-SAT (its
  /// scheduling model restricted to the sub-problem, in its worker process; the change
  /// penalty and the total-finish pull are the MILP's and do not apply).
  SubproblemEngine engine = SubproblemEngine::Cbc;
  /// CP-SAT: probing in its presolve (CpSatSubproblem::probing).
  bool probing = false;
  /// CP-SAT: its deterministic time instead of the clock (SolverOptions::workLimit; 0: none).
  double workLimit = 0.0;
};

struct SubproblemResult {
  SolveStatus status = SolveStatus::Error;
  /// The re-timed schedule of the sub-problem's best solution (earliest starts for the
  /// sequences it chose); empty when the solver found none.
  std::optional<Schedule> schedule;
  std::vector<std::vector<int>> sequences;
  double objective = kInf;  ///< the sub-MILP's makespan (before re-timing)
  long long nodes = 0;
  double seconds = 0.0;
  int numColumns = 0, numRows = 0, numIntegers = 0;
  std::string message;
};

/// The MILP of a sub-problem: the tasks in `freed` get an agent and a place; all others stay
/// on their agent in `base`'s order. `base` must hold every task that is not freed, and only
/// those. `preferredAgent` (per task, -1 for none; may be empty) is the agent a freed task
/// had: moving it elsewhere costs `changePenaltySeconds` in the objective. With soft deadlines
/// (`lateWeight` > 0) every task must finish by `horizon`, or by its `latestFinish` entry when
/// one is given (one per task).
class SubproblemMilp {
 public:
  SubproblemMilp(const Instance& instance, const std::vector<std::vector<int>>& base,
                 const std::vector<char>& freed, const std::vector<int>& preferredAgent = {},
                 double changePenaltySeconds = 1e-4, double totalFinishWeight = 0.0,
                 double lateWeight = 0.0, double horizon = 0.0,
                 std::vector<double> latestFinish = {});

  const MilpModel& model() const { return model_; }
  int makespanColumn() const { return cmax_; }
  /// True when bounds alone show the sub-problem infeasible (a freed task no agent can take).
  bool trivialInfeasible() const { return !infeasibility_.empty(); }
  const std::string& infeasibility() const { return infeasibility_; }

  /// Every column's value for a feasible schedule whose sequences keep the fixed tasks in
  /// `base`'s order; empty when the schedule does not fit the model.
  std::vector<double> valuesOf(const Schedule& schedule) const;
  /// Sequences read off a solution (each agent's tasks by start time).
  std::vector<std::vector<int>> sequencesFrom(const std::vector<double>& x) const;

 private:
  /// The constructor's steps, sharing the windows the model is built in.
  struct Windows;
  std::vector<double> allowAgents(const Windows& w);
  void addColumns(const Windows& w, const std::vector<double>& minDur,
                  const std::vector<int>& preferredAgent, double changePenaltySeconds,
                  double totalFinishWeight);
  double finishTerms(const Windows& w, int j, double sign,
                     std::vector<std::pair<int, double>>& terms) const;
  void addFreedTaskRows(const Windows& w);
  void addChainRows(const Windows& w);
  int addSequence(const Windows& w, int i, int before, int after);
  void addSequencingRows(const Windows& w, int i);
  void addOrderAndMakespanRows(const Windows& w);
  void addLatenessRows(const Windows& w, double lateWeight);

  const Instance& instance_;
  std::vector<std::vector<int>> base_;
  std::vector<char> freed_;
  MilpModel model_;
  std::vector<int> agentOfFixed_;
  std::vector<int> start_;                ///< tS column per task
  std::vector<int> finish_;               ///< tF column per freed task (-1 for fixed ones)
  std::vector<int> late_;                 ///< lateness column per task (soft deadlines only)
  std::vector<std::vector<int>> assign_;  ///< [task][agent] A column (freed tasks), or -1
  int cmax_ = -1;
  /// S^i_jk columns: (agent, before, after) -> column.
  std::vector<std::tuple<int, int, int, int>> sequence_;
  std::string infeasibility_;
};

/// Builds and solves a sub-problem with `options.engine` (CBC by default); `start` (a feasible
/// schedule consistent with `base`) becomes the MIP start, so the result is never worse than it.
SubproblemResult solveSubproblem(const Instance& instance,
                                 const std::vector<std::vector<int>>& base,
                                 const std::vector<char>& freed, const SubproblemOptions& options,
                                 const Schedule* start = nullptr,
                                 const std::vector<int>& preferredAgent = {});

}  // namespace headstart

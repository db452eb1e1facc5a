// What the learned policies see: a heterogeneous graph per instance (agent and task nodes,
// agent-task, order and near-travel edges, each with features) and, at each dispatch step,
// the candidate (agent, task) pairs with features of the partial schedule. Plain C++ (no
// torch), so the layout is testable and shared by training and inference.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace headstart {

class Instance;
class TimingEngine;
struct Schedule;

/// Bumped whenever a feature below changes meaning; stored in every model file.
inline constexpr int kFeatureLayoutVersion = 1;
inline constexpr int kAgentFeatures = 6;
inline constexpr int kTaskFeatures = 11;
inline constexpr int kAgentTaskEdgeFeatures = 3;
inline constexpr int kTaskTaskEdgeFeatures = 1;
inline constexpr int kCandidateFeatures = 19;
/// Per task features of an incumbent schedule (the neighbourhood selector's input beside the
/// graph encoding).
inline constexpr int kIncumbentFeatures = 9;
/// Each task's near-travel edges come from this many nearest other tasks.
inline constexpr int kNearNeighbours = 5;

/// One edge type: parallel arrays of source and destination node indices and row-major
/// features (edges x dim).
struct EdgeSet {
  std::vector<std::int64_t> src, dst;
  std::vector<float> features;
  int size() const { return static_cast<int>(src.size()); }
};

/// The instance as a graph. Times are divided by the latest deadline, positions by the site
/// size, so one model serves every instance size.
struct InstanceGraph {
  int numAgents = 0, numTasks = 0;
  std::vector<float> agentFeatures;  ///< numAgents x kAgentFeatures
  std::vector<float> taskFeatures;   ///< numTasks x kTaskFeatures
  EdgeSet agentToTask;               ///< agent can do task (src agent, dst task)
  EdgeSet taskToAgent;               ///< the same edges reversed
  EdgeSet orderForward;              ///< before -> after, feature: the wait
  EdgeSet orderBackward;             ///< after -> before
  EdgeSet nearTravel;                ///< near task -> task, feature: mean travel time
};

InstanceGraph instanceGraph(const Instance& instance);

/// The choices at one dispatch step: every (agent, task) with the task unscheduled, its
/// predecessors scheduled and the agent able to do it. Appending any of them keeps the
/// schedule structurally valid.
struct DecisionStep {
  std::vector<std::int32_t> agent, task;
  std::vector<float> features;  ///< candidates x kCandidateFeatures
  int size() const { return static_cast<int>(agent.size()); }
};

/// Fills `step` with the candidates of the engine's current partial schedule (order
/// constraints respected). Empty only when every task is scheduled.
void decisionStep(const Instance& instance, const TimingEngine& engine, DecisionStep& step);

/// Where each task stands in a complete schedule (numTasks x kIncumbentFeatures, row-major;
/// times over the latest deadline): its start and finish, its distance to the makespan, its
/// slack to the deadline, the idle time before it on its agent, its agent's share of the
/// makespan, its position in its agent's sequence, the slack to its nearest successor in
/// the order constraints, and whether its agent ends at the makespan. A task the schedule
/// leaves unassigned has a row of zeros.
std::vector<float> incumbentFeatures(const Instance& instance, const Schedule& schedule);

/// The k indices of the highest scores, highest first (ties to the lower index); all of them
/// when k is at least the count.
std::vector<int> topScoredTasks(const std::vector<float>& scores, int k);

/// What each feature column means, in order (kAgentFeatures, kTaskFeatures,
/// kCandidateFeatures, kIncumbentFeatures names): short snake_case names, documented in
/// docs/learning.md.
const std::vector<std::string>& agentFeatureNames();
const std::vector<std::string>& taskFeatureNames();
const std::vector<std::string>& candidateFeatureNames();
const std::vector<std::string>& incumbentFeatureNames();

/// A dispatch rollout with a chooser of one's own: at each step `choose(step, partial)` gets
/// the candidates and the schedule so far and returns the index of the candidate to append.
/// Stops when every task is scheduled or no candidate is left (those tasks stay unscheduled).
/// Throws InputError when the chooser returns an index outside the step.
using DispatchChooser = std::function<int(const DecisionStep& step, const Schedule& partial)>;
Schedule dispatchSchedule(const Instance& instance, const DispatchChooser& choose);

/// The dispatch decisions (agent, task) that rebuild `schedule` through the timing engine:
/// each agent keeps its order, tasks come in the order of their engine start times. Every
/// decision is a candidate of its step. Throws std::invalid_argument when the schedule is
/// not structurally valid or cannot be timed.
std::vector<std::pair<int, int>> dispatchDecisions(const Instance& instance,
                                                   const Schedule& schedule);

}  // namespace headstart

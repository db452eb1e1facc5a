// The independent validator: checks every constraint of a schedule against the instance,
// written apart from the timing engine and the MILP so that they check each other. It also
// computes the paper's quality score, eq. (1).
#pragma once

#include <string>
#include <vector>

#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;

/// One broken constraint, machine-readable. kind: "entries" (the schedule has the wrong size),
/// "unassigned", "not-finite", "incapable", "unreachable", "duration" (finish != start +
/// duration; amount: the difference), "early" (starts before its release; amount: how much),
/// "late" (finishes after its deadline; amount: how much), "order" (starts before a
/// predecessor's finish plus wait; other: the predecessor; amount: how much), "overlap"
/// (other: the task it overlaps on its agent; amount: the overlap), "travel" (starts before
/// its agent can arrive; other: where from, empty for the start; amount: how much). Amounts
/// in seconds, 0 where none applies.
struct Violation {
  std::string kind;
  double amount = 0.0;
  std::string other;  ///< the other task's id, where one is involved
};

struct TaskVerdict {
  bool feasible = true;
  std::vector<std::string> reasons;   ///< empty when feasible
  std::vector<Violation> violations;  ///< one per reason, in the same order
};

struct ValidationReport {
  bool feasible = true;  ///< every task feasible
  int numFeasible = 0;
  double makespan = 0.0;           ///< latest finish over assigned tasks
  std::vector<TaskVerdict> tasks;  ///< per task
};

/// Checks: each task done once by an able agent; finish = start + that agent's duration;
/// start >= release; finish <= deadline; order constraints with their waits; per agent no
/// overlap (with every task the agent started earlier), with travel from the start and from
/// the task the agent ends last. Times are compared with an absolute tolerance in seconds.
/// Throws InputError when the instance has no travel data (nothing to check travel against).
ValidationReport validateSchedule(const Instance& instance, const Schedule& schedule,
                                  double toleranceSeconds = 1e-6);

/// The paper's eq. (1): R = (sum_k 1[k feasible] + (1 - t_ms / t_ddl)) / (|T| + 1), with t_ms
/// the makespan and t_ddl the latest deadline. `raw` is the numerator (0 .. |T| + 1, the
/// scale of the paper's figures); `normalized` is R (0 .. 1). Higher is better.
struct QualityScore {
  double raw = 0.0;
  double normalized = 0.0;
};
QualityScore qualityScore(const Instance& instance, const ValidationReport& report);

/// How far a schedule is from feasible: its violations' amounts (seconds late, early, out of
/// order) summed over the instance's latest deadline, clamped to [0, 1]; a violation without
/// an amount (a task left unassigned, an agent that cannot do or reach it) counts as the
/// whole horizon. 0 exactly when the schedule is feasible.
double violationShare(const Instance& instance, const ValidationReport& report);

}  // namespace headstart

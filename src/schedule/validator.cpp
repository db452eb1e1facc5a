#include "headstart/schedule/validator.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <optional>

#include "headstart/core/error.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

ValidationReport validateSchedule(const Instance& instance, const Schedule& schedule, double tol) {
  // Without travel the per-agent checks (overlap, travel) cannot be made, and a verdict
  // without them would call overlapping schedules feasible.
  if (!instance.hasTravel())
    throw InputError(
        "travel: missing: the instance has no travel data, so a schedule cannot be "
        "validated (run `headstart plan` first)");
  const int T = instance.numTasks(), A = instance.numAgents();
  ValidationReport report;
  report.tasks.assign(T, {});
  auto flag = [&](int k, std::string reason, std::string kind, double amount = 0.0,
                  std::string other = "") {
    report.tasks[k].feasible = false;
    report.tasks[k].reasons.push_back(std::move(reason));
    report.tasks[k].violations.push_back({std::move(kind), amount, std::move(other)});
  };
  if (static_cast<int>(schedule.tasks.size()) != T) {
    for (int k = 0; k < T; ++k)
      flag(k, fmt::format("the schedule has {} entries for {} tasks", schedule.tasks.size(), T),
           "entries");
    report.feasible = false;
    return report;
  }
  // Moments and lengths as the user wrote them: an instance imported in minutes, hours or
  // clock times is spoken of in them; plain numbers (seconds) otherwise.
  // Looked up at the first reason written, never on the search's hot path of feasible
  // schedules.
  const Provenance& units = instance.data().provenance;
  std::optional<bool> plainCache;
  auto plain = [&] {
    if (!plainCache) plainCache = !importedTime(units);
    return *plainCache;
  };
  auto f1 = [&](double v) { return plain() ? fmt::format("{:.6g}", v) : userMoment(units, v); };
  auto len = [&](double v) { return plain() ? fmt::format("{:.6g}", v) : userLength(units, v); };

  std::vector<std::vector<int>> byAgent(A);
  for (int k = 0; k < T; ++k) {
    const Task& task = instance.task(k);
    const ScheduledTask& s = schedule.tasks[k];
    if (s.agent < 0 || s.agent >= A) {
      flag(k, "not assigned to any agent", "unassigned");
      continue;
    }
    if (!std::isfinite(s.start) || !std::isfinite(s.finish)) {
      flag(k, "start or finish is not a finite number", "not-finite");
      continue;
    }
    report.makespan = std::max(report.makespan, s.finish);
    const double dur = task.durationSeconds[s.agent];
    if (dur == kCannotDo) {
      flag(k, fmt::format("agent \"{}\" cannot do it", instance.agent(s.agent).id), "incapable");
      continue;
    }
    if (instance.travel().startDistanceMeters[s.agent * T + k] == kUnreachable) {
      flag(k, fmt::format("agent \"{}\" cannot reach it", instance.agent(s.agent).id),
           "unreachable");
      continue;
    }
    byAgent[s.agent].push_back(k);
    if (std::abs(s.finish - (s.start + dur)) > tol)
      flag(k,
           fmt::format("finish {} != start {} + duration {}", f1(s.finish), f1(s.start), len(dur)),
           "duration", s.finish - (s.start + dur));
    if (s.start < task.releaseSeconds - tol)
      flag(k,
           fmt::format("starts at {} before its release {}", f1(s.start), f1(task.releaseSeconds)),
           "early", task.releaseSeconds - s.start);
    if (s.finish > task.deadlineSeconds + tol)
      flag(k,
           fmt::format("finishes at {} after its deadline {}", f1(s.finish),
                       f1(task.deadlineSeconds)),
           "late", s.finish - task.deadlineSeconds);
  }
  for (const OrderConstraint& oc : instance.order()) {
    const ScheduledTask& b = schedule.tasks[oc.before];
    const ScheduledTask& a = schedule.tasks[oc.after];
    if (b.agent < 0 || a.agent < 0) continue;
    if (a.start < b.finish + oc.waitSeconds - tol)
      flag(oc.after,
           fmt::format("starts at {}, before \"{}\" finishes ({}) plus its wait {}", f1(a.start),
                       instance.task(oc.before).id, f1(b.finish), len(oc.waitSeconds)),
           "order", b.finish + oc.waitSeconds - a.start, instance.task(oc.before).id);
  }
  for (int i = 0; i < A; ++i) {
    auto& seq = byAgent[i];
    std::sort(seq.begin(), seq.end(), [&](int x, int y) {
      if (schedule.tasks[x].start != schedule.tasks[y].start)
        return schedule.tasks[x].start < schedule.tasks[y].start;
      return x < y;
    });
    const Agent& agent = instance.agent(i);
    const int f = instance.travel().agentFootprint[i];
    // The agent is busy until the latest finish of the tasks it started earlier (not only
    // the one just before: a short task inside a long one ends first), and it leaves from
    // the task that ends last.
    int busy = -1;
    for (const int k : seq) {
      const ScheduledTask& s = schedule.tasks[k];
      double ready;
      std::string from;
      if (busy < 0) {
        ready = instance.travel().startDistanceMeters[i * T + k] / agent.speedMps;
        from = "its start";
      } else {
        const ScheduledTask& b = schedule.tasks[busy];
        ready = b.finish + instance.travel().taskDistanceMeters[f][busy * T + k] / agent.speedMps;
        from = "\"" + instance.task(busy).id + "\"";
        if (s.start < b.finish - tol)
          flag(k, fmt::format("overlaps \"{}\" on agent \"{}\"", instance.task(busy).id, agent.id),
               "overlap", b.finish - s.start, instance.task(busy).id);
      }
      if (!(s.start >= ready - tol))
        flag(k,
             fmt::format("starts at {}, but agent \"{}\" arrives from {} at {}", f1(s.start),
                         agent.id, from, f1(ready)),
             "travel", std::isfinite(ready - s.start) ? ready - s.start : 0.0,
             busy < 0 ? std::string() : instance.task(busy).id);
      if (busy < 0 || s.finish > schedule.tasks[busy].finish) busy = k;
    }
  }
  for (const auto& t : report.tasks) report.numFeasible += t.feasible ? 1 : 0;
  report.feasible = report.numFeasible == T;
  return report;
}

QualityScore qualityScore(const Instance& instance, const ValidationReport& report) {
  QualityScore score;
  score.raw = report.numFeasible + (1.0 - report.makespan / instance.latestDeadline());
  score.normalized = score.raw / (instance.numTasks() + 1);
  return score;
}

double violationShare(const Instance& instance, const ValidationReport& report) {
  const double horizon = std::max(1e-9, instance.latestDeadline());
  double sum = 0.0;
  for (const TaskVerdict& t : report.tasks)
    for (const Violation& v : t.violations) sum += v.amount > 0 ? v.amount : horizon;
  return std::clamp(sum / horizon, 0.0, 1.0);
}

}  // namespace headstart

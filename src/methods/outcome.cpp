#include "headstart/methods/outcome.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "headstart/milp/formulation.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

nlohmann::json numberOrNull(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// Why a bound this far from the objective is weak, by where it comes from.
std::string weakBoundReason(const ResultSummary& s) {
  switch (s.boundKind) {
    case BoundKind::MakespanLowerBound:
      return "weak bound: the makespan lower bound is the latest earliest finish of any one "
             "task (its release, travel from a depot, its predecessors, its shortest "
             "duration) or the shortest durations shared evenly among the agents; it counts "
             "no travel between tasks and no agent's skills, so a site whose travel or "
             "specialists set the makespan is far above it";
    case BoundKind::Engine:
      return "weak bound: " + s.boundEngine +
             "'s bound when it stopped (the MILP's relaxation of sequencing is loose until "
             "the search closes it); a longer run raises it";
    case BoundKind::None:
      break;
  }
  return {};
}

}  // namespace

ResultSummary summarizeResult(const Instance& instance, const MethodResult& r,
                              MilpObjective objective, const std::string& engine,
                              bool deterministic) {
  ResultSummary s;
  s.deterministic = deterministic;
  s.timeDependent = r.clockDecided;
  const bool proven = r.status == SolveStatus::Optimal || r.status == SolveStatus::Infeasible;
  if (r.stopReason == StopReason::TimeLimit && !proven)
    s.timeDependent.push_back("the run: ended by the time limit");
  if (r.stopReason == StopReason::Interrupted) s.timeDependent.push_back("the run: interrupted");
  s.status = toString(r.status);
  s.stopReason = toString(r.stopReason);
  s.objective = objective;
  s.numTasks = instance.numTasks();
  // The schedule written: a constructive method's or a MILP's as it is (with the on-time
  // objective it may miss deadlines); a search's when feasible, else the least-late one
  // repair reached (none where the instance is proven infeasible).
  const auto info = findMethod(r.method);
  const bool asItIs = r.milp || (info && info->kind == MethodKind::Constructive);
  const Schedule* written = nullptr;
  if (r.schedule && (r.feasible || asItIs))
    written = &*r.schedule;
  else if (r.leastLate && r.status != SolveStatus::Infeasible)
    written = &*r.leastLate;
  if (written && written == (r.leastLate ? &*r.leastLate : nullptr)) {
    s.leastLate = true;
    s.status = toString(SolveStatus::NoSolution);
    s.stopReason = toString(StopReason::NoSolution);
  }
  if (written) {
    s.hasSchedule = true;
    const ValidationReport v = validateSchedule(instance, *written);
    s.feasible = v.feasible;
    for (int k = 0; k < instance.numTasks(); ++k)
      if (!v.tasks[k].feasible) s.lateTasks.push_back(instance.task(k).id);
    switch (objective) {
      case MilpObjective::Makespan:
        s.objectiveValue = v.makespan;
        break;
      case MilpObjective::TotalCompletion:
        s.objectiveValue = totalFinish(*written);
        break;
      case MilpObjective::OnTime:
        if (r.milp && std::isfinite(r.milp->solve.objective))
          s.objectiveValue = r.milp->solve.objective;
        break;
    }
  }
  // The best bound known: the proof engine's, CP-SAT's start's, and (the makespan only) the
  // windows' lower bound, whichever is highest.
  const std::string proofEngine =
      r.escalation ? r.escalation->to : (r.plan ? r.plan->solver : engine);
  if (r.milp && std::isfinite(r.milp->solve.bound)) {
    s.bound = r.milp->solve.bound;
    s.boundKind = BoundKind::Engine;
    s.boundEngine = proofEngine;
  }
  if (objective == MilpObjective::Makespan) {
    if (std::isfinite(r.startBound) && (!s.bound || r.startBound > *s.bound)) {
      s.bound = r.startBound;
      s.boundKind = BoundKind::Engine;
      s.boundEngine = "cpsat";
    }
    const double windows = makespanLowerBound(instance);
    if (!s.bound || windows > *s.bound + 1e-9 * std::max(1.0, std::abs(windows))) {
      s.bound = windows;
      s.boundKind = BoundKind::MakespanLowerBound;
      s.boundEngine.clear();
    }
  }
  // The incumbents, where the run ended with a feasible schedule (a least-late one has none).
  if (s.feasible && !s.leastLate) {
    for (const IncumbentEvent& e : r.trajectory) s.trajectory.emplace_back(e.seconds, e.objective);
    s.secondsToFirst = s.trajectory.empty() ? r.seconds : s.trajectory.front().first;
  }
  // A proven infeasible instance has no schedule to bound.
  if (r.status == SolveStatus::Infeasible && !written) {
    s.bound.reset();
    s.boundKind = BoundKind::None;
    s.boundEngine.clear();
  }
  if (s.feasible && s.objectiveValue && s.bound) {
    s.gap =
        std::max(0.0, (*s.objectiveValue - *s.bound) / std::max(1e-9, std::abs(*s.objectiveValue)));
    if (*s.gap > kWeakBoundGap) s.boundNote = weakBoundReason(s);
  }
  return s;
}

nlohmann::json toJson(const ResultSummary& s) {
  nlohmann::json out = {
      {"objective", numberOrNull(s.objectiveValue)},
      {"objective_kind", toString(s.objective)},
      {"bound", numberOrNull(s.bound)},
      {"bound_kind", enumName(s.boundKind)},
      {"gap", numberOrNull(s.gap)},
      {"status", s.status},
      {"stop_reason", s.stopReason},
      {"feasible", s.feasible},
      {"late_tasks", s.hasSchedule ? nlohmann::json(s.lateTasks) : nlohmann::json(nullptr)}};
  if (s.boundKind == BoundKind::Engine) out["bound_engine"] = s.boundEngine;
  if (!s.boundNote.empty()) out["bound_note"] = s.boundNote;
  if (s.leastLate) out["least_late"] = true;
  out["seconds_to_first"] = numberOrNull(s.secondsToFirst);
  nlohmann::json trajectory = nlohmann::json::array();
  for (const auto& [seconds, value] : s.trajectory) trajectory.push_back({seconds, value});
  out["trajectory"] = trajectory;
  out["repeatable"] = {{"deterministic", s.deterministic},
                       {"time_dependent", !s.timeDependent.empty()},
                       {"why", s.timeDependent}};
  return out;
}

std::string resultLine(const ResultSummary& s, const std::function<std::string(double)>& length) {
  std::string line = "result: " + s.status;
  if (!s.stopReason.empty() && s.stopReason != s.status && s.stopReason != "done")
    line += " (" + s.stopReason + ")";
  const auto value = [&](double v) {
    return s.objective == MilpObjective::OnTime ? fmt::format("{:.6g}", v) : length(v);
  };
  const char* name = s.objective == MilpObjective::Makespan          ? "makespan"
                     : s.objective == MilpObjective::TotalCompletion ? "total completion"
                                                                     : "on-time objective";
  if (s.objectiveValue) line += fmt::format(", {} {}", name, value(*s.objectiveValue));
  if (s.bound) {
    line += ", bound " + value(*s.bound) + " (" +
            (s.boundKind == BoundKind::Engine ? "engine " + s.boundEngine
                                              : std::string(enumName(s.boundKind))) +
            ")";
  } else {
    line += ", no bound";
  }
  if (s.gap) line += fmt::format(", gap {:.2f}%", 100 * *s.gap);
  if (!s.boundNote.empty()) line += " (" + s.boundNote.substr(0, s.boundNote.find(':')) + ")";
  if (!s.hasSchedule)
    line += ", no schedule";
  else if (s.lateTasks.empty())
    line += fmt::format(", all {} tasks on time", s.numTasks);
  else
    line += fmt::format(", {} of {} tasks late{}", s.lateTasks.size(), s.numTasks,
                        s.leastLate ? " (the least-late schedule found)" : "");
  return line;
}

}  // namespace headstart

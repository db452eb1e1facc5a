// One result contract (issue 44): what every method's run says of its result, with the same
// names and words in the schedule file's top level, Python's Result and the CLI's last line:
// the objective of the schedule, the best bound known with its kind, the gap, the status and
// stop reason, the validator's verdict and the tasks it finds late. docs/formats.md
// ("Result contract") defines each field.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "headstart/core/names.hpp"
#include "headstart/methods/method.hpp"

namespace headstart {

/// Where the bound comes from.
enum class BoundKind {
  None,                ///< no bound is known (the on-time objective without a MILP)
  Engine,              ///< proven by an engine: the MILP's (cbc, glpk, highs, cpsat), or
                       ///< CP-SAT's start at the optimum of its rounded model
  MakespanLowerBound,  ///< the windows' bound (makespanLowerBound: the latest earliest finish)
};
template <>
struct EnumNames<BoundKind> {
  static constexpr std::array table = {
      std::pair{BoundKind::None, "none"}, std::pair{BoundKind::Engine, "engine"},
      std::pair{BoundKind::MakespanLowerBound, "makespan-lower-bound"}};
};

/// A gap above this names the bound weak, with the reason (ResultSummary::boundNote).
inline constexpr double kWeakBoundGap = 0.10;

struct ResultSummary {
  std::string status;      ///< SolveStatus's word (optimal, feasible, no-solution, ...)
  std::string stopReason;  ///< StopReason's word
  MilpObjective objective = MilpObjective::Makespan;
  /// The objective's value for the schedule written: the makespan, the total completion
  /// time, or the on-time objective (late tasks weighted above any makespan, plus the
  /// makespan; the MILP's value); nothing without a schedule.
  std::optional<double> objectiveValue;
  std::optional<double> bound;  ///< the best lower bound on the objective known
  BoundKind boundKind = BoundKind::None;
  std::string boundEngine;  ///< with BoundKind::Engine: cbc, glpk, highs or cpsat
  /// (objective - bound) / objective, of a feasible schedule with a bound; else nothing.
  std::optional<double> gap;
  /// Why the bound is weak where the gap exceeds kWeakBoundGap; else empty.
  std::string boundNote;
  bool feasible = false;   ///< the validator's verdict on the schedule written
  bool leastLate = false;  ///< the schedule is the least-late one found, not a feasible one
  bool hasSchedule = false;
  int numTasks = 0;
  /// The ids of the tasks the validator finds not done as the instance asks (late, or
  /// breaking an order or a skill), in task order; empty when feasible or without a schedule.
  std::vector<std::string> lateTasks;
  /// Whether the run repeats for its seed on any machine: `deterministic` (--deterministic),
  /// and what the clock decided (MethodResult::clockDecided, and the time limit where it
  /// ended the run); empty: nothing did, so the same command gives the same schedule.
  bool deterministic = false;
  std::vector<std::string> timeDependent;
  /// When the run had its first schedule (seconds on the method's clock: the time to a
  /// feasible schedule, what tight sites ask), and every improving one after it as
  /// (seconds, objective); nothing and empty where the run found none.
  std::optional<double> secondsToFirst;
  std::vector<std::pair<double, double>> trajectory;
};

/// The contract of a method's result. `engine` names the proof's engine where the result
/// carries no plan (the context's --solver); `objective` is the run's.
ResultSummary summarizeResult(const Instance& instance, const MethodResult& result,
                              MilpObjective objective, const std::string& engine,
                              bool deterministic = false);

/// The contract's fields as the schedule file's top level has them: objective, bound,
/// bound_kind, bound_engine (kind engine only), gap, bound_note (weak bounds only), status,
/// stop_reason, feasible, late_tasks (null values where unknown), `repeatable`
/// ({"deterministic", "time_dependent", "why": [...]}), `seconds_to_first` and `trajectory`
/// ([[seconds, objective], ...]).
nlohmann::json toJson(const ResultSummary& summary);

/// The CLI's last line: "result: feasible (time-limit), makespan 150.5 s, bound 148.2 s
/// (engine highs), gap 1.55%, all 100 tasks on time". `length` writes a time length in the
/// user's unit (seconds, or the import's minutes or hours).
std::string resultLine(const ResultSummary& summary,
                       const std::function<std::string(double)>& length);

}  // namespace headstart

#include "headstart/milp/conflict.hpp"

#include <chrono>
#include <numeric>

#include "headstart/core/interrupt.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/validator.hpp"

namespace headstart {

namespace {

enum class Verdict { Infeasible, Feasible, Unknown };

// CP-SAT's look for a witness schedule before the exact proof, seconds at most.
constexpr double kWitnessSeconds = 1.0;

}  // namespace

const char* toString(ConflictResult::Outcome outcome) {
  switch (outcome) {
    case ConflictResult::Outcome::Conflict:
      return "conflict";
    case ConflictResult::Outcome::Feasible:
      return "feasible";
    case ConflictResult::Outcome::Unknown:
      break;
  }
  return "unknown";
}

ConflictResult findConflict(const Instance& instance, const ConflictOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  ConflictResult result;
  result.engine = !options.solver.empty()      ? options.solver
                  : highsUnavailable().empty() ? std::string("highs")
                                               : std::string("cbc");
  const bool cpsat = cpsatUnavailable().empty();
  // One sub-instance decided: bound propagation's proof first (instant); then a schedule, if
  // one is found quickly, the validator's word that it is feasible (cEDF's, then CP-SAT's
  // hard model for a moment: a witness, never a proof of infeasibility, its model being
  // rounded); then the MILP's exact proof with hard deadlines, within what is left.
  const auto decide = [&](const std::vector<int>& tasks) {
    ++result.proofs;
    const Instance sub = taskSubset(instance, tasks);
    if (!boundPropagationInfeasibility(sub).empty()) return Verdict::Infeasible;
    if (validateSchedule(sub, ConstraintAwareEdfPolicy().schedule(sub)).feasible)
      return Verdict::Feasible;
    double left = options.timeLimitSeconds - elapsed();
    if (left <= 0.05 || interruptRequested()) return Verdict::Unknown;
    if (cpsat) {
      MilpSolveOptions w;
      w.solver = "cpsat";
      w.objective = MilpObjective::Makespan;
      w.solverOptions.timeLimitSeconds = std::min(left, kWitnessSeconds);
      w.solverOptions.onIncumbent = [](const IncumbentEvent&) { return false; };
      const MilpScheduleResult r = solveSchedulingMilp(sub, w);
      if (r.schedule && validateSchedule(sub, *r.schedule).feasible) return Verdict::Feasible;
      left = options.timeLimitSeconds - elapsed();
      if (left <= 0.05 || interruptRequested()) return Verdict::Unknown;
    }
    MilpSolveOptions o;
    o.solver = result.engine;
    o.objective = MilpObjective::Makespan;
    o.solverOptions.timeLimitSeconds = left;
    o.solverOptions.threads = std::max(1, options.threads);
    // Any schedule answers: the first incumbent ends the solve.
    o.solverOptions.onIncumbent = [](const IncumbentEvent&) { return false; };
    const MilpScheduleResult r = solveSchedulingMilp(sub, o);
    if (r.solve.status == SolveStatus::Infeasible) return Verdict::Infeasible;
    if (r.schedule) return Verdict::Feasible;
    return Verdict::Unknown;
  };
  std::vector<int> core(static_cast<std::size_t>(instance.numTasks()));
  std::iota(core.begin(), core.end(), 0);
  const Verdict whole = decide(core);
  if (whole != Verdict::Infeasible) {
    result.outcome = whole == Verdict::Feasible ? ConflictResult::Outcome::Feasible
                                                : ConflictResult::Outcome::Unknown;
    result.seconds = elapsed();
    return result;
  }
  // The deletion filter, in chunks: a run of tasks whose removal leaves an infeasible rest
  // goes; halving the chunk down to one task. A task kept at chunk one is needed: its removal
  // left a feasible rest, and every later removal only shrinks that rest.
  bool complete = true;
  for (std::size_t chunk = std::max<std::size_t>(1, core.size() / 2);;
       chunk = std::max<std::size_t>(1, chunk / 2)) {
    for (std::size_t at = 0; at < core.size();) {
      const std::size_t end = std::min(core.size(), at + chunk);
      std::vector<int> rest(core.begin(), core.begin() + static_cast<std::ptrdiff_t>(at));
      rest.insert(rest.end(), core.begin() + static_cast<std::ptrdiff_t>(end), core.end());
      const Verdict v = rest.empty() ? Verdict::Feasible : decide(rest);
      if (v == Verdict::Infeasible) {
        core = std::move(rest);
      } else {
        if (v == Verdict::Unknown && chunk == 1) complete = false;
        at = end;
      }
    }
    if (chunk == 1) break;
  }
  result.outcome = ConflictResult::Outcome::Conflict;
  result.tasks = core;
  result.minimal = complete;
  result.explanation = boundPropagationInfeasibility(taskSubset(instance, core));
  result.seconds = elapsed();
  return result;
}

}  // namespace headstart

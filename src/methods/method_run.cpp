// The clock of a method run and the helpers its stages share.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

Stopwatch clockFor(const MethodContext& ctx) {
  Stopwatch w;
  w.callback = ctx.onIncumbent;
  w.firstFeasible = ctx.firstFeasible;
  w.onStage = ctx.onStage;
  w.onSchedule = ctx.onBetterSchedule;
  return w;
}

// The gap rule: (makespan - bound) / makespan within the context's relative gap.
bool withinGap(const MethodContext& ctx, double ms, double bound) {
  return ctx.relativeGap > 0 && std::isfinite(bound) && ms > 0 &&
         (ms - bound) / ms <= ctx.relativeGap + 1e-12;
}

// The makespan lower bound proves a schedule optimal when the schedule reaches it (up to
// rounding: the bound and the timing engine add the same travel times and durations).
double boundTarget(double bound) {
  return bound + 1e-9 * std::max(1.0, bound);
}
bool atBound(const Schedule& s, double bound) {
  return makespan(s) <= boundTarget(bound);
}

// The validator's verdict on the result's schedule, and the status that follows from it for
// methods that prove nothing.
void judge(const Instance& instance, MethodResult& r) {
  if (!r.schedule) {
    r.feasible = false;
    return;
  }
  const ValidationReport v = validateSchedule(instance, *r.schedule);
  r.feasible = v.feasible;
  r.makespan = v.makespan;
}

std::optional<Schedule> betterSchedule(const Instance& instance, const SchedulingMilp& milp,
                                       const std::vector<double>& solution, double than) {
  if (solution.empty()) return std::nullopt;
  SchedulingMilp::ReadBack back = milp.scheduleFrom(solution);
  if (!back.problem.empty() || !validateSchedule(instance, back.schedule).feasible ||
      !(makespan(back.schedule) < than - 1e-9))
    return std::nullopt;
  return std::move(back.schedule);
}

bool adoptStart(Schedule s, const char* stage, const Stopwatch& clock, MethodResult& r) {
  r.trajectory.push_back({clock(), makespan(s), -kInf});
  if (clock.onSchedule) clock.onSchedule(s);
  r.usedStart = std::move(s);
  r.bestStage = stage;
  return clock.notify(r.trajectory.back().seconds, r.trajectory.back().objective);
}

// Just above a makespan: the margin of every cutoff and bound the pipelines derive from a
// schedule, so that the schedule itself stays inside what they allow.
double justAbove(double ms) {
  return ms + std::max(1e-6, 1e-6 * ms);
}

// The shipped model of a learned policy that fits the instance: for BC+RL the one trained
// at the largest size the instance reaches (bcrl500 from 250 tasks, bcrl100 from 50; those
// shipped), else the policy's own (10 x 20). docs/benchmarks.md, "A model per scale".
std::string shippedModelFor(const std::string& policy, const Instance& instance) {
  if (policy == "bcrl") {
    static constexpr std::pair<int, const char*> kBySize[] = {{250, "bcrl500"}, {50, "bcrl100"}};
    for (const auto& [fromTasks, name] : kBySize) {
      if (instance.numTasks() < fromTasks) continue;
      try {
        return findShippedModel(name);
      } catch (const InputError&) {
      }
    }
  }
  return findShippedModel(policy);
}

// How long past its limit a MILP child of the method may run before it is killed: a tenth of
// the budget's grace, the rest left for reading back, writing and the program's exit.
double killAfterBudget(const MethodContext& ctx) {
  return 0.1 * budgetGraceSeconds(ctx.timeLimitSeconds);
}

// A learned policy's predicted assignment, made as ctx.prediction says.
AssignmentPrediction predictionOf(const std::string& model, const Instance& instance,
                                  const MethodContext& ctx) {
  const auto policy = sharedModel(model);
  return ctx.prediction.mode == PredictionMode::Softmax
             ? policy->predictSoftmax(instance)
             : policy->predictAssignments(instance, ctx.prediction.samples, ctx.seed);
}

std::string stageModel(const MethodContext& ctx, const std::string& policy) {
  return !ctx.model.empty() && ctx.startMethod == policy ? ctx.model : findShippedModel(policy);
}

}  // namespace headstart::detail

namespace headstart {

bool HeadStartReport::empty() const {
  return !repair && !startRollouts && !restarts && !lowerBound && !guidance && !lns &&
         !trustRegion && !localBranching && !seconds && proofSkipped.empty() && !proofBound &&
         !branching && !handOff && !cutoff;
}

}  // namespace headstart

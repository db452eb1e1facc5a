// The trust-region stage (predict-and-search, Han et al. 2023) before a pipeline's proof.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/search/trust_region.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

// Predict-and-search: the trust-region MILP around the policy's predicted assignment, solved
// before the proof; a better schedule from it becomes r.usedStart.
void trustRegionStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                      MethodResult& r) {
  const double begin = clock();
  const std::string model = stageModel(ctx, ctx.trustRegion.policy);
  const AssignmentPrediction pred = predictionOf(model, instance, ctx);
  // On the model the polished start bounds, as the proof does (the same margin, so that the
  // start stays in it): with the bounds on, every latest finish is at most its makespan.
  const double bound = ctx.proof.bounds && r.usedStart ? justAbove(makespan(*r.usedStart)) : kInf;
  const SchedulingMilp milp(instance, ctx.milp.formulation, MilpObjective::Makespan, bound);
  const int count = static_cast<int>(std::lround(ctx.trustRegion.share * instance.numTasks()));
  const TrustRegion region =
      trustRegionFrom(milp, pred.probability, pred.numAgents, pred.numTasks, count,
                      static_cast<int>(std::ceil(ctx.trustRegion.delta * count)));
  const MilpModel model2 = withTrustRegion(milp, region);
  SolverOptions so = ctx.milp.solverOptions;
  so.timeLimitSeconds =
      std::max(0.01, std::min(ctx.trustRegion.seconds, ctx.timeLimitSeconds - clock()));
  so.onIncumbent = nullptr;
  so.onProgress = nullptr;
  so.killAfterSeconds = killAfterBudget(ctx);
  // Only a better schedule than the polished one is of use: the start's makespan is a cutoff;
  // and, as in the pipelines' proof, CBC's preprocessing costs more than it buys here.
  if (r.usedStart)
    so.cutoff = makespan(*r.usedStart) - 1e-6 * std::max(1.0, makespan(*r.usedStart));
  so.preprocess = ctx.proof.preprocess == Preprocess::On;
  // The polished start is its MIP start when it lies in the region.
  std::optional<MilpStart> start;
  if (r.usedStart) {
    const SchedulingMilp::StartVector v = milp.valuesOf(*r.usedStart);
    if (v.problem.empty() && model2.worstViolation(v.x).first <= 1e-6)
      start = milp.startFrom(*r.usedStart, WarmStartMode::Full);
  }
  const auto solver = makeSolver(ctx.milp.solver);
  if (!solver) throw InputError("trust region: unknown solver \"" + ctx.milp.solver + "\"");
  const SolveResult s = solver->solve(model2, so, start ? &*start : nullptr);
  TrustRegionReport info;
  info.policy = ctx.trustRegion.policy;
  info.model = std::filesystem::path(model).filename().string();
  info.prediction = ctx.prediction.mode;
  info.tasks = static_cast<int>(region.tasks.size());
  info.delta = region.delta;
  info.startInside = start.has_value();
  info.makespanBound = bound;
  info.columns = static_cast<int>(model2.columns.size());
  info.status = s.status;
  info.objective = s.objective;
  info.nodes = s.nodes;
  if (auto better =
          betterSchedule(instance, milp, s.solution, r.usedStart ? makespan(*r.usedStart) : kInf)) {
    info.improved = true;
    adoptStart(std::move(*better), "trust-region", clock, r);
  }
  info.seconds = clock() - begin;
  r.headStart.trustRegion = std::move(info);
}

}  // namespace headstart::detail

namespace headstart {

const OptionSet<TrustRegionOptions>& trustRegionOptionSet() {
  static const OptionSet<TrustRegionOptions> set = [] {
    OptionSet<TrustRegionOptions> s("trust region");
    s.choice("trust-region", &TrustRegionOptions::policy, {"", "bc", "bcrl"},
             "repair+milp, lns+milp: predict-and-search before the proof, a MILP where the "
             "tasks a learned policy (bc or bcrl) is surest of keep its agent (all but a few); "
             "its schedule becomes the proof's start, the proof stays exact")
        .number("trust-region-share", &TrustRegionOptions::share, 0, 1,
                "--trust-region: the share of the tasks, those the policy is surest of, that "
                "keep its predicted agent")
        .number("trust-region-delta", &TrustRegionOptions::delta, 0, 1,
                "--trust-region: how many of those may change agent after all, as a share of "
                "them (rounded up)")
        .number("trust-region-time", &TrustRegionOptions::seconds, 0.01, 1e6,
                "--trust-region: seconds for its MILP at most");
    return s;
  }();
  return set;
}

}  // namespace headstart

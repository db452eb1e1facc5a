// The LNS stage: large-neighbourhood search over sub-MILPs from the repaired start,
// optionally guided by a learned policy's predicted assignment.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/learn/hood_selector.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

long long deterministicLnsIterations(const Instance& instance, double budgetSeconds) {
  // Measured here (2-core machine, one worker, node-capped sub-MILPs, 20 x 100 default
  // site): about kDeterministicSubMilpsPerSecond at 100 tasks (15 in 15.9 s), fewer with more
  // tasks; half that rate, so that a loaded or slower machine still ends by the count.
  const double perSecond =
      0.5 * kDeterministicSubMilpsPerSecond * 100.0 / std::max(100, instance.numTasks());
  return std::max(1LL, std::llround(perSecond * budgetSeconds));
}

void lnsStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
              MethodResult& r, double seconds, long long stall, double bound) {
  LnsOptions lo;
  lo.seed = ctx.seed;
  // The LNS's share, within what is left of the budget after the start and repair.
  lo.timeLimitSeconds = std::max(0.0, std::min(seconds, ctx.timeLimitSeconds - clock()));
  lo.maxStall = stall;
  lo.maxIterations = ctx.lns.iterations;
  // --deterministic without an iteration count: a budget in work units, sub-MILPs in
  // proportion to the whole budget (never to what the clock has left).
  if (ctx.lns.deterministic && lo.maxIterations == 0)
    lo.maxIterations = deterministicLnsIterations(instance, ctx.timeLimitSeconds);
  lo.workers = std::max(1, ctx.milp.solverOptions.threads);
  lo.deterministic = ctx.lns.deterministic;
  lo.acrossRanks = ctx.lns.acrossRanks;
  // With a gap rule, LNS stops at a makespan within the gap of the lower bound.
  lo.targetMakespan =
      ctx.relativeGap > 0
          ? std::max(boundTarget(bound), bound / (1.0 - std::min(ctx.relativeGap, 0.999)))
          : boundTarget(bound);
  if (!ctx.lns.guidance.empty()) {
    const double before = clock();
    const std::string model = stageModel(ctx, ctx.lns.guidance);
    const AssignmentPrediction pred = predictionOf(model, instance, ctx);
    lo.learned = predictedNeighbourhood(pred.probability, pred.numAgents, pred.numTasks);
    double meanConfidence = 0.0;
    for (int k = 0; k < instance.numTasks(); ++k)
      meanConfidence += pred.confidence(k) / instance.numTasks();
    GuidanceReport g;
    g.policy = ctx.lns.guidance;
    g.model = std::filesystem::path(model).filename().string();
    g.prediction = ctx.prediction.mode;
    g.samples = pred.samples;
    g.meanConfidence = meanConfidence;
    g.seconds = clock() - before;
    r.headStart.guidance = std::move(g);
    lo.timeLimitSeconds = std::max(0.0, lo.timeLimitSeconds - (clock() - before));
  }
  std::string selectorFile;
  double selectorSeconds = 0.0;
  if (!ctx.lns.selector.empty()) {
    const double before = clock();
    selectorFile = std::filesystem::exists(ctx.lns.selector) ? ctx.lns.selector
                                                             : findShippedModel(ctx.lns.selector);
    lo.selector = HoodSelector::load(selectorFile)->chooser(instance);
    selectorSeconds = clock() - before;
    lo.timeLimitSeconds = std::max(0.0, lo.timeLimitSeconds - selectorSeconds);
  }
  const double at = clock();
  if (clock.watching())
    lo.onIncumbent = [&clock, at](double t, double ms) { return clock.notify(at + t, ms); };
  lo.onBetterSchedule = clock.onSchedule;
  if (ctx.onProgress) {
    lo.progressSeconds = ctx.progressSeconds;
    lo.onProgress = [&ctx, at, lb = makespanLowerBound(instance)](double t, long long it,
                                                                  double ms) {
      ctx.onProgress({at + t, "lns", ms, lb, static_cast<double>(it)});
    };
  }
  clock.say("lns", fmt::format("started from makespan {:.2f} ({:.2f} s at most)",
                               makespan(*r.usedStart), lo.timeLimitSeconds));
  const LnsResult lr = improveByLns(instance, *r.usedStart, lo);
  clock.say("lns", fmt::format("makespan {:.2f} -> {:.2f} in {} sub-MILPs and {} insertion "
                               "steps, {} improvements ({:.2f} s, {})",
                               lr.startMakespan, lr.makespan, lr.iterations, lr.insertionSteps,
                               lr.improvements, lr.seconds, toString(lr.stopReason)));
  for (const auto& e : lr.trajectory) r.trajectory.push_back({at + e.seconds, e.objective, -kInf});
  if (lr.improvements > 0) r.bestStage = "lns";
  r.usedStart = lr.schedule;
  LnsReport l;
  l.startMakespan = lr.startMakespan;
  l.makespan = lr.makespan;
  l.iterations = lr.iterations;
  l.insertionSteps = lr.insertionSteps;
  l.improvements = lr.improvements;
  l.seconds = lr.seconds;
  l.seed = ctx.seed;
  l.stopReason = lr.stopReason;
  l.trajectory = lr.trajectory;
  l.neighbourhoods = lr.neighbourhoods;
  l.workers = lr.workers;
  l.deterministic = lr.deterministic;
  l.workerStats = lr.workerStats;
  l.selector = selectorFile.empty() ? "" : std::filesystem::path(selectorFile).filename().string();
  l.selectorSeconds = selectorSeconds;
  r.headStart.lns = std::move(l);
  if (lr.stopReason == StopReason::TimeLimit)
    r.clockDecided.push_back(
        fmt::format("lns: stopped by the clock after {} sub-MILPs{}", lr.iterations,
                    lo.maxIterations > 0 ? fmt::format(" of {}", lo.maxIterations) : ""));
  else if (!ctx.lns.deterministic && lr.iterations > 0)
    r.clockDecided.push_back(
        "lns: sub-MILPs capped by seconds (--deterministic caps them by "
        "nodes)");
  r.stopReason = clock.stopped ? clock.why : lr.stopReason;
  if (lr.stopReason == StopReason::Target) {
    if (atBound(*r.usedStart, bound)) {
      r.status = SolveStatus::Optimal;
      r.stopReason = StopReason::Bound;
    } else {
      r.stopReason = StopReason::Gap;
    }
  }
}

}  // namespace headstart::detail

namespace headstart {

const OptionSet<LnsStageOptions>& lnsOptionSet() {
  static const OptionSet<LnsStageOptions> set = [] {
    OptionSet<LnsStageOptions> s("lns");
    s.shared<double>("head-start-time", &LnsStageOptions::headStartSeconds)
        .number("head-start-stall", &LnsStageOptions::headStartStall, 0, 1e9,
                "lns+milp: end the LNS before the proof after this many sub-MILPs in a row "
                "without improvement (0: none)")
        .number("lns-iterations", &LnsStageOptions::iterations, 0, 1e12,
                "LNS sub-MILPs at most (0: until its time is up); with node-capped sub-solves a "
                "bound here makes LNS deterministic for a seed")
        .flag("deterministic", &LnsStageOptions::deterministic,
              "a run that repeats for a seed and --threads on any machine: a budget in work "
              "units (without --lns-iterations, LNS sub-MILPs in proportion to --time-limit; "
              "CP-SAT's deterministic time on one worker), parallel LNS in synchronous "
              "rounds merged in worker order, every sub-MILP capped by nodes, repair not "
              "raced; the schedule file's `repeatable` says what the clock still decided "
              "(default: asynchronous, by the clock)")
        .text("lns-selector", &LnsStageOptions::selector,
              "a trained neighbourhood selector (model file, or a shipped model's name): one "
              "more LNS neighbourhood that frees the tasks it scores highest for the incumbent "
              "(train it with hood-samples and train hoods)")
        .choice("lns-guidance", &LnsStageOptions::guidance, {"", "bc", "bcrl"},
                "guide LNS by a learned policy's predicted assignment (bc or bcrl): an extra "
                "neighbourhood frees the tasks it doubts or the incumbent contradicts");
    return s;
  }();
  return set;
}

const OptionSet<PredictionOptions>& predictionOptionSet() {
  static const OptionSet<PredictionOptions> set = [] {
    OptionSet<PredictionOptions> s("prediction");
    s.choice<PredictionMode>(
         "prediction", &PredictionOptions::mode,
         "how a learned policy's predicted assignment (for --lns-guidance, --trust-region and "
         "--proof-branching bc|bcrl) is made: rollouts (the shares of --prediction-samples "
         "sampled rollouts) or softmax (the network's softmax over each task's agents in the "
         "greedy rollout: one rollout, no sampling)")
        .number("prediction-samples", &PredictionOptions::samples, 1, 10000,
                "rollouts of the learned policy's predicted assignment (their time counts)");
    return s;
  }();
  return set;
}

}  // namespace headstart

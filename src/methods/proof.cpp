// The proof stage: the full MILP, cold (`milp`) or after a head start (a pipeline's proof),
// with the hand-off, bounds and branching hints of ProofOptions.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <numeric>
#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

namespace {

// The start handed to the full MILP: the polished one after a head start, else the raw one.
std::optional<WarmStart> handedStart(const MethodContext& ctx, const MethodResult& r) {
  const std::optional<Schedule>& handed = r.usedStart ? r.usedStart : r.rawStart;
  if (!handed) return std::nullopt;
  WarmStart start{*handed, ctx.startMode, r.startSource};
  if (r.usedStart) start.source += r.headStart.lns ? "+lns" : "+repair";
  return start;
}

// The budget, preprocessing, cutoff and bounds of the proof. Returns the cutoff (kInf: none);
// a cutoff-only hand-off drops the MIP start.
double setUpProof(const MethodContext& ctx, const Stopwatch& clock, MethodResult& r, bool pipeline,
                  const std::vector<MilpSolveOptions::AssignmentRow>& localCuts,
                  MilpSolveOptions& o, std::optional<WarmStart>& start) {
  o.solverOptions.timeLimitSeconds = std::max(0.01, ctx.timeLimitSeconds - clock());
  // With escalation, this engine has `after` seconds; the second one the rest.
  if (escalates(ctx))
    o.solverOptions.timeLimitSeconds =
        std::min(o.solverOptions.timeLimitSeconds, std::max(0.01, ctx.escalation.after));
  // A solver process still running at the end of the budget is stopped, then killed a tenth
  // of the budget's grace later (its best streamed incumbent kept): the rest of the grace is
  // for reading back, writing the result and the program's exit (measured 0.64 to 0.9 s from
  // the kill to the end of the command at 20 x 100).
  o.solverOptions.killAfterSeconds = killAfterBudget(ctx);
  // A pipeline's proof skips CBC's preprocessing unless told otherwise (see
  // ProofOptions::preprocess); `milp`, cold or with a raw start, keeps CBC's default.
  if (ctx.proof.preprocess == Preprocess::Off ||
      (ctx.proof.preprocess == Preprocess::Auto && pipeline))
    o.solverOptions.preprocess = false;
  else if (ctx.proof.preprocess == Preprocess::On)
    o.solverOptions.preprocess = true;
  // The cutoff hand-off: only for the makespan objective and a feasible (polished) start.
  // With local branching's cuts the start lies outside the proof's model: the cutoff alone
  // carries it.
  const bool cutoff = r.usedStart && o.objective == MilpObjective::Makespan &&
                      (ctx.proof.handOff == HandOff::Cutoff || ctx.proof.handOff == HandOff::Both ||
                       !localCuts.empty());
  o.assignmentRows = localCuts;
  double cutoffValue = kInf;
  if (cutoff) {
    cutoffValue = justAbove(makespan(*r.usedStart));
    o.solverOptions.cutoff = cutoffValue;
    if (ctx.proof.handOff == HandOff::Cutoff || !localCuts.empty()) start.reset();
  }
  // The bounds the polished start implies: no better schedule finishes any task after its
  // makespan (the same margin as the cutoff, so the start itself stays in the model).
  if (pipeline && ctx.proof.bounds && r.usedStart && o.objective == MilpObjective::Makespan &&
      o.formulation == Formulation::Strong) {
    o.makespanBound = justAbove(makespan(*r.usedStart));
    r.headStart.proofBound = o.makespanBound;
  }
  if (ctx.relativeGap > 0) o.solverOptions.relativeGap = ctx.relativeGap;
  return cutoffValue;
}

// Branching hints: the start's assignment, or a learned policy's prediction (its time counts).
void addBranchingHints(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                       MethodResult& r, MilpSolveOptions& o) {
  const double begin = clock();
  const std::string policy = enumName(ctx.proof.branching);
  BranchingReport info;
  info.source = ctx.proof.branching;
  if (ctx.proof.branching != ProofBranching::Start) info.prediction = ctx.prediction.mode;
  if (ctx.proof.branching == ProofBranching::Start && r.usedStart) {
    for (int k = 0; k < instance.numTasks(); ++k)
      o.assignmentHints.push_back({r.usedStart->tasks[k].agent, k, 1, 1});
  } else if (ctx.proof.branching != ProofBranching::Start) {
    const AssignmentPrediction pred = predictionOf(stageModel(ctx, policy), instance, ctx);
    std::vector<int> tasks(pred.numTasks);
    std::iota(tasks.begin(), tasks.end(), 0);
    std::stable_sort(tasks.begin(), tasks.end(),
                     [&pred](int a, int b) { return pred.confidence(a) > pred.confidence(b); });
    for (std::size_t rank = 0; rank < tasks.size(); ++rank)
      o.assignmentHints.push_back(
          {pred.likeliestAgent(tasks[rank]), tasks[rank], static_cast<int>(rank) + 1, 1});
  }
  info.seconds = clock() - begin;
  r.headStart.branching = info;
}

// The MILP's incumbents to the callback and its progress to the context, on the method's
// clock; with another objective than the makespan they are compared among themselves only.
void watchProof(const MethodContext& ctx, const Stopwatch& clock, bool pipeline,
                MilpSolveOptions& o) {
  if (o.objective != MilpObjective::Makespan) clock.best = kInf;
  if (clock.watching())
    // On the method's clock as the events arrive (the solver's own starts after the build).
    o.solverOptions.onIncumbent = [&clock](const IncumbentEvent& e) {
      return clock.notify(clock(), e.objective);
    };
  if (ctx.onProgress) {
    o.solverOptions.progressIntervalSeconds = ctx.progressSeconds;
    o.solverOptions.onProgress = [&ctx, &clock, pipeline](const ProgressEvent& e) {
      ctx.onProgress({clock(), pipeline ? "proof" : "milp", e.objective, e.bound, e.nodes});
    };
  }
}

// Builds and solves the MILP. After a head start, a model the solver cannot take (too large,
// out of memory) is a failed proof, not an error: the head start's schedule stands.
MilpScheduleResult solveProof(const Instance& instance, const MilpSolveOptions& o,
                              const std::optional<WarmStart>& start, const MethodResult& r) {
  MilpScheduleResult m;
  try {
    m = solveSchedulingMilp(instance, o, start ? &*start : nullptr);
  } catch (const InputError& e) {
    if (!r.usedStart) throw;
    m = {};
    m.solve.status = SolveStatus::Error;
    m.solve.message = std::string("the proof could not start: ") + e.what();
  } catch (const std::bad_alloc&) {
    m = {};
    m.solve.status = SolveStatus::Error;
    m.solve.message = "the proof ran out of memory building its model";
  }
  return m;
}

// The solver's trajectory and times onto the method's clock (the solver's starts once the
// model is built, `offset` + build seconds).
void onMethodClock(MilpScheduleResult& m, double offset, MethodResult& r) {
  const double solveAt = offset + m.buildSeconds;
  for (const auto& e : m.solve.trajectory)
    if (r.trajectory.empty() || e.objective < r.trajectory.back().objective - 1e-9)
      r.trajectory.push_back({solveAt + e.seconds, e.objective, e.bound});
  // A solver's last incumbent can be missing from its events (CBC finds some in places its
  // event handler does not see): the trajectory ends with the solution returned.
  if (std::isfinite(m.solve.objective) &&
      (r.trajectory.empty() || m.solve.objective < r.trajectory.back().objective - 1e-9))
    r.trajectory.push_back({std::max(r.trajectory.empty() ? 0.0 : r.trajectory.back().seconds,
                                     solveAt + std::min(m.solve.secondsToBest, m.solve.seconds)),
                            m.solve.objective, m.solve.bound});
  m.solve.seconds += solveAt;
  m.solve.secondsToBest += solveAt;
  m.solve.secondsToProof += solveAt;
  m.solve.secondsToFirst = r.trajectory.empty() ? kInf : r.trajectory.front().seconds;
}

// Best so far, always: the proof may end without an incumbent of its own (a time limit, a
// killed or failed solver process, an interrupt) or with a worse one than the head start's (a
// start the solver did not take): the polished start is then the answer.
void keepTheBest(const Instance& instance, const MilpScheduleResult& m, const std::string& stage,
                 MethodResult& r) {
  r.status = m.solve.status;
  r.schedule = m.schedule;
  const std::string stageBefore = r.bestStage;
  if (r.schedule) r.bestStage = stage;
  const bool proofBetter =
      r.schedule &&
      (!r.usedStart || (validateSchedule(instance, *r.schedule).feasible &&
                        makespan(*r.schedule) <=
                            makespan(*r.usedStart) + 1e-6 * std::max(1.0, makespan(*r.usedStart))));
  if (r.usedStart && !proofBetter && r.status != SolveStatus::Infeasible) {
    r.schedule = r.usedStart;
    r.bestStage = stageBefore;
    // Optimal without a schedule of its own: the cutoff proved the polished start optimal.
    // Optimal with a worse schedule than the start's would be a wrong proof: not claimed.
    if ((r.status == SolveStatus::Optimal && m.schedule) || r.status == SolveStatus::Error ||
        r.status == SolveStatus::NoSolution)
      r.status = SolveStatus::Feasible;
  }
}

// Why the proof ended, from its status and the solve's own record.
StopReason proofStopReason(const MethodResult& r, const Stopwatch& clock, bool proofFailed,
                           long long nodeLimit) {
  switch (r.status) {
    case SolveStatus::Optimal:
      return StopReason::Optimal;
    case SolveStatus::Infeasible:
      return StopReason::Infeasible;
    case SolveStatus::Interrupted:
      return StopReason::Interrupted;
    case SolveStatus::Error:
      return StopReason::Error;
    default:
      break;
  }
  // The head start's schedule stands; the proof's failure is why the method ended.
  if (proofFailed) return StopReason::ProofFailed;
  const SolveResult& s = r.milp->solve;
  if (s.stoppedByCallback) return clock.why == StopReason::None ? StopReason::Callback : clock.why;
  if (s.stoppedByGap) return StopReason::Gap;
  return s.nodes > 0 && nodeLimit > 0 && s.nodes >= nodeLimit ? StopReason::NodeLimit
                                                              : StopReason::TimeLimit;
}

}  // namespace

// The full MILP with whatever start there is, on the method's clock.
void proofStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                MethodResult& r, bool pipeline, const char* name) {
  std::vector<MilpSolveOptions::AssignmentRow> localCuts;
  if (pipeline && ctx.proof.handOff == HandOff::Local && r.usedStart) {
    localCuts = localBranchingStage(instance, ctx, clock, r);
    if (atBound(*r.usedStart, makespanLowerBound(instance))) {
      // Local branching reached the makespan lower bound: optimal, no proof needed.
      r.schedule = r.usedStart;
      r.status = SolveStatus::Optimal;
      r.stopReason = StopReason::Bound;
      return;
    }
  }
  std::optional<WarmStart> start = handedStart(ctx, r);
  const double offset = clock();
  MilpSolveOptions o = ctx.milp;
  const double cutoffValue = setUpProof(ctx, clock, r, pipeline, localCuts, o, start);
  if (pipeline && ctx.proof.branching != ProofBranching::Off)
    addBranchingHints(instance, ctx, clock, r, o);
  watchProof(ctx, clock, pipeline, o);
  const std::string stageName = name ? name : pipeline ? "proof" : "milp";
  clock.say(stageName,
            fmt::format("building the model ({} x {}{})", instance.numAgents(), instance.numTasks(),
                        start ? ", start " + start->source : std::string()));
  MilpScheduleResult m = solveProof(instance, o, start, r);
  if (r.headStart.branching) r.headStart.branching->hints = m.numBranchingHints;
  if (std::isfinite(cutoffValue)) {
    r.headStart.handOff = ctx.proof.handOff;
    r.headStart.cutoff = cutoffValue;
    // Nothing below the cutoff: the polished start is optimal (within the cutoff's margin),
    // and that is what the search proved.
    if (m.solve.status == SolveStatus::Infeasible) {
      m.solve.status = SolveStatus::Optimal;
      m.solve.bound = m.solve.objective = makespan(*r.usedStart);
      m.solve.gap = 0.0;
      m.solve.secondsToProof = m.solve.seconds;
      m.solve.message = "nothing beats the cutoff: the polished start is optimal";
    }
  }
  clock.say(
      stageName,
      fmt::format(
          "{} after {:.2f} s ({} columns, built in {:.2f} s): objective {}, bound {}, "
          "{} nodes{}",
          toString(m.solve.status), clock() - offset, m.numColumns, m.buildSeconds,
          std::isfinite(m.solve.objective) ? fmt::format("{:.3f}", m.solve.objective)
                                           : std::string("none"),
          std::isfinite(m.solve.bound) ? fmt::format("{:.3f}", m.solve.bound) : std::string("none"),
          m.solve.nodes, m.solve.message.empty() ? "" : "; " + m.solve.message));
  onMethodClock(m, offset, r);
  keepTheBest(instance, m, stageName, r);
  const bool proofFailed = m.solve.status == SolveStatus::Error;
  r.message = m.solve.message.empty() ? m.readBackProblem : m.solve.message;
  r.milp = std::move(m);
  r.stopReason = proofStopReason(r, clock, proofFailed, o.solverOptions.nodeLimit);
}

}  // namespace headstart::detail

namespace headstart {

const OptionSet<ProofOptions>& proofOptionSet() {
  static const OptionSet<ProofOptions> set = [] {
    OptionSet<ProofOptions> s("proof");
    s.choice<HandOff>("hand-off", &ProofOptions::handOff,
                      "repair+milp, lns+milp: hand the polished start to the proof as a MIP "
                      "start, as an objective cutoff just above its makespan, both, or local "
                      "(local branching around it first: neighbourhoods proven to hold nothing "
                      "better are cut off)")
        .choice<Preprocess>("proof-preprocess", &ProofOptions::preprocess,
                            "CBC's preprocessing in the full MILP: on, off, or auto (off in the "
                            "pipelines' proof, CBC's default in milp)")
        .onOff("proof-bounds", &ProofOptions::bounds,
               "repair+milp, lns+milp: prove on the model tightened by the bounds the polished "
               "start implies (every latest finish at most its makespan), or not")
        .choice<ProofBranching>("proof-branching", &ProofOptions::branching,
                                "repair+milp, lns+milp: CBC's branching priorities in the proof: "
                                "off (CBC's own), start (the polished start's assignment first) "
                                "or a learned policy's predicted assignment (bc, bcrl), most "
                                "certain first");
    return s;
  }();
  return set;
}

}  // namespace headstart

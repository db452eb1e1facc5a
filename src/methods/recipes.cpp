// The recipes: the registered methods as chains of stages (start, repair, LNS, trust region,
// local branching, proof, escalation), with the rules between them (a schedule at the lower bound
// ends the method, the gap and first-feasible rules, the incumbent callback), and `auto`'s plan.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

namespace {

bool runs(const MethodInfo& info, StageKind stage) {
  return std::find(info.stages.begin(), info.stages.end(), stage) != info.stages.end();
}

// Repair, then (lns) LNS for `lnsSeconds`: the head start of pipelines, or the whole of the
// search methods. Leaves r.usedStart empty when repair found nothing, from the start or
// from the others tried after it.
void polish(const Instance& instance, const MethodContext& ctx, bool lns, double lnsSeconds,
            long long stall, const Stopwatch& clock, MethodResult& r, bool pipelineProof = false) {
  const bool goOn = repairStage(instance, ctx, clock, r, !lns && pipelineProof);
  if (!r.usedStart) return;
  // A schedule at the makespan lower bound is optimal: nothing is left to search or prove.
  const double bound = makespanLowerBound(instance);
  r.headStart.lowerBound = bound;
  if (std::isfinite(r.startBound)) r.headStart.startBound = r.startBound;
  if (atBound(*r.usedStart, bound)) {
    r.status = SolveStatus::Optimal;
    r.stopReason = StopReason::Bound;
    return;
  }
  if (!goOn) {
    r.stopReason = clock.why;
    return;
  }
  // CP-SAT's start at the optimum of its rounded model: no search can get nearer the
  // instance's optimum than what that rounding leaves (0.004% at 20 x 100), and none proves
  // more; the search ends there (on tight 20 x 100 sites the LNS after it ran its 58 s for
  // nothing).
  if (std::isfinite(r.startBound) && r.usedStart && r.startSource == "cpsat" &&
      r.usedStart->tasks == r.rawStart->tasks) {
    r.stopReason = StopReason::Gap;
    r.message = fmt::format(
        "CP-SAT's schedule is optimal for its model at its time resolution; the instance's "
        "optimum is at least {:.4f}",
        r.startBound);
    return;
  }
  if (withinGap(ctx, makespan(*r.usedStart), bound)) {
    r.stopReason = StopReason::Gap;
    return;
  }
  if (lns) lnsStage(instance, ctx, clock, r, lnsSeconds, stall, bound);
}

// Bound propagation before any search: an instance it proves infeasible ends at once, with
// the explanation (true then).
bool provenInfeasibleFirst(const Instance& instance, const Stopwatch& clock, MethodResult& r) {
  const std::string why = boundPropagationInfeasibility(instance);
  if (why.empty()) return false;
  r.status = SolveStatus::Infeasible;
  r.stopReason = StopReason::Infeasible;
  r.message = "the instance is infeasible (bound propagation): " + why;
  r.seconds = clock();
  return true;
}

MethodResult runSearch(const MethodInfo& info, const Instance& instance, const MethodContext& ctx) {
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  if (provenInfeasibleFirst(instance, clock, r)) return r;
  startStage(instance, ctx, "cedf", clock, r);
  const bool lns = runs(info, StageKind::Lns);
  polish(instance, ctx, lns, ctx.timeLimitSeconds - clock(), 0, clock, r);
  r.headStartSeconds = clock() - r.startSeconds;
  r.headStart.seconds = r.headStartSeconds;
  r.schedule = r.usedStart;
  r.seconds = clock();
  judge(instance, r);
  if (r.status != SolveStatus::Infeasible && !(r.status == SolveStatus::Optimal && r.feasible))
    r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
  if (interruptRequested()) r.status = SolveStatus::Interrupted;
  if (r.status == SolveStatus::Interrupted)
    r.stopReason = StopReason::Interrupted;
  else if (clock.stopped)
    r.stopReason = clock.why;
  else if (r.status == SolveStatus::Optimal)
    r.stopReason = StopReason::Bound;
  else if (r.stopReason == StopReason::Gap && r.feasible)
    ;  // the gap rule ended it
  else if (!lns || r.stopReason == StopReason::None)
    r.stopReason = r.status == SolveStatus::Infeasible ? StopReason::Infeasible
                   : r.feasible                        ? StopReason::Done
                                                       : StopReason::NoSolution;
  return r;
}

MethodResult runExact(const Instance& instance, const MethodContext& ctx) {
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  startStage(instance, ctx, "", clock, r);
  proofStage(instance, ctx, clock, r, false);
  escalationStage(instance, ctx, clock, r, false);
  r.seconds = clock();
  judge(instance, r);
  if (ctx.milp.objective == MilpObjective::OnTime && r.schedule && !r.feasible) {
    // The best effort misses deadlines: statuses stay about meeting all of them (no
    // schedule does, or none was found), the MILP's own status says what it proved.
    const ValidationReport v = validateSchedule(instance, *r.schedule);
    r.message = fmt::format(
        "on-time objective: {} of {} tasks on time ({})", v.numFeasible, instance.numTasks(),
        r.status == SolveStatus::Optimal ? "the most possible, proven" : "the most found");
    if (r.status == SolveStatus::Optimal)
      r.status = SolveStatus::Infeasible;
    else if (r.status == SolveStatus::Feasible)
      r.status = SolveStatus::NoSolution;
  }
  return r;
}

MethodResult runPipeline(const MethodInfo& info, const Instance& instance,
                         const MethodContext& ctx) {
  const bool lns = runs(info, StageKind::Lns);
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  if (provenInfeasibleFirst(instance, clock, r)) return r;
  startStage(instance, ctx, "cedf", clock, r);
  // A full MILP too large to build: no proof can follow, so the head start (LNS for
  // lns+milp) has the whole budget, and the result says why.
  bool proofPossible = true;
  try {
    requireMilpSize(instance);
  } catch (const InputError& e) {
    proofPossible = false;
    r.message = e.what();
  }
  if (!proofPossible) {
    const std::string why = r.message;
    polish(instance, ctx, lns, ctx.timeLimitSeconds, 0, clock, r);
    r.headStartSeconds = clock() - r.startSeconds;
    r.headStart.seconds = r.headStartSeconds;
    r.headStart.proofSkipped = why;
    r.schedule = r.usedStart;
    r.seconds = clock();
    judge(instance, r);
    if (r.status != SolveStatus::Infeasible && r.status != SolveStatus::Optimal)
      r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
    if (interruptRequested()) r.status = SolveStatus::Interrupted;
    // The head start's own stop reason stands (time-limit, gap, bound, ...).
    if (r.status == SolveStatus::Interrupted)
      r.stopReason = StopReason::Interrupted;
    else if (r.status == SolveStatus::Infeasible)
      r.stopReason = StopReason::Infeasible;
    else if (r.status == SolveStatus::Optimal)
      r.stopReason = StopReason::Bound;
    else if (!r.feasible)
      r.stopReason = StopReason::NoSolution;
    else if (r.stopReason == StopReason::None)
      r.stopReason = StopReason::Done;
    r.message = "no proof (" + why + "); the head start had the whole budget";
    return r;
  }
  polish(instance, ctx, lns, ctx.lns.headStartSeconds, ctx.lns.headStartStall, clock, r, true);
  r.headStartSeconds = clock() - r.startSeconds;
  r.headStart.seconds = r.headStartSeconds;
  if (r.status == SolveStatus::Infeasible) {
    // Repair freed every task and the MILP of them all is infeasible: that is the proof.
    r.seconds = clock();
    r.stopReason = StopReason::Infeasible;
    return r;
  }
  if ((clock.stopped || r.stopReason == StopReason::Gap) && r.usedStart) {
    // The incumbent callback, the first-feasible rule or the gap rule ended the head start:
    // its schedule is the answer.
    r.schedule = r.usedStart;
    r.seconds = clock();
    judge(instance, r);
    if (r.status != SolveStatus::Optimal)
      r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
    if (clock.stopped) r.stopReason = clock.why;
    return r;
  }
  if (r.status == SolveStatus::Optimal) {
    // The polished start reached the makespan lower bound: optimal, and no MILP is needed.
    r.schedule = r.usedStart;
    r.seconds = clock();
    r.stopReason = StopReason::Bound;
    judge(instance, r);
    return r;
  }
  if (!ctx.trustRegion.policy.empty() && !clock.stopped) {
    trustRegionStage(instance, ctx, clock, r);
    if (r.usedStart && atBound(*r.usedStart, makespanLowerBound(instance))) {
      r.schedule = r.usedStart;
      r.status = SolveStatus::Optimal;
      r.seconds = clock();
      r.stopReason = StopReason::Bound;
      judge(instance, r);
      return r;
    }
  }
  r.headStartSeconds = clock() - r.startSeconds;
  r.headStart.seconds = r.headStartSeconds;
  proofStage(instance, ctx, clock, r, true);
  escalationStage(instance, ctx, clock, r, true);
  r.seconds = clock();
  judge(instance, r);
  return r;
}

}  // namespace

// `auto`: the plan autoPlan chooses, run as that method and recorded as the result's plan.
MethodResult runAuto(const Instance& instance, const MethodContext& ctx) {
  const AutoPlan plan = autoPlan(instance, ctx);
  MethodContext c = ctx;
  if (!plan.startMethod.empty()) c.startMethod = plan.startMethod;
  if (!plan.model.empty()) c.model = plan.model;
  c.rollouts.count = plan.policyRollouts;
  c.milp.solver = plan.solver;
  if (!plan.repairEngine.empty() && c.repair.engine.empty()) c.repair.engine = plan.repairEngine;
  MethodResult r = runRecipe(*findMethod(plan.method), instance, c);
  r.plan = plan;
  r.plan->start = c.start ? (c.startName.empty() ? "given" : c.startName) : c.startMethod;
  r.plan->policyRollouts = c.rollouts.count;
  return r;
}

MethodResult runRecipe(const MethodInfo& info, const Instance& instance, const MethodContext& ctx) {
  if (info.name == "auto") return runAuto(instance, ctx);
  switch (info.kind) {
    case MethodKind::Constructive:
      return runConstructive(info.name, instance, ctx);
    case MethodKind::Exact:
      return runExact(instance, ctx);
    case MethodKind::Search:
      return runSearch(info, instance, ctx);
    case MethodKind::Pipeline:
      return runPipeline(info, instance, ctx);
  }
  throw InputError("method " + info.name + ": no recipe");
}

}  // namespace headstart::detail

namespace headstart {

// The engine of a plan's full MILP: native HiGHS where it is installed and the context asks
// for the default (CBC), else the context's. Measured at 10 x 20 (10 unseen, docs/milp.md,
// "auto's engines"): from the same head start HiGHS's proof took 0.30 s on the median
// against CBC's 1.02 s, and HiGHS cold 0.42 s.
static void chooseEngine(AutoPlan& p, const MethodContext& ctx) {
  p.solver = ctx.milp.solver;
  if (p.method == "lns") return;
  if (p.solver == "cbc" && highsUnavailable().empty()) {
    p.solver = "highs";
    p.reason +=
        "; HiGHS's proof (at 10 x 20, from the same head start, 0.30 s on the median against CBC's "
        "1.02 s)";
  } else if (p.solver == "cbc") {
    p.reason += "; CBC's proof (HiGHS is not installed)";
  }
}

// CP-SAT's whole model where it is small after the windows prune it: a 10 x 20 site (its
// optimum at CP-SAT's resolution in about 0.13 s, then the exact proof from it: 0.65 of cold
// HiGHS's time on the median) or a tight larger one (20 x 100 at 5% slack: CP-SAT scheduled
// every one tried, CBC, HiGHS and the LNS none). False where CP-SAT is not installed, the
// objective is not the makespan, or the model is larger.
static bool cpsatPlan(AutoPlan& p, const Instance& instance, const MethodContext& ctx,
                      bool userStart) {
  if (ctx.milp.objective != MilpObjective::Makespan || !cpsatUnavailable().empty() ||
      !instance.hasTravel())
    return false;
  p.cpsatVariables = static_cast<double>(
      cpsatModelVariables(instance, static_cast<long long>(kAutoCpSatVariables)));
  if (p.cpsatVariables > kAutoCpSatVariables) return false;
  const std::string size = fmt::format(
      "{} x {}: CP-SAT's model has {:.0f} variables after the windows prune it (at most {:.0f})",
      instance.numAgents(), instance.numTasks(), p.cpsatVariables, kAutoCpSatVariables);
  p.policyRollouts = ctx.rollouts.count;
  if (p.sequencingColumns <= kAutoProofColumns) {
    p.method = "milp";
    // A MILP the windows prune to a few hundred columns is proven cold in hundredths of a
    // second (tight 10 x 20, 10 unseen: 153-224 columns, HiGHS 0.016-0.039 s, where CP-SAT's
    // start first made it 4.1 times as long); default 10 x 20 sites had 242-450 columns and
    // took HiGHS 0.10-3.9 s cold, 0.70 of that from CP-SAT's start (docs/milp.md).
    const double milpColumns =
        static_cast<double>(SchedulingMilp(instance, Formulation::Strong, MilpObjective::Makespan)
                                .model()
                                .columns.size());
    if (!userStart && milpColumns <= kAutoColdMilpColumns) {
      p.startMethod.clear();
      p.reason = size + fmt::format(
                            "; the MILP has {:.0f} columns after pruning (at most {:.0f}): the "
                            "exact proof at once, cold",
                            milpColumns, kAutoColdMilpColumns);
      return true;
    }
    p.startMethod = userStart ? std::string() : "cpsat";
    p.reason = size + (userStart ? ": the given start, then the exact proof"
                                 : ": CP-SAT's schedule first, then the exact proof from it");
    return true;
  }
  p.method = "lns";
  p.startMethod = userStart ? std::string() : "cpsat";
  p.repairEngine = "cpsat";
  p.reason =
      size + (userStart ? ": the given start, repaired on CP-SAT, then LNS"
                        : ": CP-SAT's schedule (half the budget at most; cEDF's where it finds "
                          "none, repaired on CP-SAT), then LNS for the rest");
  return true;
}

// The method, start and rollouts of the plan.
static AutoPlan autoPlanMethod(const Instance& instance, const MethodContext& ctx) {
  AutoPlan p;
  const double columns =
      static_cast<double>(instance.numAgents()) * instance.numTasks() * instance.numTasks();
  p.sequencingColumns = columns;
  const bool userStart = ctx.start.has_value() || !ctx.startMethod.empty();
  if (ctx.milp.objective != MilpObjective::Makespan) {
    // The search optimises the makespan only: another objective is the full MILP's.
    p.method = "milp";
    p.startMethod = userStart ? std::string() : "cedf";
    p.policyRollouts = ctx.rollouts.count;
    p.reason = fmt::format("objective {}: only the full MILP optimises it (from cEDF's start)",
                           toString(ctx.milp.objective));
    return p;
  }
  if (cpsatPlan(p, instance, ctx, userStart)) return p;
  if (columns <= kAutoProofColumns) {
    p.method = "lns+milp";
    p.startMethod = userStart ? std::string() : "cedf";
    p.policyRollouts = userStart ? ctx.rollouts.count : 1024;
    p.reason = fmt::format(
        "{} x {}: about {:.0f} sequencing columns, at most {:.0f}, where the full MILP proves "
        "(10 x 20: 16 of 16 within 60 s): the best measured start, a short LNS, then the proof",
        instance.numAgents(), instance.numTasks(), columns, kAutoProofColumns);
    return p;
  }
  p.method = "lns";
  p.reason = fmt::format(
      "{} x {}: about {:.0f} sequencing columns, over {:.0f}, where the full MILP finds no "
      "schedule within a minute (20 x 100): LNS from the best start for the whole budget, "
      "optimal when it reaches the makespan lower bound",
      instance.numAgents(), instance.numTasks(), columns, kAutoProofColumns);
  if (userStart) {
    p.policyRollouts = ctx.rollouts.count;
    return p;
  }
  // The learned start where a model fits the size (measured best at 20 x 100, and the one
  // that repaired at 50 x 500) and the budget leaves room for its rollouts and repair; cEDF
  // where no model loads or the budget is short (under 10 s: a learned start that repair
  // could not fix within 1.3 s was seen at 20 x 100, where cEDF's repaired at once). Either
  // way, a start that repair cannot fix is followed by the others (restarts).
  if (ctx.timeLimitSeconds < kAutoLearnedStartSeconds) {
    p.startMethod = "cedf";
    p.policyRollouts = 1;
    p.reason += fmt::format(" (cEDF's start: a budget under {:.0f} s)", kAutoLearnedStartSeconds);
    return p;
  }
  try {
    p.model = detail::shippedModelFor("bcrl", instance);
    (void)sharedModel(p.model);
    // Its greedy rollout, as measured (the 20 x 100 ablation's learned start); the best of 16
    // delayed the first schedule by about 0.3 s there, which costs more of the primal
    // integral than the better start gains (docs/benchmarks.md, "The budget").
    p.startMethod = "bcrl";
    p.policyRollouts = 1;
  } catch (const std::exception& e) {
    p.model.clear();
    p.startMethod = "cedf";
    p.policyRollouts = 1;
    p.reason += fmt::format(" (no learned model: {}; cEDF's start)", e.what());
  }
  return p;
}

AutoPlan autoPlan(const Instance& instance, const MethodContext& ctx) {
  AutoPlan p = autoPlanMethod(instance, ctx);
  chooseEngine(p, ctx);
  return p;
}

}  // namespace headstart

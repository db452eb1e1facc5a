// The escalation stage: a full MILP (milp's, or a pipeline's proof) that its engine has not
// closed within EscalationOptions::after seconds goes on in a second engine for the rest of
// the budget, from the best schedule so far. The second solve is the proof stage once more,
// with the other engine, the best schedule as its start and a cutoff just above it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "headstart/core/interrupt.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

namespace {

// The least of the budget worth a second engine: HiGHS's worker alone takes about 0.3 s to
// start and load a 10 x 20 model (docs/milp.md).
constexpr double kEscalationMinSeconds = 1.0;

// Whether the first engine's solve ended in a way a second engine can do better: its time
// (the escalation's `after`) ran out, or it failed. A proof, an infeasibility, the gap, the
// node limit, the callback or an interrupt end the method as they do without escalation.
bool unfinished(const MethodResult& r, const Stopwatch& clock) {
  if (!r.milp || clock.stopped || interruptRequested()) return false;
  return r.stopReason == StopReason::TimeLimit || r.stopReason == StopReason::ProofFailed ||
         r.stopReason == StopReason::Error;
}

std::string objectiveText(double v) {
  return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("none");
}

// The method's MILP record after the second engine: the second's solve, with the first's
// nodes added, the better of the two bounds, and the best schedule's objective (never worse
// than the first engine's) and time where the second found nothing better.
void mergeRecords(const SolveResult& first, bool improved, const MethodResult& r,
                  SolveResult& second) {
  second.nodes += first.nodes;
  second.bound = std::max(second.bound, first.bound);
  if (r.schedule && r.feasible && makespan(*r.schedule) < second.objective)
    second.objective = makespan(*r.schedule);
  if (!improved && !r.trajectory.empty()) second.secondsToBest = r.trajectory.back().seconds;
  if (std::isfinite(second.objective) && std::isfinite(second.bound))
    second.gap = std::max(
        0.0, (second.objective - second.bound) / std::max(1e-9, std::abs(second.objective)));
}

}  // namespace

bool escalates(const MethodContext& ctx) {
  return !ctx.escalation.engine.empty() && ctx.escalation.engine != ctx.milp.solver;
}

void escalationStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                     MethodResult& r, bool pipeline) {
  if (!escalates(ctx) || !unfinished(r, clock)) return;
  const double left = ctx.timeLimitSeconds - clock();
  if (left < kEscalationMinSeconds) {
    clock.say("escalation", fmt::format("not run: {:.2f} s of the budget left", left));
    return;
  }
  EscalationReport rep;
  rep.from = ctx.milp.solver;
  rep.to = ctx.escalation.engine;
  rep.at = clock();
  const SolveResult first = r.milp->solve;
  rep.firstStatus = first.status;
  rep.firstObjective = first.objective;
  rep.firstBound = first.bound;
  rep.firstNodes = first.nodes;
  // The best schedule so far (the proof's incumbent or the polished start, as keepTheBest
  // left it) is the second engine's start when it is feasible.
  std::optional<Schedule> best;
  if (r.schedule && validateSchedule(instance, *r.schedule).feasible) best = r.schedule;
  const bool makespanObjective = ctx.milp.objective == MilpObjective::Makespan;
  MethodContext c = ctx;
  c.milp.solver = ctx.escalation.engine;
  c.escalation.engine.clear();
  c.proof.branching = ProofBranching::Off;  // the first engine's hints (HiGHS takes none)
  c.proof.handOff = best && makespanObjective ? HandOff::Both : HandOff::Start;
  if (best) rep.startMakespan = makespan(*best);
  clock.say("escalation",
            fmt::format("{} ended {} at {:.2f} s (objective {}, bound {}, {} nodes): {} goes "
                        "on for {:.2f} s from {}",
                        rep.from, toString(first.status), rep.at, objectiveText(first.objective),
                        objectiveText(first.bound), first.nodes, rep.to, left,
                        best ? fmt::format("makespan {:.3f}", rep.startMakespan)
                             : std::string("no schedule")));
  // The proof stage once more on the same result: the best schedule stands in for the
  // polished start while it runs (its hand-off and the comparison with what the second finds);
  // the head start's own record is put back after it.
  const std::optional<Schedule> usedBefore = r.usedStart;
  const std::optional<HandOff> handOffBefore = r.headStart.handOff;
  const std::optional<double> cutoffBefore = r.headStart.cutoff,
                              boundBefore = r.headStart.proofBound;
  if (best) r.usedStart = best;
  r.headStart.cutoff.reset();
  proofStage(instance, c, clock, r, pipeline, "escalation");
  if (r.headStart.cutoff) rep.cutoff = *r.headStart.cutoff;
  r.usedStart = usedBefore;
  r.headStart.handOff = handOffBefore;
  r.headStart.cutoff = cutoffBefore;
  r.headStart.proofBound = boundBefore;
  SolveResult& second = r.milp->solve;
  rep.status = second.status;
  rep.objective = second.objective;
  rep.bound = second.bound;
  rep.nodes = second.nodes;
  rep.improved = r.bestStage == "escalation";
  rep.seconds = clock() - rep.at;
  judge(instance, r);
  mergeRecords(first, rep.improved, r, second);
  r.escalation = rep;
}

}  // namespace headstart::detail

namespace headstart {

const OptionSet<EscalationOptions>& escalationOptionSet() {
  static const OptionSet<EscalationOptions> set = [] {
    OptionSet<EscalationOptions> s("escalation");
    s.choice("escalate-to", &EscalationOptions::engine, {"", "cbc", "glpk", "highs"},
             "milp, repair+milp, lns+milp, auto: a full MILP that --solver's engine has not "
             "closed within --escalate-after seconds goes on in this engine for the rest of the "
             "budget, from the best schedule so far (its start and a cutoff just above it); "
             "empty: never")
        .number("escalate-after", &EscalationOptions::after, 0.1, 1e7,
                "seconds of the first engine's solve before the full MILP goes to --escalate-to");
    return s;
  }();
  return set;
}

}  // namespace headstart

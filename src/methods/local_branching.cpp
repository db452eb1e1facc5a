// The local-branching stage (Fischetti and Lodi 2003) before a pipeline's proof.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

// Local branching around the polished start (MethodContext::handOff "local"): returns the
// cuts that remove the neighbourhoods proven to hold nothing better than r.usedStart, which
// it may improve. Every region solve is a restriction of the full model, so what it finds
// is feasible; an exhausted region holds nothing below the cutoff, so the cuts keep every
// better schedule.
std::vector<MilpSolveOptions::AssignmentRow> localBranchingStage(const Instance& instance,
                                                                 const MethodContext& ctx,
                                                                 const Stopwatch& clock,
                                                                 MethodResult& r) {
  std::vector<MilpSolveOptions::AssignmentRow> cuts;
  if (!r.usedStart || ctx.milp.objective != MilpObjective::Makespan) return cuts;
  const int T = instance.numTasks();
  const int k =
      std::min(T, std::max(2, static_cast<int>(std::lround(ctx.localBranching.share * T))));
  const double begin = clock();
  const double until = std::min(begin + ctx.localBranching.seconds, ctx.timeLimitSeconds);
  std::vector<LocalBranchingRound> rounds;
  const auto solver = makeSolver(ctx.milp.solver);
  if (!solver) throw InputError("local branching: unknown solver \"" + ctx.milp.solver + "\"");
  const double lowerBound = makespanLowerBound(instance);
  while (clock() < until - 0.01 && !clock.stopped && !interruptRequested() &&
         !atBound(*r.usedStart, lowerBound)) {
    const double ms = makespan(*r.usedStart);
    // The model of this round: bounded by the centre's makespan when the proof is, so that
    // the region's MILP is as small as the proof's.
    const SchedulingMilp milp(instance, ctx.milp.formulation, MilpObjective::Makespan,
                              ctx.proof.bounds ? justAbove(ms) : kInf);
    // The neighbourhood: at least T - k tasks keep the centre's agent; the earlier
    // neighbourhoods, which hold nothing better either, stay cut off.
    MilpSolveOptions::AssignmentRow cut;
    cut.name = fmt::format("local_branching_{}", cuts.size());
    for (int t = 0; t < T; ++t) cut.cells.emplace_back(r.usedStart->tasks[t].agent, t);
    MilpSolveOptions::AssignmentRow region = cut;
    region.name = "neighbourhood";
    region.lower = static_cast<double>(T - k);
    MilpModel model = milp.model();
    addAssignmentRows(milp, cuts, model);
    addAssignmentRows(milp, {region}, model);
    SolverOptions so = ctx.milp.solverOptions;
    so.timeLimitSeconds = std::max(0.01, until - clock());
    so.onIncumbent = nullptr;
    so.onProgress = nullptr;
    so.killAfterSeconds = killAfterBudget(ctx);
    so.cutoff = ms - 1e-6 * std::max(1.0, ms);
    so.preprocess = ctx.proof.preprocess == Preprocess::On;
    const SolveResult sr = solver->solve(model, so, nullptr);
    LocalBranchingRound round;
    round.status = sr.status;
    round.nodes = sr.nodes;
    round.seconds = sr.seconds;
    bool improved = false;
    if (auto better = betterSchedule(instance, milp, sr.solution, ms)) {
      improved = round.improved = true;
      round.makespan = makespan(*better);
      adoptStart(std::move(*better), "local-branching", clock, r);
    }
    // Proven: nothing in the region beats the cutoff (infeasible), or its best was found
    // (optimal): either way the region holds nothing better than the new centre.
    const bool exhausted =
        sr.status == SolveStatus::Infeasible || sr.status == SolveStatus::Optimal;
    if (exhausted) {
      cut.upper = static_cast<double>(T - k - 1);
      cuts.push_back(std::move(cut));
    }
    rounds.push_back(round);
    if (!exhausted || !improved) break;  // out of time, or the centre is locally optimal
  }
  LocalBranchingReport report;
  report.k = k;
  report.rounds = std::move(rounds);
  report.cuts = static_cast<int>(cuts.size());
  report.seconds = clock() - begin;
  r.headStart.localBranching = std::move(report);
  return cuts;
}

}  // namespace headstart::detail

namespace headstart {

const OptionSet<LocalBranchingOptions>& localBranchingOptionSet() {
  static const OptionSet<LocalBranchingOptions> set = [] {
    OptionSet<LocalBranchingOptions> s("local branching");
    s.number("local-branching-share", &LocalBranchingOptions::share, 0, 1,
             "--hand-off local: the neighbourhood around the polished start, the share of the "
             "tasks (at least 2) that may change agent")
        .number("local-branching-time", &LocalBranchingOptions::seconds, 0.01, 1e6,
                "--hand-off local: seconds of local branching at most, before the proof")
        .field("local_branching_time");
    return s;
  }();
  return set;
}

}  // namespace headstart

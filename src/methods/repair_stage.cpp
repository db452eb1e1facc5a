// The repair stage: sub-MILPs around the start's violations until it is feasible, and when
// that fails other starts, each repaired in turn.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

namespace {

double totalLateness(const Instance& inst, const Schedule& s) {
  double late = 0.0;
  for (int k = 0; k < inst.numTasks(); ++k)
    late += s.tasks[k].agent < 0 ? kInf
                                 : std::max(0.0, s.tasks[k].finish - inst.task(k).deadlineSeconds);
  return late;
}

// Keeps the least late of the complete schedules failed repairs reached.
void keepLeastLate(const Instance& inst, const std::optional<Schedule>& s, MethodResult& r) {
  if (!s || static_cast<int>(s->tasks.size()) != inst.numTasks()) return;
  if (!r.leastLate || totalLateness(inst, *s) < totalLateness(inst, *r.leastLate)) r.leastLate = s;
}

// --threads: the descent raced over that many processes, as the LNS's workers (none in
// deterministic mode, where a race's winner would depend on timing).
int repairWorkers(const MethodContext& ctx) {
  return ctx.lns.deterministic ? 1 : std::max(1, ctx.milp.solverOptions.threads);
}

// Repair's options for this run: --threads racers, the odd-numbered ones descending from a
// randomised cEDF rollout of their own (seeded by --lns-seed and the racer's number, at
// --heuristic-temperature), made in the racer's process.
RepairOptions repairOptions(const Instance& instance, const MethodContext& ctx, double seconds) {
  RepairOptions ro;
  ro.workers = repairWorkers(ctx);
  ro.timeLimitSeconds = seconds;
  ro.deterministic = ctx.lns.deterministic;
  ro.workBudgetSeconds = std::min(ctx.repair.seconds, ctx.timeLimitSeconds);
  if (ctx.repair.engine == "cpsat") ro.sub.engine = SubproblemEngine::CpSat;
  if (ro.workers > 1) {
    const std::uint64_t seed = ctx.seed;
    const double temperature = ctx.rollouts.heuristicTemperature;
    ro.racerStart = [&instance, seed, temperature](int racer) {
      return ConstraintAwareEdfPolicy().sample(
          instance, seed + 15485863ull * static_cast<std::uint64_t>(racer), temperature);
    };
  }
  return ro;
}

// When repair fails from the start: other starts, each repaired in turn, until one is
// feasible or the clock reaches `until`: the learned policy (where a model loads), cEDF's
// randomised rollouts (a new seed and a warmer temperature each time round), and every task
// inserted from empty. After a start that was not learned the learned policy goes first, its
// greedy rollout (then 16 sampled ones each time round): at 50 x 500 and 100 x 1000 its
// schedules were repaired where cEDF's were not (docs/benchmarks.md, "The pipelines at
// 50 x 500 and 100 x 1000"), and 16 rollouts there take 74 s. After a learned start cEDF's
// rollouts go first. Recorded in r.headStart.restarts; r.startSource names the start that
// worked.
std::optional<Schedule> restartRepairs(const Instance& instance, const MethodContext& ctx,
                                       const Stopwatch& clock, double until, MethodResult& r) {
  std::vector<RestartReport> tries;
  // --repair-restarts heuristic: the learned policy is never tried.
  bool learnedOk = ctx.repair.restarts == RestartMode::On, emptyTried = false;
  // What one learned rollout has taken here (the start's, when it was one): a learned restart
  // that would not fit in what is left is not begun (its first, greedy rollout always runs).
  const bool learnedStart = r.startSource == "bc" || r.startSource == "bcrl";
  double learnedSeconds =
      learnedStart ? r.startSeconds / std::max(1, r.rollouts ? r.rollouts->rollouts : 1) : 0.0;
  // kind 0: cEDF's rollouts, 1: the learned policy, 2: from empty.
  const int kinds[2][3] = {{1, 0, 2}, {0, 1, 2}};
  bool learnedGreedy = !learnedStart;  // the next learned restart is the greedy rollout
  std::optional<Schedule> found;
  for (int round = 0; !found && clock() < until - 0.05 && !interruptRequested() && round < 1000;
       ++round) {
    const int kind = kinds[learnedStart ? 1 : 0][round % 3];
    std::string name;
    Schedule start;
    const double begin = clock();
    // Its rollouts end halfway to `until`: the other half is its repair's.
    const double made = begin + 0.5 * (until - begin);
    try {
      if (kind == 0) {
        MethodContext c = ctx;
        c.rollouts.count = 64;
        c.seed = ctx.seed + 7919ull * static_cast<std::uint64_t>(round + 1);
        c.rollouts.heuristicTemperature = ctx.rollouts.heuristicTemperature * (1.0 + round / 3);
        start = constructiveSchedule("cedf", instance, c, nullptr, rolloutsUntil(clock, made));
        name = fmt::format("cedf@64 (seed {}, temperature {:.3g})", c.seed,
                           c.rollouts.heuristicTemperature);
      } else if (kind == 1) {
        if (!learnedOk || begin + learnedSeconds > made) continue;
        MethodContext c = ctx;
        c.rollouts.count = learnedGreedy ? 1 : 16;
        c.seed = ctx.seed + 104729ull * static_cast<std::uint64_t>(round + 1);
        if (!learnedGreedy) c.rollouts.policyTemperature = 1.0;
        learnedGreedy = false;
        c.model = shippedModelFor("bcrl", instance);
        std::optional<RolloutReport> rolled;
        const auto byHalfway = rolloutsUntil(clock, made);
        start = constructiveSchedule("bcrl", instance, c, &rolled, byHalfway, byHalfway);
        const int count = rolled ? std::max(1, rolled->rollouts) : 1;
        learnedSeconds = (clock() - begin) / count;
        name =
            fmt::format("bcrl@{} ({})", count, std::filesystem::path(c.model).filename().string());
      } else {
        if (emptyTried) continue;
        emptyTried = true;
        start.tasks.assign(static_cast<std::size_t>(instance.numTasks()), ScheduledTask{});
        name = "empty (every task inserted)";
      }
    } catch (const std::exception& e) {
      // No learned model here (a build without libtorch, no model file): skip it.
      if (kind == 1) learnedOk = false;
      RestartReport failed;
      failed.start = kind == 1 ? "bcrl" : "cedf";
      failed.error = e.what();
      tries.push_back(std::move(failed));
      continue;
    }
    // Each restart gets repair's own cap, or a quarter of what is left when that is more: a
    // cap too short for the first start must not doom the others.
    const double left = until - clock();
    const RepairOptions ro = repairOptions(
        instance, ctx, std::max(0.05, std::min(left, std::max(ctx.repair.seconds, 0.25 * left))));
    clock.say("restart", "repair from " + name);
    const RepairResult rep = repairSchedule(instance, start, ro);
    clock.say("restart", fmt::format("from {}: {}", name, rep.message));
    if (!rep.schedule) keepLeastLate(instance, rep.leastLate, r);
    RestartReport tried;
    tried.start = name;
    tried.feasible = rep.schedule.has_value();
    tried.seconds = clock() - begin;
    tried.message = rep.message;
    tries.push_back(std::move(tried));
    if (rep.provenInfeasible) {
      r.status = SolveStatus::Infeasible;
      r.message = rep.message;
      break;
    }
    if (rep.schedule) {
      found = rep.schedule;
      r.startSource = name;
      r.message = rep.message;
    }
  }
  r.headStart.restarts = std::move(tries);
  return found;
}

}  // namespace

bool repairStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                 MethodResult& r, bool keepHalfForProof) {
  const double begin = clock();
  const RepairOptions ro = repairOptions(
      instance, ctx, std::max(0.01, std::min(ctx.repair.seconds, ctx.timeLimitSeconds - begin)));
  clock.say("repair", "started");
  const RepairResult rep = repairSchedule(instance, *r.rawStart, ro);
  clock.say("repair", rep.message.empty() ? std::string("done") : rep.message);
  if (!rep.schedule) keepLeastLate(instance, rep.leastLate, r);
  r.headStart.start = r.startSource;
  RepairReport report;
  report.feasible = rep.schedule.has_value();
  report.startFeasible = rep.startFeasible;
  report.provenInfeasible = rep.provenInfeasible;
  report.violatedTasks = rep.violatedTasks;
  report.freedTasks = rep.freedTasks;
  report.reassignedTasks = rep.reassignedTasks;
  report.retimedTasks = rep.retimedTasks;
  report.rounds = rep.rounds;
  report.descentSteps = rep.descentIterations;
  report.seconds = rep.seconds;
  report.message = rep.message;
  if (!rep.startFeasible && ro.workers > 1)
    r.clockDecided.push_back(fmt::format(
        "repair: raced over {} processes, the first to finish won (--deterministic: one)",
        ro.workers));
  if (!rep.startFeasible && !rep.schedule && !rep.provenInfeasible &&
      rep.seconds >= 0.9 * ro.timeLimitSeconds)
    r.clockDecided.push_back("repair: stopped by the clock");
  r.headStart.repair = std::move(report);
  r.headStart.startRollouts = r.rollouts;
  r.message = rep.message;
  if (rep.provenInfeasible) r.status = SolveStatus::Infeasible;
  std::optional<Schedule> repaired = rep.schedule;
  if (!repaired && !rep.provenInfeasible && ctx.repair.restarts != RestartMode::Off) {
    // Never give up with time left: other starts, each repaired, until one is feasible.
    // A pipeline keeps half of what is left for its proof.
    const double until =
        keepHalfForProof ? clock() + 0.5 * (ctx.timeLimitSeconds - clock()) : ctx.timeLimitSeconds;
    repaired = restartRepairs(instance, ctx, clock, until, r);
  }
  if (!repaired) return true;
  return adoptStart(std::move(*repaired), rep.schedule && rep.startFeasible ? "start" : "repair",
                    clock, r);
}

}  // namespace headstart::detail

namespace headstart {

const OptionSet<RepairStageOptions>& repairOptionSet() {
  static const OptionSet<RepairStageOptions> set = [] {
    OptionSet<RepairStageOptions> s("repair");
    s.shared<double>("repair-time", &RepairStageOptions::seconds)
        .choice<RestartMode>(
            "repair-restarts", &RepairStageOptions::restarts,
            "when repair cannot make the start feasible, repair other starts (cEDF's "
            "randomised rollouts, the learned policy, every task from empty) until one is "
            "feasible (on), the same without the learned policy (heuristic: no network "
            "anywhere in a pipeline from a heuristic start), or end without a schedule (off: "
            "what the start alone gives)")
        .choice("repair-engine", &RepairStageOptions::engine, {"", "cbc", "cpsat"},
                "the engine of repair's sub-problems: cbc (sub-MILPs of a few tasks) or cpsat "
                "(CP-SAT's scheduling model over dozens of tasks around the late ones, with "
                "lateness priced); \"\" (default): CBC");
    return s;
  }();
  return set;
}

}  // namespace headstart

// The start stage: a given schedule or a constructive method's (the best of its rollouts),
// and the constructive methods themselves.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "headstart/core/bytes.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/workers.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart::detail {

std::function<bool(double)> rolloutsUntil(const Stopwatch& clock, double until) {
  return [&clock, until](double next) { return interruptRequested() || clock() + next > until; };
}

namespace {

// " best of N" (" best of N of the M asked: the budget" when the budget ended the rollouts).
std::string rolloutsText(const RolloutReport& made, int asked) {
  if (made.rollouts >= asked) return fmt::format(" best of {}", made.rollouts);
  return fmt::format(" best of {} of the {} asked (the budget)", made.rollouts, asked);
}

}  // namespace

namespace {

// Deterministic runs: CP-SAT's start ends by this share of the budget in its work units.
constexpr double kDeterministicStartWorkShare = 0.25;

// The start "cpsat": CP-SAT's whole scheduling model (hard deadlines, the makespan), cold, for
// at most half the budget, with the context's threads and seed; where it finds no schedule,
// cEDF's (the stages after the start then repair it).
void cpsatStart(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                MethodResult& r) {
  MilpSolveOptions o;
  o.solver = "cpsat";
  o.objective = MilpObjective::Makespan;
  o.solverOptions.threads = ctx.milp.solverOptions.threads;
  o.solverOptions.seed = ctx.milp.solverOptions.seed;
  o.solverOptions.timeLimitSeconds = std::max(0.05, 0.5 * ctx.timeLimitSeconds - clock());
  o.solverOptions.killAfterSeconds = killAfterBudget(ctx);
  // Deterministic: CP-SAT's work limit, a quarter of the budget in its work units, ends it
  // (on this 2-core machine about half that many seconds); the clock stays the safety.
  if (ctx.lns.deterministic)
    o.solverOptions.workLimit = std::max(0.05, kDeterministicStartWorkShare * ctx.timeLimitSeconds);
  // Its incumbents are the method's (the trajectory, the callback and first-feasible rules).
  const double begin = clock();
  o.solverOptions.onIncumbent = [&](const IncumbentEvent& e) {
    r.trajectory.push_back({begin + e.seconds, e.objective, -kInf});
    return clock.notify(begin + e.seconds, e.objective);
  };
  const MilpScheduleResult cp = solveSchedulingMilp(instance, o);
  const bool settled = cp.solve.status == SolveStatus::Optimal ||
                       cp.solve.status == SolveStatus::Infeasible || cp.solve.stoppedByGap;
  if (!settled &&
      (!ctx.lns.deterministic || cp.solve.seconds >= 0.9 * o.solverOptions.timeLimitSeconds))
    r.clockDecided.push_back("start: CP-SAT stopped by the clock");
  if (cp.schedule) {
    r.rawStart = *cp.schedule;
    r.startSource = "cpsat";
    // At the optimum of its rounded model: within what rounding adds of the instance's.
    if (cp.solve.stoppedByGap && std::isfinite(cp.solve.bound)) r.startBound = cp.solve.bound;
    clock.say("start",
              fmt::format("cpsat: makespan {:.2f}, feasible ({}, {:.2f} s)", makespan(*cp.schedule),
                          toString(cp.solve.status), cp.solve.seconds));
  } else {
    r.rawStart = ConstraintAwareEdfPolicy().schedule(instance);
    r.startSource = "cedf";
    clock.say("start", fmt::format("cpsat: no schedule ({}{}); cEDF's start instead",
                                   toString(cp.solve.status),
                                   cp.solve.message.empty() ? "" : ": " + cp.solve.message));
  }
  r.startSeconds = clock();
}

}  // namespace

void startStage(const Instance& instance, const MethodContext& ctx, const std::string& fallback,
                const Stopwatch& clock, MethodResult& r) {
  if (ctx.start) {
    r.rawStart = ctx.start;
    r.startSource = ctx.startName.empty() ? "given" : ctx.startName;
    return;
  }
  const std::string name = ctx.startMethod.empty() ? fallback : ctx.startMethod;
  if (name.empty()) return;
  if (name == "cpsat") {
    cpsatStart(instance, ctx, clock, r);
    return;
  }
  const auto info = findMethod(name);
  if (!info || info->kind != MethodKind::Constructive)
    throw InputError(fmt::format("start: \"{}\" is not a constructive method ({})", name,
                                 fmt::join(methodNames(MethodKind::Constructive), ", ")));
  try {
    const auto until = rolloutsUntil(clock, 0.5 * ctx.timeLimitSeconds);
    r.rawStart = constructiveSchedule(name, instance, ctx, &r.rollouts, until, until);
    r.startSource = name;
  } catch (const RolloutAbandoned& e) {
    // A learned rollout that would take more than half the budget (at 500 x 2000 one greedy
    // rollout takes over a minute): cEDF's start, at once, and the later stages the rest.
    clock.say("start", fmt::format("{}: {}: cEDF's start instead", name, e.what()));
    r.clockDecided.push_back(fmt::format("start: {}'s rollout given up by the clock", name));
    r.rawStart = ConstraintAwareEdfPolicy().schedule(instance);
    r.startSource = "cedf";
    r.rollouts.reset();
  }
  r.startSeconds = clock();
  if (!clock.onStage) return;  // the line below is all the validation is for
  const ValidationReport v = validateSchedule(instance, *r.rawStart);
  clock.say(
      "start",
      fmt::format(
          "{}{}: makespan {:.2f}, {}", r.startSource,
          r.rollouts ? rolloutsText(*r.rollouts, ctx.rollouts.count) : std::string(), v.makespan,
          v.feasible ? std::string("feasible")
                     : fmt::format("{} of {} tasks feasible", v.numFeasible, instance.numTasks())));
}

MethodResult runConstructive(const std::string& name, const Instance& instance,
                             const MethodContext& ctx) {
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  try {
    const auto until = rolloutsUntil(clock, ctx.timeLimitSeconds);
    r.schedule = constructiveSchedule(name, instance, ctx, &r.rollouts, until, until);
  } catch (const RolloutAbandoned& e) {
    // The method asked for is this policy's schedule: none within the budget, said so.
    r.seconds = clock();
    r.feasible = false;
    r.status = SolveStatus::NoSolution;
    r.stopReason = StopReason::TimeLimit;
    r.message = fmt::format("{}: no schedule within the time limit ({})", name, e.what());
    r.clockDecided.push_back(fmt::format("{}: its rollout given up by the clock", name));
    return r;
  }
  r.seconds = clock();
  r.bestStage = name;
  judge(instance, r);
  r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
  r.stopReason = StopReason::Done;
  if (r.feasible) {
    r.trajectory.push_back({r.seconds, r.makespan, -kInf});
    clock.notify(r.seconds, r.makespan);
  }
  return r;
}

}  // namespace headstart::detail

namespace headstart {

bool rollsOut(const std::string& method) {
  return method == "cedf" || isLearnedPolicy(method);
}

void requirePolicyRollouts(const MethodContext& ctx, const std::string& where) {
  // The registry's ranges, as everywhere else.
  for (const BoundOption<RolloutOptions>& o : rolloutOptionSet().options())
    checkOptionValue(o.spec, o.get(ctx.rollouts), where + ": " + o.spec.field);
}

Schedule constructiveSchedule(const std::string& name, const Instance& instance,
                              const MethodContext& ctx, std::optional<RolloutReport>* record,
                              const std::function<bool(double)>& stop,
                              const std::function<bool(double)>& giveUp) {
  requirePolicyRollouts(ctx, name);
  // A learned policy's one greedy rollout goes through bestRollout too where a budget is
  // given, so that the budget can give it up (RolloutAbandoned).
  if (!rollsOut(name) || (ctx.rollouts.count == 1 && !(giveUp && isLearnedPolicy(name))))
    return constructivePolicy(name, ctx.model)->schedule(instance);
  BestRollout best;
  std::string model;
  double temperature = ctx.rollouts.policyTemperature;
  if (name == "cedf") {
    const ConstraintAwareEdfPolicy cedf;
    temperature = ctx.rollouts.heuristicTemperature;
    auto t0 = std::chrono::steady_clock::now();
    const auto lap = [&t0] {
      const auto now = std::chrono::steady_clock::now();
      const double s = std::chrono::duration<double>(now - t0).count();
      t0 = now;
      return s;
    };
    std::vector<Schedule> all = {cedf.schedule(instance)};
    double last = lap();
    const auto sample = [&](int s) {
      return cedf.sample(instance, ctx.seed + static_cast<std::uint64_t>(s), temperature);
    };
    const int samples = ctx.rollouts.count - 1, jobs = ctx.milp.solverOptions.threads;
    if (jobs > 1) {
      // --threads: the samples shared out over worker processes, the same ones in order; each
      // worker asks `stop` with its own last time (an empty answer: the budget ended it).
      for (const std::string& bytes :
           mapInWorkerProcesses(samples, jobs, [&](int s) -> std::string {
             if (stop && stop(last)) return {};
             ByteWriter w;
             w.put(sample(s).tasks);
             last = lap();
             return w.bytes;
           })) {
        if (bytes.empty()) continue;
        ByteReader r(bytes);
        all.emplace_back();
        r.get(all.back().tasks);
      }
    } else {
      for (int s = 0; s < samples && !(stop && stop(last)); ++s) {
        all.push_back(sample(s));
        last = lap();
      }
    }
    best = bestOf(instance, std::move(all));
  } else {
    model = ctx.model.empty() ? findShippedModel(name) : ctx.model;
    // --threads: the sampled rollouts over worker processes, as cEDF's.
    best = sharedModel(model)->bestRollout(instance, ctx.rollouts.count, ctx.seed, temperature,
                                           stop, ctx.milp.solverOptions.threads, giveUp);
  }
  if (record && ctx.rollouts.count > 1) {  // a greedy schedule has no report
    RolloutReport rep;
    rep.policy = name;
    rep.model = model.empty() ? std::string() : std::filesystem::path(model).filename().string();
    rep.rollouts = best.rollouts;
    rep.temperature = temperature;
    rep.seed = ctx.seed;
    rep.chosen = best.chosen;
    rep.feasible = best.feasible;
    rep.violation = best.violation;
    *record = std::move(rep);
  }
  return std::move(best.schedule);
}

const OptionSet<RolloutOptions>& rolloutOptionSet() {
  static const OptionSet<RolloutOptions> set = [] {
    OptionSet<RolloutOptions> s("start");
    s.shared<int>("policy-rollouts", &RolloutOptions::count)
        .shared<double>("policy-temperature", &RolloutOptions::policyTemperature)
        .shared<double>("heuristic-temperature", &RolloutOptions::heuristicTemperature);
    return s;
  }();
  return set;
}

}  // namespace headstart

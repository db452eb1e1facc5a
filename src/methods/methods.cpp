#include "headstart/methods/method.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <mutex>
#include <numeric>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/search/trust_region.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

// Just above a makespan: the margin of every cutoff and bound the pipelines derive from a
// schedule, so that the schedule itself stays inside what they allow.
double justAbove(double ms) {
  return ms + std::max(1e-6, 1e-6 * ms);
}

using Clock = std::chrono::steady_clock;

// The shipped model of a learned policy that fits the instance: bcrl100 (trained at
// 20 x 100) from 50 tasks up where it is shipped, else the policy's own (10 x 20).
std::string shippedModelFor(const std::string& policy, const Instance& instance) {
  if (policy == "bcrl" && instance.numTasks() >= 50) try {
      return findShippedModel("bcrl100");
    } catch (const InputError&) {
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
  return ctx.prediction == "softmax"
             ? policy->predictSoftmax(instance)
             : policy->predictAssignments(instance, ctx.guidanceSamples, ctx.seed);
}

const std::vector<MethodInfo> kMethods = {
    {"edf", MethodKind::Constructive,
     "earliest deadline first, to the agent that finishes first (ignores order constraints)",
     false},
    {"cedf", MethodKind::Constructive,
     "constraint-aware EDF: only tasks whose predecessors are scheduled are eligible", false},
    {"bc", MethodKind::Constructive, "the graph network trained by behaviour cloning", false},
    {"bcrl", MethodKind::Constructive, "the network fine-tuned by reinforcement learning", false},
    {"milp", MethodKind::Exact,
     "the exact MILP (CBC, GLPK or HiGHS), warm-started when given a start", true},
    {"repair", MethodKind::Search,
     "makes the start feasible by sub-MILPs around its violations (start: cedf by default)", true},
    {"lns", MethodKind::Search,
     "repair, then large-neighbourhood search over sub-MILPs for the whole budget", true},
    {"repair+milp", MethodKind::Pipeline,
     "the start repaired, then handed to the exact MILP as its incumbent", true},
    {"lns+milp", MethodKind::Pipeline,
     "the start repaired and polished by a short LNS (head-start time), then the exact MILP", true},
    {"auto", MethodKind::Pipeline,
     "the fastest measured plan for the instance's size (docs/search.md): where the full MILP "
     "proves, cEDF's best of 1024 + LNS + the proof; above, LNS from the best start for the "
     "whole budget",
     true},
};

// The users' registered policies, after the built-in methods.
struct UserPolicy {
  MethodInfo info;
  std::shared_ptr<const Policy> policy;
};
std::mutex& userMutex() {
  static std::mutex m;
  return m;
}
std::vector<UserPolicy>& userPolicies() {
  static std::vector<UserPolicy> v;
  return v;
}
std::shared_ptr<const Policy> findUserPolicy(const std::string& name) {
  const std::lock_guard lock(userMutex());
  for (const UserPolicy& u : userPolicies())
    if (u.info.name == name) return u.policy;
  return nullptr;
}

// A user's policy behind the Policy interface, its schedules checked before anyone uses
// them (a user's code may return anything).
class CheckedPolicy : public Policy {
 public:
  explicit CheckedPolicy(std::shared_ptr<const Policy> p) : p_(std::move(p)) {}
  std::string name() const override { return p_->name(); }
  Schedule schedule(const Instance& instance) const override {
    Schedule s = p_->schedule(instance);
    const std::string who = "policy " + p_->name();
    if (static_cast<int>(s.tasks.size()) != instance.numTasks())
      throw InputError(fmt::format("{}: its schedule has {} tasks, the instance {}", who,
                                   s.tasks.size(), instance.numTasks()));
    for (int k = 0; k < instance.numTasks(); ++k) {
      const ScheduledTask& t = s.tasks[k];
      const std::string task = fmt::format("{}: task {}", who, instance.task(k).id);
      if (t.agent < -1 || t.agent >= instance.numAgents())
        throw InputError(fmt::format("{}: agent {} does not exist ({} agents)", task, t.agent,
                                     instance.numAgents()));
      if (t.agent >= 0 && !instance.canDo(t.agent, k))
        throw InputError(
            fmt::format("{}: agent {} cannot do it", task, instance.agent(t.agent).id));
      if (!std::isfinite(t.start) || !std::isfinite(t.finish) || t.finish < t.start)
        throw InputError(
            fmt::format("{}: start {} and finish {} are not finite with finish >= start", task,
                        t.start, t.finish));
    }
    return s;
  }

 private:
  std::shared_ptr<const Policy> p_;
};

bool validPolicyName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}

// A clock for one method run; every stage's events are put on it, and the improving ones go
// to the context's incumbent callback.
// A first-feasible rule stops the method at the first event, after the user's callback saw it.
struct Stopwatch {
  Clock::time_point t0 = Clock::now();
  std::function<bool(double, double)> callback;
  bool firstFeasible = false;
  mutable double best = kInf;
  mutable bool stopped = false;  ///< the callback (or the first-feasible rule) asked to stop
  mutable std::string why;       ///< "callback" or "first-feasible"
  std::function<void(const MethodStageEvent&)> onStage;
  double operator()() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }
  /// A stage began or ended: a line for the context's onStage.
  void say(const std::string& stage, const std::string& text) const {
    if (onStage) onStage({(*this)(), stage, text});
  }
  bool watching() const { return callback || firstFeasible; }
  /// A new incumbent; false when the method must stop (now or earlier).
  bool notify(double seconds, double objective) const {
    if (stopped) return false;
    if (!watching() || !(objective < best - 1e-9)) return true;
    best = objective;
    if (callback && !callback(seconds, objective)) {
      stopped = true;
      why = "callback";
    } else if (firstFeasible) {
      stopped = true;
      why = "first-feasible";
    }
    return !stopped;
  }
};
Stopwatch clockFor(const MethodContext& ctx) {
  Stopwatch w;
  w.callback = ctx.onIncumbent;
  w.firstFeasible = ctx.firstFeasible;
  w.onStage = ctx.onStage;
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

Schedule constructiveSchedule(const std::string& name, const Instance& instance,
                              const MethodContext& ctx, MethodResult& r) {
  return constructiveSchedule(name, instance, ctx, &r.rollouts);
}
// The start: given, made by a constructive method (timed), or the method's default.
void makeStart(const Instance& instance, const MethodContext& ctx, const std::string& fallback,
               const Stopwatch& clock, MethodResult& r) {
  if (ctx.start) {
    r.rawStart = ctx.start;
    r.startSource = ctx.startName.empty() ? "given" : ctx.startName;
    return;
  }
  const std::string name = ctx.startMethod.empty() ? fallback : ctx.startMethod;
  if (name.empty()) return;
  const auto info = findMethod(name);
  if (!info || info->kind != MethodKind::Constructive)
    throw InputError(fmt::format("start: \"{}\" is not a constructive method ({})", name,
                                 fmt::join(methodNames(MethodKind::Constructive), ", ")));
  r.rawStart = constructiveSchedule(name, instance, ctx, r);
  r.startSource = name;
  r.startSeconds = clock();
  if (!clock.onStage) return;  // the line below is all the validation is for
  const ValidationReport v = validateSchedule(instance, *r.rawStart);
  clock.say("start", fmt::format("{}{}: makespan {:.2f}, {}", name,
                                 ctx.policyRollouts > 1 && rollsOut(name)
                                     ? fmt::format(" best of {}", ctx.policyRollouts)
                                     : std::string(),
                                 v.makespan,
                                 v.feasible ? std::string("feasible")
                                            : fmt::format("{} of {} tasks feasible", v.numFeasible,
                                                          instance.numTasks())));
}

MethodResult runConstructive(const std::string& name, const Instance& instance,
                             const MethodContext& ctx) {
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  r.schedule = constructiveSchedule(name, instance, ctx, r);
  r.seconds = clock();
  r.bestStage = name;
  judge(instance, r);
  r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
  r.stopReason = "done";
  if (r.feasible) {
    r.trajectory.push_back({r.seconds, r.makespan, -kInf});
    clock.notify(r.seconds, r.makespan);
  }
  return r;
}

// When repair fails from the start: other starts, each repaired in turn, until one is
// feasible or the clock reaches `until`: cEDF's randomised rollouts (a new seed and a
// warmer temperature each time round), the learned policy (where a model loads), and every
// task inserted from empty. Recorded in r.headStart["restarts"]; r.startSource names the
// start that worked.
std::optional<Schedule> restartRepairs(const Instance& instance, const MethodContext& ctx,
                                       const Stopwatch& clock, double until, MethodResult& r) {
  nlohmann::json tries = nlohmann::json::array();
  bool learnedOk = true, emptyTried = false;
  std::optional<Schedule> found;
  for (int round = 0; !found && clock() < until - 0.05 && !interruptRequested() && round < 1000;
       ++round) {
    const int kind = round % 3;
    std::string name;
    Schedule start;
    const double begin = clock();
    try {
      if (kind == 0) {
        MethodContext c = ctx;
        c.policyRollouts = 64;
        c.seed = ctx.seed + 7919ull * static_cast<std::uint64_t>(round + 1);
        c.heuristicTemperature = ctx.heuristicTemperature * (1.0 + round / 3);
        start = constructiveSchedule("cedf", instance, c, nullptr);
        name = fmt::format("cedf@64 (seed {}, temperature {:.3g})", c.seed, c.heuristicTemperature);
      } else if (kind == 1) {
        if (!learnedOk) continue;
        MethodContext c = ctx;
        c.policyRollouts = 16;
        c.seed = ctx.seed + 104729ull * static_cast<std::uint64_t>(round + 1);
        c.policyTemperature = 1.0;
        c.model = shippedModelFor("bcrl", instance);
        start = constructiveSchedule("bcrl", instance, c, nullptr);
        name = "bcrl@16 (" + std::filesystem::path(c.model).filename().string() + ")";
      } else {
        if (emptyTried) continue;
        emptyTried = true;
        start.tasks.assign(static_cast<std::size_t>(instance.numTasks()), ScheduledTask{});
        name = "empty (every task inserted)";
      }
    } catch (const std::exception& e) {
      // No learned model here (a build without libtorch, no model file): skip it.
      if (kind == 1) learnedOk = false;
      tries.push_back({{"start", kind == 1 ? "bcrl" : "cedf"}, {"error", e.what()}});
      continue;
    }
    // Each restart gets repair's own cap, or a quarter of what is left when that is more: a
    // cap too short for the first start must not doom the others.
    RepairOptions ro;
    const double left = until - clock();
    ro.timeLimitSeconds = std::max(0.05, std::min(left, std::max(ctx.repairSeconds, 0.25 * left)));
    clock.say("restart", "repair from " + name);
    const RepairResult rep = repairSchedule(instance, start, ro);
    clock.say("restart", fmt::format("from {}: {}", name, rep.message));
    tries.push_back({{"start", name},
                     {"feasible", rep.schedule.has_value()},
                     {"seconds", clock() - begin},
                     {"message", rep.message}});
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
  r.headStart["restarts"] = tries;
  return found;
}

// Repair, then (lns) LNS for `lnsSeconds`: the head start of pipelines, or the whole of the
// search methods. Leaves r.usedStart empty when repair found nothing, from the start or
// from the others tried after it (restartRepairs).
void polish(const Instance& instance, const MethodContext& ctx, bool lns, double lnsSeconds,
            long long stall, const Stopwatch& clock, MethodResult& r, bool pipelineProof = false) {
  const double begin = clock();
  RepairOptions ro;
  ro.timeLimitSeconds = std::max(0.01, std::min(ctx.repairSeconds, ctx.timeLimitSeconds - begin));
  clock.say("repair", "started");
  const RepairResult rep = repairSchedule(instance, *r.rawStart, ro);
  clock.say("repair", rep.message.empty() ? std::string("done") : rep.message);
  r.headStart = {{"start", r.startSource},
                 {"repair",
                  {{"feasible", rep.schedule.has_value()},
                   {"start_feasible", rep.startFeasible},
                   {"proven_infeasible", rep.provenInfeasible},
                   {"violated_tasks", rep.violatedTasks},
                   {"freed_tasks", rep.freedTasks},
                   {"reassigned_tasks", rep.reassignedTasks},
                   {"retimed_tasks", rep.retimedTasks},
                   {"rounds", rep.rounds},
                   {"descent_steps", rep.descentIterations},
                   {"seconds", rep.seconds},
                   {"message", rep.message}}}};
  if (!r.rollouts.is_null()) r.headStart["start_rollouts"] = r.rollouts;
  r.message = rep.message;
  if (rep.provenInfeasible) r.status = SolveStatus::Infeasible;
  std::optional<Schedule> repaired = rep.schedule;
  if (!repaired && !rep.provenInfeasible) {
    // Never give up with time left: other starts, each repaired, until one is feasible.
    // A pipeline keeps half of what is left for its proof.
    const double until = lns ? ctx.timeLimitSeconds
                             : (pipelineProof ? clock() + 0.5 * (ctx.timeLimitSeconds - clock())
                                              : ctx.timeLimitSeconds);
    repaired = restartRepairs(instance, ctx, clock, until, r);
  }
  if (!repaired) return;
  r.usedStart = repaired;
  r.bestStage = rep.schedule && rep.startFeasible ? "start" : "repair";
  r.trajectory.push_back({clock(), makespan(*r.usedStart), -kInf});
  const bool goOn = clock.notify(r.trajectory.back().seconds, r.trajectory.back().objective);
  // A schedule at the makespan lower bound is optimal: nothing is left to search or prove.
  const double bound = makespanLowerBound(instance);
  r.headStart["lower_bound"] = bound;
  if (atBound(*r.usedStart, bound)) {
    r.status = SolveStatus::Optimal;
    r.stopReason = "bound";
    return;
  }
  if (!goOn) {
    r.stopReason = clock.why;
    return;
  }
  if (withinGap(ctx, makespan(*r.usedStart), bound)) {
    r.stopReason = "gap";
    return;
  }
  if (!lns) return;
  LnsOptions lo;
  lo.seed = ctx.seed;
  // The LNS's share, within what is left of the budget after the start and repair.
  lo.timeLimitSeconds = std::max(0.0, std::min(lnsSeconds, ctx.timeLimitSeconds - clock()));
  lo.maxStall = stall;
  lo.maxIterations = ctx.lnsIterations;
  // With a gap rule, LNS stops at a makespan within the gap of the lower bound.
  lo.targetMakespan =
      ctx.relativeGap > 0
          ? std::max(boundTarget(bound), bound / (1.0 - std::min(ctx.relativeGap, 0.999)))
          : boundTarget(bound);
  if (!ctx.lnsGuidance.empty()) {
    const double before = clock();
    if (!isLearnedPolicy(ctx.lnsGuidance))
      throw InputError(
          fmt::format("lns guidance: \"{}\" is not a learned policy (bc, bcrl)", ctx.lnsGuidance));
    const std::string model = !ctx.model.empty() && ctx.startMethod == ctx.lnsGuidance
                                  ? ctx.model
                                  : findShippedModel(ctx.lnsGuidance);
    const AssignmentPrediction pred = predictionOf(model, instance, ctx);
    lo.learned = predictedNeighbourhood(pred.probability, pred.numAgents, pred.numTasks);
    double meanConfidence = 0.0;
    for (int k = 0; k < instance.numTasks(); ++k)
      meanConfidence += pred.confidence(k) / instance.numTasks();
    r.headStart["guidance"] = {{"policy", ctx.lnsGuidance},
                               {"model", std::filesystem::path(model).filename().string()},
                               {"prediction", ctx.prediction},
                               {"samples", pred.samples},
                               {"mean_confidence", meanConfidence},
                               {"seconds", clock() - before}};
    lo.timeLimitSeconds = std::max(0.0, lo.timeLimitSeconds - (clock() - before));
  }
  const double at = clock();
  if (clock.watching())
    lo.onIncumbent = [&clock, at](double t, double ms) { return clock.notify(at + t, ms); };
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
                               lr.improvements, lr.seconds, lr.stopReason));
  for (const auto& e : lr.trajectory) r.trajectory.push_back({at + e.seconds, e.objective, -kInf});
  if (lr.improvements > 0) r.bestStage = "lns";
  r.usedStart = lr.schedule;
  nlohmann::json traj = nlohmann::json::array();
  for (const auto& e : lr.trajectory) traj.push_back({e.seconds, e.objective});
  r.headStart["lns"] = {{"start_makespan", lr.startMakespan},
                        {"makespan", lr.makespan},
                        {"iterations", lr.iterations},
                        {"insertion_steps", lr.insertionSteps},
                        {"improvements", lr.improvements},
                        {"seconds", lr.seconds},
                        {"seed", ctx.seed},
                        {"stop_reason", lr.stopReason},
                        {"trajectory", traj}};
  nlohmann::json hoods = nlohmann::json::array();
  for (const auto& n : lr.neighbourhoods)
    hoods.push_back({{"name", n.name},
                     {"tries", n.tries},
                     {"improvements", n.improvements},
                     {"solved_optimal", n.solvedOptimal}});
  r.headStart["lns"]["neighbourhoods"] = hoods;
  r.stopReason = clock.stopped ? clock.why : lr.stopReason;
  if (lr.stopReason == "target") {
    if (atBound(*r.usedStart, bound)) {
      r.status = SolveStatus::Optimal;
      r.stopReason = "bound";
    } else {
      r.stopReason = "gap";
    }
  }
}

// Bound propagation before any search: an instance it proves infeasible ends at once, with
// the explanation (true then).
bool provenInfeasibleFirst(const Instance& instance, const Stopwatch& clock, MethodResult& r) {
  const std::string why = boundPropagationInfeasibility(instance);
  if (why.empty()) return false;
  r.status = SolveStatus::Infeasible;
  r.stopReason = "infeasible";
  r.message = "the instance is infeasible (bound propagation): " + why;
  r.seconds = clock();
  return true;
}

MethodResult runSearch(const std::string& name, const Instance& instance,
                       const MethodContext& ctx) {
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  if (provenInfeasibleFirst(instance, clock, r)) return r;
  makeStart(instance, ctx, "cedf", clock, r);
  const bool lns = name == "lns";
  polish(instance, ctx, lns, ctx.timeLimitSeconds - clock(), 0, clock, r);
  r.headStartSeconds = clock() - r.startSeconds;
  r.headStart["seconds"] = r.headStartSeconds;
  r.schedule = r.usedStart;
  r.seconds = clock();
  judge(instance, r);
  if (r.status != SolveStatus::Infeasible && !(r.status == SolveStatus::Optimal && r.feasible))
    r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
  if (interruptRequested()) r.status = SolveStatus::Interrupted;
  if (r.status == SolveStatus::Interrupted)
    r.stopReason = "interrupted";
  else if (clock.stopped)
    r.stopReason = clock.why;
  else if (r.status == SolveStatus::Optimal)
    r.stopReason = "bound";
  else if (r.stopReason == "gap" && r.feasible)
    ;  // the gap rule ended it
  else if (!lns || r.stopReason.empty())
    r.stopReason = r.status == SolveStatus::Infeasible ? "infeasible"
                   : r.feasible                        ? "done"
                                                       : "no-solution";
  return r;
}

// Local branching around the polished start (MethodContext::handOff "local"): returns the
// cuts that remove the neighbourhoods proven to hold nothing better than r.usedStart, which
// it may improve. Every region solve is a restriction of the full model, so what it finds
// is feasible; an exhausted region holds nothing below the cutoff, so the cuts keep every
// better schedule.
std::vector<MilpSolveOptions::AssignmentRow> localBranching(const Instance& instance,
                                                            const MethodContext& ctx,
                                                            const Stopwatch& clock,
                                                            MethodResult& r) {
  std::vector<MilpSolveOptions::AssignmentRow> cuts;
  if (!r.usedStart || ctx.milp.objective != MilpObjective::Makespan) return cuts;
  const int T = instance.numTasks();
  const int k =
      std::min(T, std::max(2, static_cast<int>(std::lround(ctx.localBranchingShare * T))));
  const double begin = clock();
  const double until = std::min(begin + ctx.localBranchingSeconds, ctx.timeLimitSeconds);
  nlohmann::json rounds = nlohmann::json::array();
  const auto solver = makeSolver(ctx.milp.solver);
  if (!solver) throw InputError("local branching: unknown solver \"" + ctx.milp.solver + "\"");
  const double lowerBound = makespanLowerBound(instance);
  while (clock() < until - 0.01 && !clock.stopped && !interruptRequested() &&
         !atBound(*r.usedStart, lowerBound)) {
    const double ms = makespan(*r.usedStart);
    // The model of this round: bounded by the centre's makespan when the proof is, so that
    // the region's MILP is as small as the proof's.
    const SchedulingMilp milp(instance, ctx.milp.formulation, MilpObjective::Makespan,
                              ctx.proofBounds == "on" ? justAbove(ms) : kInf);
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
    so.preprocess = ctx.proofPreprocess == "on";
    const SolveResult sr = solver->solve(model, so, nullptr);
    nlohmann::json round = {{"status", toString(sr.status)},
                            {"nodes", sr.nodes},
                            {"seconds", sr.seconds},
                            {"improved", false}};
    bool improved = false;
    if (!sr.solution.empty()) {
      const SchedulingMilp::ReadBack back = milp.scheduleFrom(sr.solution);
      if (back.problem.empty() && validateSchedule(instance, back.schedule).feasible &&
          makespan(back.schedule) < ms - 1e-9) {
        improved = true;
        round["improved"] = true;
        round["makespan"] = makespan(back.schedule);
        r.usedStart = back.schedule;
        r.bestStage = "local-branching";
        r.trajectory.push_back({clock(), makespan(back.schedule), -kInf});
        clock.notify(r.trajectory.back().seconds, r.trajectory.back().objective);
      }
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
  r.headStart["local_branching"] = {
      {"k", k}, {"rounds", rounds}, {"cuts", cuts.size()}, {"seconds", clock() - begin}};
  return cuts;
}

// The full MILP with whatever start there is, on the method's clock.
void prove(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
           MethodResult& r, bool pipeline) {
  std::vector<MilpSolveOptions::AssignmentRow> localCuts;
  if (pipeline && ctx.handOff == "local" && r.usedStart) {
    localCuts = localBranching(instance, ctx, clock, r);
    if (atBound(*r.usedStart, makespanLowerBound(instance))) {
      // Local branching reached the makespan lower bound: optimal, no proof needed.
      r.schedule = r.usedStart;
      r.status = SolveStatus::Optimal;
      r.stopReason = "bound";
      return;
    }
  }
  std::optional<WarmStart> start;
  const std::optional<Schedule>& handed = r.usedStart ? r.usedStart : r.rawStart;
  if (handed) start = WarmStart{*handed, ctx.startMode, r.startSource};
  if (r.usedStart && start) start->source += r.headStart.contains("lns") ? "+lns" : "+repair";
  const double offset = clock();
  MilpSolveOptions o = ctx.milp;
  o.solverOptions.timeLimitSeconds = std::max(0.01, ctx.timeLimitSeconds - offset);
  // A solver process still running at the end of the budget is stopped, then killed a tenth
  // of the budget's grace later (its best streamed incumbent kept): the rest of the grace is
  // for reading back, writing the result and the program's exit (measured 0.64 to 0.9 s from
  // the kill to the end of the command at 20 x 100).
  o.solverOptions.killAfterSeconds = killAfterBudget(ctx);
  // A pipeline's proof skips CBC's preprocessing unless told otherwise (see
  // MethodContext::proofPreprocess); `milp`, cold or with a raw start, keeps CBC's default.
  if (ctx.proofPreprocess == "off" || (ctx.proofPreprocess == "auto" && pipeline))
    o.solverOptions.preprocess = false;
  else if (ctx.proofPreprocess == "on")
    o.solverOptions.preprocess = true;
  // The cutoff hand-off: only for the makespan objective and a feasible (polished) start.
  // With local branching's cuts the start lies outside the proof's model: the cutoff alone
  // carries it.
  const bool cutoff = r.usedStart && o.objective == MilpObjective::Makespan &&
                      (ctx.handOff == "cutoff" || ctx.handOff == "both" || !localCuts.empty());
  o.assignmentRows = localCuts;
  double cutoffValue = kInf;
  if (cutoff) {
    const double ms = makespan(*r.usedStart);
    cutoffValue = justAbove(ms);
    o.solverOptions.cutoff = cutoffValue;
    if (ctx.handOff == "cutoff" || !localCuts.empty()) start.reset();
  }
  // The bounds the polished start implies: no better schedule finishes any task after its
  // makespan (the same margin as the cutoff, so the start itself stays in the model).
  if (pipeline && ctx.proofBounds == "on" && r.usedStart &&
      o.objective == MilpObjective::Makespan && o.formulation == Formulation::Strong) {
    const double ms = makespan(*r.usedStart);
    o.makespanBound = justAbove(ms);
    r.headStart["proof_bound"] = o.makespanBound;
  }
  // Branching hints: the start's assignment, or a learned policy's prediction.
  if (pipeline && ctx.proofBranching != "off") {
    const double begin = clock();
    nlohmann::json info = {{"source", ctx.proofBranching}};
    if (ctx.proofBranching != "start") info["prediction"] = ctx.prediction;
    if (ctx.proofBranching == "start" && r.usedStart) {
      for (int k = 0; k < instance.numTasks(); ++k)
        o.assignmentHints.push_back({r.usedStart->tasks[k].agent, k, 1, 1});
    } else if (ctx.proofBranching != "start") {
      const std::string file = !ctx.model.empty() && ctx.startMethod == ctx.proofBranching
                                   ? ctx.model
                                   : findShippedModel(ctx.proofBranching);
      const AssignmentPrediction pred = predictionOf(file, instance, ctx);
      std::vector<int> tasks(pred.numTasks);
      std::iota(tasks.begin(), tasks.end(), 0);
      std::stable_sort(tasks.begin(), tasks.end(),
                       [&pred](int a, int b) { return pred.confidence(a) > pred.confidence(b); });
      for (std::size_t rank = 0; rank < tasks.size(); ++rank)
        o.assignmentHints.push_back(
            {pred.likeliestAgent(tasks[rank]), tasks[rank], static_cast<int>(rank) + 1, 1});
    }
    info["seconds"] = clock() - begin;
    r.headStart["branching"] = info;
  }
  // The MILP's incumbents go to the callback on the method's clock; with another objective
  // than the makespan they are compared among themselves only.
  if (o.objective != MilpObjective::Makespan) clock.best = kInf;
  if (ctx.relativeGap > 0) o.solverOptions.relativeGap = ctx.relativeGap;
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
  const std::string stageName = pipeline ? "proof" : "milp";
  clock.say(stageName,
            fmt::format("building the model ({} x {}{})", instance.numAgents(), instance.numTasks(),
                        start ? ", start " + start->source : std::string()));
  MilpScheduleResult m;
  try {
    m = solveSchedulingMilp(instance, o, start ? &*start : nullptr);
  } catch (const InputError& e) {
    if (!r.usedStart) throw;
    // A model the solver cannot take (too large) after a head start: the head start's
    // schedule is the answer, the failed proof its stop reason.
    m = {};
    m.solve.status = SolveStatus::Error;
    m.solve.message = std::string("the proof could not start: ") + e.what();
  } catch (const std::bad_alloc&) {
    m = {};
    m.solve.status = SolveStatus::Error;
    m.solve.message = "the proof ran out of memory building its model";
  }
  if (r.headStart.contains("branching")) r.headStart["branching"]["hints"] = m.numBranchingHints;
  if (cutoff) {
    r.headStart["hand_off"] = ctx.handOff;
    r.headStart["cutoff"] = cutoffValue;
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
  // The solver's clock starts once the model is built.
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
  r.status = m.solve.status;
  r.schedule = m.schedule;
  const std::string stageBefore = r.bestStage;
  if (r.schedule) r.bestStage = pipeline ? "proof" : "milp";
  // Best so far, always: the proof may end without an incumbent of its own (a time limit,
  // a killed or failed solver process, an interrupt) or with a worse one than the head
  // start's (a start the solver did not take): the polished start is then the answer.
  const bool proofBetter =
      r.schedule &&
      (!r.usedStart || (validateSchedule(instance, *r.schedule).feasible &&
                        makespan(*r.schedule) <=
                            makespan(*r.usedStart) + 1e-6 * std::max(1.0, makespan(*r.usedStart))));
  const bool proofFailed = r.status == SolveStatus::Error;
  if (r.usedStart && !proofBetter && r.status != SolveStatus::Infeasible) {
    r.schedule = r.usedStart;
    r.bestStage = stageBefore;
    // Optimal without a schedule of its own: the cutoff proved the polished start optimal.
    // Optimal with a worse schedule than the start's would be a wrong proof: not claimed.
    if ((r.status == SolveStatus::Optimal && m.schedule) || r.status == SolveStatus::Error ||
        r.status == SolveStatus::NoSolution)
      r.status = SolveStatus::Feasible;
  }
  r.message = m.solve.message.empty() ? m.readBackProblem : m.solve.message;
  r.milp = std::move(m);
  switch (r.status) {
    case SolveStatus::Optimal:
      r.stopReason = "optimal";
      break;
    case SolveStatus::Infeasible:
      r.stopReason = "infeasible";
      break;
    case SolveStatus::Interrupted:
      r.stopReason = "interrupted";
      break;
    case SolveStatus::Error:
      r.stopReason = "error";
      break;
    default:
      if (proofFailed) {
        // The head start's schedule stands; the proof's failure is why the method ended.
        r.stopReason = "proof-failed";
        break;
      }
      if (r.milp->solve.stoppedByCallback) {
        r.stopReason = clock.why.empty() ? "callback" : clock.why;
        break;
      }
      if (r.milp->solve.stoppedByGap) {
        r.stopReason = "gap";
        break;
      }
      r.stopReason = r.milp->solve.nodes > 0 && o.solverOptions.nodeLimit > 0 &&
                             r.milp->solve.nodes >= o.solverOptions.nodeLimit
                         ? "node-limit"
                         : "time-limit";
  }
}

MethodResult runExact(const Instance& instance, const MethodContext& ctx) {
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  makeStart(instance, ctx, "", clock, r);
  prove(instance, ctx, clock, r, false);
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

// Predict-and-search: the trust-region MILP around the policy's predicted assignment, solved
// before the proof; a better schedule from it becomes r.usedStart.
void searchTrustRegion(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                       MethodResult& r) {
  const double begin = clock();
  const std::string model = !ctx.model.empty() && ctx.startMethod == ctx.trustRegion
                                ? ctx.model
                                : findShippedModel(ctx.trustRegion);
  const AssignmentPrediction pred = predictionOf(model, instance, ctx);
  // On the model the polished start bounds, as the proof does (the same margin, so that the
  // start stays in it): with the bounds on, every latest finish is at most its makespan.
  const double bound =
      ctx.proofBounds == "on" && r.usedStart ? justAbove(makespan(*r.usedStart)) : kInf;
  const SchedulingMilp milp(instance, ctx.milp.formulation, MilpObjective::Makespan, bound);
  const int count = static_cast<int>(std::lround(ctx.trustRegionShare * instance.numTasks()));
  const TrustRegion region =
      trustRegionFrom(milp, pred.probability, pred.numAgents, pred.numTasks, count,
                      static_cast<int>(std::ceil(ctx.trustRegionDelta * count)));
  const MilpModel model2 = withTrustRegion(milp, region);
  SolverOptions so = ctx.milp.solverOptions;
  so.timeLimitSeconds =
      std::max(0.01, std::min(ctx.trustRegionSeconds, ctx.timeLimitSeconds - clock()));
  so.onIncumbent = nullptr;
  so.onProgress = nullptr;
  so.killAfterSeconds = killAfterBudget(ctx);
  // Only a better schedule than the polished one is of use: the start's makespan is a cutoff;
  // and, as in the pipelines' proof, CBC's preprocessing costs more than it buys here.
  if (r.usedStart)
    so.cutoff = makespan(*r.usedStart) - 1e-6 * std::max(1.0, makespan(*r.usedStart));
  so.preprocess = ctx.proofPreprocess == "on";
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
  nlohmann::json info = {
      {"policy", ctx.trustRegion},
      {"model", std::filesystem::path(model).filename().string()},
      {"prediction", ctx.prediction},
      {"tasks", region.tasks.size()},
      {"delta", region.delta},
      {"start_inside", start.has_value()},
      {"makespan_bound", std::isfinite(bound) ? nlohmann::json(bound) : nlohmann::json(nullptr)},
      {"columns", model2.columns.size()},
      {"status", toString(s.status)},
      {"objective",
       std::isfinite(s.objective) ? nlohmann::json(s.objective) : nlohmann::json(nullptr)},
      {"nodes", s.nodes},
      {"improved", false}};
  if (!s.solution.empty()) {
    const SchedulingMilp::ReadBack back = milp.scheduleFrom(s.solution);
    if (back.problem.empty() && validateSchedule(instance, back.schedule).feasible &&
        (!r.usedStart || makespan(back.schedule) < makespan(*r.usedStart) - 1e-9)) {
      r.usedStart = back.schedule;
      r.bestStage = "trust-region";
      info["improved"] = true;
      r.trajectory.push_back({clock(), makespan(back.schedule), -kInf});
      clock.notify(r.trajectory.back().seconds, r.trajectory.back().objective);
    }
  }
  info["seconds"] = clock() - begin;
  r.headStart["trust_region"] = info;
}

MethodResult runPipeline(const std::string& name, const Instance& instance,
                         const MethodContext& ctx) {
  if (!ctx.trustRegion.empty() && !isLearnedPolicy(ctx.trustRegion))
    throw InputError(
        fmt::format("trust region: \"{}\" is not a learned policy (bc, bcrl)", ctx.trustRegion));
  const Stopwatch clock = clockFor(ctx);
  MethodResult r;
  if (provenInfeasibleFirst(instance, clock, r)) return r;
  makeStart(instance, ctx, "cedf", clock, r);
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
    polish(instance, ctx, name == "lns+milp", ctx.timeLimitSeconds, 0, clock, r);
    r.headStartSeconds = clock() - r.startSeconds;
    r.headStart["seconds"] = r.headStartSeconds;
    r.headStart["proof_skipped"] = why;
    r.schedule = r.usedStart;
    r.seconds = clock();
    judge(instance, r);
    if (r.status != SolveStatus::Infeasible && r.status != SolveStatus::Optimal)
      r.status = r.feasible ? SolveStatus::Feasible : SolveStatus::NoSolution;
    if (interruptRequested()) r.status = SolveStatus::Interrupted;
    // The head start's own stop reason stands (time-limit, gap, bound, ...).
    if (r.status == SolveStatus::Interrupted)
      r.stopReason = "interrupted";
    else if (r.status == SolveStatus::Infeasible)
      r.stopReason = "infeasible";
    else if (r.status == SolveStatus::Optimal)
      r.stopReason = "bound";
    else if (!r.feasible)
      r.stopReason = "no-solution";
    else if (r.stopReason.empty())
      r.stopReason = "done";
    r.message = "no proof (" + why + "); the head start had the whole budget";
    return r;
  }
  polish(instance, ctx, name == "lns+milp", ctx.headStartSeconds, ctx.headStartStall, clock, r,
         true);
  r.headStartSeconds = clock() - r.startSeconds;
  r.headStart["seconds"] = r.headStartSeconds;
  if (r.status == SolveStatus::Infeasible) {
    // Repair freed every task and the MILP of them all is infeasible: that is the proof.
    r.seconds = clock();
    r.stopReason = "infeasible";
    return r;
  }
  if ((clock.stopped || r.stopReason == "gap") && r.usedStart) {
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
    r.stopReason = "bound";
    judge(instance, r);
    return r;
  }
  if (!ctx.trustRegion.empty() && !clock.stopped) {
    searchTrustRegion(instance, ctx, clock, r);
    if (r.usedStart && atBound(*r.usedStart, makespanLowerBound(instance))) {
      r.schedule = r.usedStart;
      r.status = SolveStatus::Optimal;
      r.seconds = clock();
      r.stopReason = "bound";
      judge(instance, r);
      return r;
    }
  }
  r.headStartSeconds = clock() - r.startSeconds;
  r.headStart["seconds"] = r.headStartSeconds;
  prove(instance, ctx, clock, r, true);
  r.seconds = clock();
  judge(instance, r);
  return r;
}

// `auto`: the plan autoPlan chooses, run as that method and recorded as the result's plan.
MethodResult runAuto(const Instance& instance, const MethodContext& ctx) {
  const AutoPlan plan = autoPlan(instance, ctx);
  MethodContext c = ctx;
  if (!plan.startMethod.empty()) c.startMethod = plan.startMethod;
  if (!plan.model.empty()) c.model = plan.model;
  c.policyRollouts = plan.policyRollouts;
  c.milp.solver = plan.solver;
  MethodResult r = plan.method == "lns"    ? runSearch(plan.method, instance, c)
                   : plan.method == "milp" ? runExact(instance, c)
                                           : runPipeline(plan.method, instance, c);
  r.plan = {{"method", plan.method},
            {"start", c.start ? (c.startName.empty() ? "given" : c.startName) : c.startMethod},
            {"policy_rollouts", c.policyRollouts},
            {"sequencing_columns", plan.sequencingColumns},
            {"threshold", kAutoProofColumns},
            {"solver", plan.solver},
            {"reason", plan.reason}};
  if (!plan.model.empty()) r.plan["model"] = std::filesystem::path(plan.model).filename().string();
  return r;
}

}  // namespace

// The engine of a plan's full MILP: the context's (CBC by default). Measured at 10 x 20 (50
// instances, docs/milp.md): after the head start CBC's proof is the faster on the median
// (0.53 of cold CBC against 0.62 with HiGHS's), HiGHS's on the hard tail (sums 154 s against
// 185 s); the plan keeps CBC and says so.
static void chooseEngine(AutoPlan& p, const MethodContext& ctx) {
  p.solver = ctx.milp.solver;
  if (p.method != "lns" && p.solver == "cbc")
    p.reason += "; CBC's proof (after the head start it proves faster than HiGHS on the median)";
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
    p.policyRollouts = ctx.policyRollouts;
    p.reason = fmt::format("objective {}: only the full MILP optimises it (from cEDF's start)",
                           toString(ctx.milp.objective));
    return p;
  }
  if (columns <= kAutoProofColumns) {
    p.method = "lns+milp";
    p.startMethod = userStart ? std::string() : "cedf";
    p.policyRollouts = userStart ? ctx.policyRollouts : 1024;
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
    p.policyRollouts = ctx.policyRollouts;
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
    p.model = shippedModelFor("bcrl", instance);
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

double budgetGraceSeconds(double timeLimitSeconds) {
  return 1.0 + 0.02 * std::max(0.0, timeLimitSeconds);
}

std::string toString(MethodKind kind) {
  switch (kind) {
    case MethodKind::Constructive:
      return "constructive";
    case MethodKind::Exact:
      return "exact";
    case MethodKind::Search:
      return "search";
    case MethodKind::Pipeline:
      return "pipeline";
  }
  return "?";
}

std::vector<MethodInfo> methodRegistry() {
  std::vector<MethodInfo> all = kMethods;
  const std::lock_guard lock(userMutex());
  for (const UserPolicy& u : userPolicies()) all.push_back(u.info);
  return all;
}

std::optional<MethodInfo> findMethod(const std::string& name) {
  for (const MethodInfo& m : methodRegistry())
    if (m.name == name) return m;
  return std::nullopt;
}

std::vector<std::string> methodNames() {
  std::vector<std::string> out;
  for (const MethodInfo& m : methodRegistry()) out.push_back(m.name);
  return out;
}

std::vector<std::string> methodNames(MethodKind kind) {
  std::vector<std::string> out;
  for (const MethodInfo& m : methodRegistry())
    if (m.kind == kind) out.push_back(m.name);
  return out;
}

std::string methodHelp() {
  std::string out;
  for (const MethodInfo& m : methodRegistry())
    out += fmt::format("\n  {:12} {}", m.name, m.description);
  return out;
}

void registerPolicy(std::shared_ptr<const Policy> policy, const std::string& description) {
  if (!policy) throw InputError("register policy: no policy given");
  const std::string name = policy->name();
  if (!validPolicyName(name))
    throw InputError(
        fmt::format("register policy: name \"{}\" must be 1-64 letters, digits, '_' or '-'", name));
  for (const MethodInfo& m : kMethods)
    if (m.name == name)
      throw InputError(fmt::format("register policy: \"{}\" is a built-in method's name", name));
  if (name == "baseline" || name == "oracle")
    throw InputError(fmt::format("register policy: \"{}\" is a bench method's name", name));
  const std::lock_guard lock(userMutex());
  MethodInfo info{name, MethodKind::Constructive,
                  description.empty() ? std::string("a user's registered policy") : description,
                  false, true};
  for (UserPolicy& u : userPolicies())
    if (u.info.name == name) {
      u = {std::move(info), std::move(policy)};
      return;
    }
  userPolicies().push_back({std::move(info), std::move(policy)});
}

bool unregisterPolicy(const std::string& name) {
  const std::lock_guard lock(userMutex());
  auto& v = userPolicies();
  const auto it =
      std::find_if(v.begin(), v.end(), [&](const UserPolicy& u) { return u.info.name == name; });
  if (it == v.end()) return false;
  v.erase(it);
  return true;
}

std::unique_ptr<Policy> constructivePolicy(const std::string& name, const std::string& modelPath) {
  if (auto user = findUserPolicy(name)) return std::make_unique<CheckedPolicy>(std::move(user));
  if (auto p = makePolicy(name, modelPath)) return p;
  throw InputError(fmt::format("\"{}\" is not a constructive method ({})", name,
                               fmt::join(methodNames(MethodKind::Constructive), ", ")));
}

bool rollsOut(const std::string& method) {
  return method == "cedf" || isLearnedPolicy(method);
}

void requirePolicyRollouts(const MethodContext& ctx, const std::string& where) {
  if (ctx.policyRollouts < 1 || ctx.policyRollouts > 10000)
    throw InputError(fmt::format("{}: policy rollouts {} (1 to 10000)", where, ctx.policyRollouts));
  if (!(ctx.policyTemperature > 0.0) || !std::isfinite(ctx.policyTemperature))
    throw InputError(fmt::format("{}: policy temperature {} is not a positive number", where,
                                 ctx.policyTemperature));
  if (!(ctx.heuristicTemperature > 0.0) || !std::isfinite(ctx.heuristicTemperature))
    throw InputError(fmt::format("{}: heuristic temperature {} is not a positive number", where,
                                 ctx.heuristicTemperature));
}

Schedule constructiveSchedule(const std::string& name, const Instance& instance,
                              const MethodContext& ctx, nlohmann::json* record) {
  requirePolicyRollouts(ctx, name);
  if (ctx.policyRollouts == 1 || !rollsOut(name))
    return constructivePolicy(name, ctx.model)->schedule(instance);
  BestRollout best;
  std::string model;
  double temperature = ctx.policyTemperature;
  if (name == "cedf") {
    const ConstraintAwareEdfPolicy cedf;
    temperature = ctx.heuristicTemperature;
    std::vector<Schedule> all = {cedf.schedule(instance)};
    for (int s = 0; s + 1 < ctx.policyRollouts; ++s)
      all.push_back(cedf.sample(instance, ctx.seed + static_cast<std::uint64_t>(s), temperature));
    best = bestOf(instance, std::move(all));
  } else {
    model = ctx.model.empty() ? findShippedModel(name) : ctx.model;
    best = sharedModel(model)->bestRollout(instance, ctx.policyRollouts, ctx.seed, temperature);
  }
  if (record) {
    *record = {{"policy", name},
               {"rollouts", best.rollouts},
               {"temperature", temperature},
               {"seed", ctx.seed},
               {"chosen", best.chosen},
               {"feasible", best.feasible},
               {"violation", best.violation}};
    if (!model.empty()) (*record)["model"] = std::filesystem::path(model).filename().string();
  }
  return std::move(best.schedule);
}

MethodResult runMethod(const std::string& name, const Instance& instance,
                       const MethodContext& context) {
  const auto info = findMethod(name);
  if (!info)
    throw InputError(
        fmt::format("method \"{}\" is not registered ({})", name, fmt::join(methodNames(), ", ")));
  if (!info->takesStart && (context.start || !context.startMethod.empty()))
    throw InputError(fmt::format("method {}: takes no start", name));
  auto oneOf = [&](const std::string& value, std::initializer_list<const char*> allowed,
                   const char* field) {
    for (const char* a : allowed)
      if (value == a) return;
    throw InputError(fmt::format("method {}: {} \"{}\" is not one of {}", name, field, value,
                                 fmt::join(allowed, ", ")));
  };
  oneOf(context.handOff, {"start", "cutoff", "both", "local"}, "hand-off");
  oneOf(context.proofBounds, {"on", "off"}, "proof-bounds");
  oneOf(context.proofBranching, {"off", "start", "bc", "bcrl"}, "proof-branching");
  if (std::find(solverNames().begin(), solverNames().end(), context.milp.solver) ==
      solverNames().end())
    throw InputError(fmt::format("method {}: solver \"{}\" is not one of {}", name,
                                 context.milp.solver, fmt::join(solverNames(), ", ")));
  const bool usesMilp = info->kind != MethodKind::Constructive &&
                        (info->kind != MethodKind::Search || name == "auto");
  if (context.milp.solver == "highs" && usesMilp) {
    if (context.proofBranching != "off")
      throw InputError(fmt::format(
          "method {}: --proof-branching {} gives CBC branching priorities; HiGHS takes none "
          "(use --solver cbc, or --proof-branching off)",
          name, context.proofBranching));
    if (const std::string why = highsUnavailable(); !why.empty())
      throw InputError(fmt::format("method {}: {}", name, why));
  }
  if (context.milp.objective == MilpObjective::OnTime && info->kind != MethodKind::Exact &&
      info->kind != MethodKind::Constructive && name != "auto")
    throw InputError(fmt::format(
        "method {}: objective on-time is the full MILP's (--method milp): repair and LNS "
        "search for schedules that meet every deadline",
        name));
  oneOf(context.proofPreprocess, {"auto", "on", "off"}, "proof preprocessing");
  if (!std::isfinite(context.timeLimitSeconds) || context.timeLimitSeconds <= 0)
    throw InputError(fmt::format("method {}: time limit {} is not a positive number of seconds",
                                 name, context.timeLimitSeconds));
  for (const auto& [value, field] : {std::pair{context.trustRegionShare, "trust-region share"},
                                     std::pair{context.trustRegionDelta, "trust-region delta"}})
    if (!(value >= 0.0 && value <= 1.0))
      throw InputError(fmt::format("method {}: {} {} is not in [0, 1]", name, field, value));
  requirePolicyRollouts(context, "method " + name);
  if (context.guidanceSamples < 1)
    throw InputError(fmt::format("method {}: prediction samples {} (at least 1)", name,
                                 context.guidanceSamples));
  if (context.prediction != "rollouts" && context.prediction != "softmax")
    throw InputError(fmt::format("method {}: prediction \"{}\" (rollouts or softmax)", name,
                                 context.prediction));
  MethodResult r;
  switch (info->kind) {
    case MethodKind::Constructive:
      r = runConstructive(name, instance, context);
      break;
    case MethodKind::Exact:
      r = runExact(instance, context);
      break;
    case MethodKind::Search:
      r = runSearch(name, instance, context);
      break;
    case MethodKind::Pipeline:
      r = name == "auto" ? runAuto(instance, context) : runPipeline(name, instance, context);
      break;
  }
  r.method = name;
  return r;
}

}  // namespace headstart

// Inside the methods: the clock of one method run, the helpers every stage shares, and the
// stages themselves, one source file each (start.cpp, repair_stage.cpp, lns_stage.cpp,
// trust_region_stage.cpp, local_branching.cpp, proof.cpp, escalation_stage.cpp); recipes.cpp chains
// them into the registered methods. Not installed.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/scheduling_solver.hpp"

namespace headstart::detail {

using Clock = std::chrono::steady_clock;

// A clock for one method run; every stage's events are put on it, and the improving ones go
// to the context's incumbent callback.
// A first-feasible rule stops the method at the first event, after the user's callback saw it.
struct Stopwatch {
  Clock::time_point t0 = Clock::now();
  std::function<bool(double, double)> callback;
  bool firstFeasible = false;
  mutable double best = kInf;
  mutable bool stopped = false;  ///< the callback (or the first-feasible rule) asked to stop
  mutable StopReason why = StopReason::None;  ///< Callback or FirstFeasible
  std::function<void(const MethodStageEvent&)> onStage;
  /// The context's onBetterSchedule.
  std::function<void(const Schedule&)> onSchedule;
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
      why = StopReason::Callback;
    } else if (firstFeasible) {
      stopped = true;
      why = StopReason::FirstFeasible;
    }
    return !stopped;
  }
};
Stopwatch clockFor(const MethodContext& ctx);

// Just above a makespan: the margin of every cutoff and bound the pipelines derive from a
// schedule, so that the schedule itself stays inside what they allow.
double justAbove(double ms);
// The shipped model of a learned policy that fits the instance: BC+RL's trained at the
// largest size the instance reaches (bcrl500 from 250 tasks, bcrl100 from 50) where it is
// shipped, else the policy's own (10 x 20).
std::string shippedModelFor(const std::string& policy, const Instance& instance);
// How long past its limit a MILP child of the method may run before it is killed: a tenth of
// the budget's grace, the rest left for reading back, writing and the program's exit.
double killAfterBudget(const MethodContext& ctx);
// A learned policy's predicted assignment, made as ctx.prediction says.
AssignmentPrediction predictionOf(const std::string& model, const Instance& instance,
                                  const MethodContext& ctx);
// The model file of a learned policy used by a stage: the context's model when the start is
// that policy, else the shipped one.
std::string stageModel(const MethodContext& ctx, const std::string& policy);
// The gap rule: (makespan - bound) / makespan within the context's relative gap.
bool withinGap(const MethodContext& ctx, double ms, double bound);
// The makespan lower bound proves a schedule optimal when the schedule reaches it (up to
// rounding: the bound and the timing engine add the same travel times and durations).
double boundTarget(double bound);
bool atBound(const Schedule& s, double bound);
// The validator's verdict on the result's schedule.
void judge(const Instance& instance, MethodResult& r);
// A sub-MILP's solution (trust region, local branching) read back as a schedule, when it
// reads back, is feasible and finishes before `than` (kInf: any); else nothing.
std::optional<Schedule> betterSchedule(const Instance& instance, const SchedulingMilp& milp,
                                       const std::vector<double>& solution, double than);
// A stage's schedule becomes the polished start: the stage that found it, its point on the
// trajectory, the incumbent callback; false when the method must stop.
bool adoptStart(Schedule s, const char* stage, const Stopwatch& clock, MethodResult& r);

// The rollouts of a start end before one would run past `until` on the method's clock (the
// next one expected to take as long as the last), or at an interrupt: the budget holds even
// where one rollout takes seconds (a learned policy at 100 x 1000).
std::function<bool(double)> rolloutsUntil(const Stopwatch& clock, double until);

// ---- The stages (each in its own file).

// start.cpp: the start, given, made by a constructive method (timed), or the method's
// default (`fallback`; empty: none).
void startStage(const Instance& instance, const MethodContext& ctx, const std::string& fallback,
                const Stopwatch& clock, MethodResult& r);
MethodResult runConstructive(const std::string& name, const Instance& instance,
                             const MethodContext& ctx);

// repair_stage.cpp: repair of r.rawStart, then other starts (restarts) until one is
// feasible; r.usedStart empty when none was. Restarts run until the budget's end, or
// (keepHalfForProof) until half of what is left. Returns false when the incumbent callback or
// the first-feasible rule stopped the method.
bool repairStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                 MethodResult& r, bool keepHalfForProof);

// --deterministic with no --lns-iterations: the LNS's sub-MILPs at most, from the whole
// budget (the sub-MILP rate measured at 100 tasks, halved, times 100 / tasks).
inline constexpr double kDeterministicSubMilpsPerSecond = 1.0;
long long deterministicLnsIterations(const Instance& instance, double budgetSeconds);

// lns_stage.cpp: LNS from r.usedStart for `seconds` (within the budget), `stall` iterations
// without improvement at most (0: no limit); `bound` is the makespan lower bound.
void lnsStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
              MethodResult& r, double seconds, long long stall, double bound);

// trust_region_stage.cpp: predict-and-search before the proof; a better schedule from it
// becomes r.usedStart.
void trustRegionStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                      MethodResult& r);

// local_branching.cpp: local branching around r.usedStart (hand-off local): the cuts that
// remove the neighbourhoods proven to hold nothing better.
std::vector<MilpSolveOptions::AssignmentRow> localBranchingStage(const Instance& instance,
                                                                 const MethodContext& ctx,
                                                                 const Stopwatch& clock,
                                                                 MethodResult& r);

// proof.cpp: the full MILP with whatever start there is (pipeline: a pipeline's proof, after
// a head start; else `milp`'s); `name` the stage's name in events and bestStage (nullptr:
// "proof" or "milp"). With escalation its engine has EscalationOptions::after seconds.
void proofStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                MethodResult& r, bool pipeline, const char* name = nullptr);

// escalation_stage.cpp: whether the context hands an unfinished full MILP to a second engine,
// and that hand-off (after proofStage; nothing when the proof ended otherwise than by its
// time limit or a failure, or too little of the budget is left).
bool escalates(const MethodContext& ctx);
void escalationStage(const Instance& instance, const MethodContext& ctx, const Stopwatch& clock,
                     MethodResult& r, bool pipeline);

// recipes.cpp: the registered methods' recipes run.
MethodResult runRecipe(const MethodInfo& info, const Instance& instance, const MethodContext& ctx);

}  // namespace headstart::detail

// One seam for every way of producing a schedule: the heuristics, the learned policies, the
// exact MILP, repair, large-neighbourhood search and the pipelines that chain them. Each
// takes the instance and a context (budget, seed, optional start) and returns one typed
// result; one registry lists them, and the CLI's method lists and help, bench and the
// contract test read it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "headstart/core/option_set.hpp"
#include "headstart/core/stop_reason.hpp"
#include "headstart/methods/reports.hpp"
#include "headstart/methods/stages.hpp"
#include "headstart/milp/solve_types.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;
class Policy;

enum class MethodKind {
  Constructive,  ///< builds one schedule by dispatching (edf, cedf, bc, bcrl); takes no start
  Exact,         ///< the full MILP (milp), optionally warm-started
  Search,        ///< repair and LNS over sub-MILPs, from a start
  Pipeline,      ///< a start polished by repair (and LNS), then the full MILP with it
};
std::string toString(MethodKind kind);

/// A periodic report of a running method (MethodContext::onProgress).
struct MethodProgress {
  double seconds = 0.0;     ///< on the method's clock
  std::string stage;        ///< "milp" or "lns"
  double objective = kInf;  ///< the stage's best objective (the makespan; kInf: none yet)
  double bound = -kInf;     ///< the best proven bound (the MILP's; LNS: the makespan lower bound)
  double work = 0;          ///< branch-and-bound nodes (milp) or sub-MILPs (lns) so far
};

/// A stage of a running method began or ended (MethodContext::onStage): its name ("start",
/// "repair", "restart", "lns", "trust-region", "local-branching", "proof", "milp", "escalation")
/// and a line for a person.
struct MethodStageEvent {
  double seconds = 0.0;  ///< on the method's clock
  std::string stage;
  std::string text;
};

/// The defaults of `solve` everywhere (the CLI, Python): the method and the budget.
inline constexpr const char* kDefaultMethod = "auto";
inline constexpr double kDefaultTimeLimitSeconds = 60.0;

struct MethodContext {
  /// The whole budget, seconds: the start's method, repair, LNS and the proof all count.
  double timeLimitSeconds = kDefaultTimeLimitSeconds;
  /// Seed of the LNS (the solver's seed is milp.solverOptions.seed).
  std::uint64_t seed = 1;
  /// The start of methods that take one: a schedule given here, else one made by
  /// `startMethod` (a constructive method; its time counts), else the method's default
  /// (cedf for search and pipelines, none for milp).
  std::optional<Schedule> start;
  std::string startMethod;
  std::string startName;  ///< what the given start came from (a file), for records
  WarmStartMode startMode = WarmStartMode::Full;
  /// Model file of a learned method, as the method or as the start's method (empty: the
  /// shipped model).
  std::string model;
  /// Solver, formulation, objective, threads, log level of every MILP solve; their time
  /// limits are set from the budget.
  MilpSolveOptions milp;
  /// The stages' own options (headstart/methods/stages.hpp), each described once in its
  /// OptionSet: methodOptions() nests them all.
  RolloutOptions rollouts;
  RepairStageOptions repair;
  LnsStageOptions lns;
  PredictionOptions prediction;
  TrustRegionOptions trustRegion;
  LocalBranchingOptions localBranching;
  ProofOptions proof;
  EscalationOptions escalation;
  /// Called on each new best schedule from any stage (a constructive method's feasible
  /// schedule, repair's, each LNS improvement, each MILP incumbent), with the seconds on the
  /// method's clock and the makespan (the MILP's objective in its stage); strictly improving.
  /// Return false to stop the method at its next safe point: the result then holds the best
  /// schedule so far, with stop reason "callback". Called in the calling thread, also when
  /// the MILP runs in an isolated process (its events come back through a pipe).
  std::function<bool(double seconds, double objective)> onIncumbent;
  /// Called with each better schedule a stage hands on (the start or repair's schedule, each
  /// LNS improvement, local branching's and the trust region's), in the calling thread; not
  /// with the MILP's incumbents (read back at its end). It may be infeasible (a start before
  /// repair): the receiver judges. The CLI writes the feasible ones to --out as they come, so
  /// that a process killed outright (SIGKILL, a dead MPI job) leaves its best schedule.
  std::function<void(const Schedule&)> onBetterSchedule;
  /// Called about every progressSeconds while a MILP or LNS stage runs (in the calling
  /// thread, also for an isolated MILP), for a line a user can watch.
  std::function<void(const MethodProgress&)> onProgress;
  double progressSeconds = 5.0;
  /// Called as each stage begins and ends (in the calling thread), so that a summary shows
  /// when its stage ends and an incumbent can be told by its stage.
  std::function<void(const MethodStageEvent&)> onStage;
  /// Stopping rules beside the time limit (and milp.solverOptions.nodeLimit, the full MILP's
  /// node limit): stop as soon as the best schedule is within this relative gap of a proven
  /// bound ((makespan - bound) / makespan; the makespan lower bound before the proof, the
  /// MILP's bound in it; 0: none), stop reason "gap"; stop at the first feasible schedule of
  /// any stage, stop reason "first-feasible".
  double relativeGap = 0.0;
  bool firstFeasible = false;
};

/// `auto` proves (lns+milp from cEDF's best of 1024) at most this many sequencing columns
/// (agents x tasks^2; 10 x 20 is 4,000, where the full MILP proves; 20 x 100 is 200,000,
/// where it finds nothing in a minute), and searches (lns for the whole budget) above.
inline constexpr double kAutoProofColumns = 20000.0;
/// Above it, `auto` starts from the learned policy (bcrl, its model for the size) with at
/// least this budget, from cEDF with less.
inline constexpr double kAutoLearnedStartSeconds = 10.0;
/// `auto` starts from CP-SAT's whole model where, after the windows prune it, it has at most
/// this many variables (docs/search.md, "auto"): every 10 x 20 site (300-500), tight 20 x 100
/// sites (about 10,000, solved in 5-27 s), not default 20 x 100 ones (about 40,000: no
/// schedule in 30 s) nor tight 50 x 500 ones (740,000: still in presolve at 60 s).
inline constexpr double kAutoCpSatVariables = 20000.0;
/// ... and proves cold, with no start, a MILP the windows prune to at most this many columns
/// (tight 10 x 20 sites: 153-224 columns, cold HiGHS in 0.016-0.039 s).
inline constexpr double kAutoColdMilpColumns = 235.0;

/// What `auto` runs on an instance (docs/search.md, "auto"): the method, its start and
/// rollouts, the model of a learned start, and why.
struct AutoPlan {
  std::string method;       ///< "lns+milp" or "lns"
  std::string startMethod;  ///< empty: the context's own start
  /// The start it ran from (set by the method once run): a method, a file, "given".
  std::string start;
  std::string model;  ///< a learned start's model file
  int policyRollouts = 1;
  double sequencingColumns = 0.0;
  /// The engine of its full MILP (the proof): the context's solver (docs/milp.md has the
  /// measurements behind keeping CBC).
  std::string solver;
  /// The engine of repair's sub-problems ("" : the context's).
  std::string repairEngine;
  /// CP-SAT's pruned model of the instance, variables (cap + 1 past kAutoCpSatVariables);
  /// 0 where CP-SAT is not installed.
  double cpsatVariables = 0.0;
  std::string reason;
};
struct MethodResult {
  std::string method;
  /// optimal (proven), feasible (a feasible schedule, not proven optimal), infeasible
  /// (proven), no-solution (no feasible schedule; `schedule` may still hold an infeasible
  /// one, e.g. a heuristic's), interrupted, error. With the on-time objective a best-effort
  /// schedule that misses deadlines comes with infeasible (proven: it is the most on time)
  /// or no-solution (not proven), the MILP's own status in `milp`.
  SolveStatus status = SolveStatus::Error;
  /// What ended the method (headstart/core/stop_reason.hpp).
  StopReason stopReason = StopReason::None;
  std::optional<Schedule> schedule;
  bool feasible = false;  ///< the validator's verdict on `schedule`
  double makespan = 0.0;  ///< of `schedule`, as the validator measures it
  double seconds = 0.0;   ///< the whole method
  /// Every improving incumbent on the method's clock (seconds since it began, makespan; the
  /// proof's bound where known), the start's own stages included.
  std::vector<IncumbentEvent> trajectory;
  double startSeconds = 0.0;      ///< making the start (its method)
  double headStartSeconds = 0.0;  ///< repair and LNS before the proof
  /// The start as given or made, and as handed on (after repair and LNS); empty without one.
  std::optional<Schedule> rawStart, usedStart;
  std::string startSource;  ///< its name: a method, a file, "given"
  /// A lower bound on the makespan proven with the start (the start "cpsat" at the optimum of
  /// CP-SAT's rounded model: its bound lowered by what rounding adds); -inf: none.
  double startBound = -kInf;
  /// Where no feasible schedule was found: the least-late complete one repair reached (of
  /// its start and its restarts), written with status no-solution (docs/errors.md).
  std::optional<Schedule> leastLate;
  /// When the schedule or the start came from the best of several rollouts
  /// (MethodContext::rollouts.count > 1): which policy, how many, which won; else empty.
  std::optional<RolloutReport> rollouts;
  /// The full MILP's result (Exact and Pipeline methods), on the method's clock.
  std::optional<MilpScheduleResult> milp;
  /// What each stage before the full MILP did, and how the start was handed on (the
  /// `head_start` member of schedule files, methods/report_json.hpp).
  HeadStartReport headStart;
  /// The full MILP handed to a second engine (MethodContext::escalation); else empty.
  std::optional<EscalationReport> escalation;
  std::string message;  ///< a note or why it failed
  /// The stage whose schedule `schedule` is: the constructive method's name, "start" (a
  /// start feasible as given), "repair", "lns", "trust-region", "local-branching", "proof"
  /// (a pipeline's MILP), "milp" or "escalation" (the second engine's); empty without one.
  std::string bestStage;
  /// `auto`: the plan it chose and why; else empty.
  std::optional<AutoPlan> plan;
  /// What in this run the clock decided, so that it may not repeat on another machine or
  /// under load ("lns: stopped by the clock after 412 sub-MILPs"); empty: nothing did (the
  /// schedule file's `repeatable`, methods/outcome.hpp).
  std::vector<std::string> clockDecided;
};

/// The grace a budget allows past its time limit, seconds: 1 s + 2% of the limit. Every
/// method, and every command with --time-limit, ends within limit + grace (docs/limits.md).
double budgetGraceSeconds(double timeLimitSeconds);

struct MethodInfo {
  std::string name;
  MethodKind kind;
  std::string description;
  bool takesStart;
  bool user = false;  ///< a user's registered policy (registerPolicy)
  /// The recipe: the stages it runs, in order (a constructive method: none, its policy is
  /// the schedule; auto: the stages of the plan it chooses, none here).
  std::vector<StageKind> stages;
};

/// Every registered method: the built-in ones in a fixed order, then the users' policies in
/// the order they were registered.
std::vector<MethodInfo> methodRegistry();
/// The method of that name, or nothing.
std::optional<MethodInfo> findMethod(const std::string& name);
/// The names, optionally only those of one kind.
std::vector<std::string> methodNames();
std::vector<std::string> methodNames(MethodKind kind);
/// "name: description" lines, for help texts.
std::string methodHelp();

/// A user's policy (C++, or Python through the bindings) registered under its name() as a
/// constructive method: from then on it is used wherever a built-in policy's name is, as the
/// method, as the start of the search methods and pipelines, in bench (NAME, NAME+lns,
/// NAME+repair) and in evaluation. The name must be 1-64 letters, digits, '_' or '-' and not
/// a built-in method's; registering a name again replaces its policy. The schedules it
/// returns are checked (one entry per task, an able agent or -1 for a task left out, finite
/// times with finish >= start); one that fails is an InputError naming the policy and the
/// task. Registration is not meant to run concurrently with methods in other threads.
void registerPolicy(std::shared_ptr<const Policy> policy, const std::string& description = "");
/// Removes a registered user policy; false when none has that name.
bool unregisterPolicy(const std::string& name);
/// The policy of a constructive method: a registered user policy, else a built-in one
/// (makePolicy, with `modelPath` for a learned one). Throws InputError for an unknown name.
std::unique_ptr<Policy> constructivePolicy(const std::string& name,
                                           const std::string& modelPath = "");

/// Every option of a method run, each bound to its field of MethodContext: the context's own
/// (budget, seeds, stopping rules, solver settings) and every stage's (nested). The command
/// line (`solve`), Python's `solve` keywords, JSON records and docs/options.md are built
/// from it; the defaults are MethodContext's own.
const OptionSet<MethodContext>& methodOptions();

/// Whether MethodContext::rollouts applies to a constructive method (bc, bcrl, cedf).
bool rollsOut(const std::string& method);
/// Throws InputError (naming `where`) for policy rollouts outside 1 to 10000 or a policy or
/// heuristic temperature that is not a positive number.
void requirePolicyRollouts(const MethodContext& context, const std::string& where);
/// A constructive method's schedule as runMethod makes it: its policy's, or for a learned
/// policy or cedf with context.rollouts.count > 1 the best of that many rollouts (`record`,
/// when given, gets MethodResult::rollouts' report; untouched for a greedy schedule).
/// `stop` (if set) is asked before each sampled rollout with the seconds the last one took:
/// true ends the sampling there (the budget), the report saying how many were made.
/// `giveUp` (if set) is asked inside a learned policy's rollouts with the seconds the one
/// under way would still take: true gives it up (GnnPolicy::bestRollout; RolloutAbandoned
/// where the greedy one is).
Schedule constructiveSchedule(const std::string& name, const Instance& instance,
                              const MethodContext& context,
                              std::optional<RolloutReport>* record = nullptr,
                              const std::function<bool(double)>& stop = {},
                              const std::function<bool(double)>& giveUp = {});

AutoPlan autoPlan(const Instance& instance, const MethodContext& context);

/// The context's start from a name or a file, as the CLI's --warm-start and Python's
/// warm_start take it: a constructive method's name (ctx.startMethod), else a schedule file
/// of this instance (ctx.start, ctx.startName). InputError naming `label` otherwise.
void setStart(MethodContext& ctx, const std::string& nameOrFile, const Instance& instance,
              const std::string& label);

/// Runs a registered method. Throws InputError for an unknown name, for a start given to a
/// method that takes none, or for a start method that is not constructive.
MethodResult runMethod(const std::string& name, const Instance& instance,
                       const MethodContext& context = {});

}  // namespace headstart

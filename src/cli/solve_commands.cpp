// solve, validate, export-milp: schedules, their checks, and the model for other solvers.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "options.hpp"

namespace headstart::cli {

namespace {

// "  12.00 s  milp: incumbent 201.345, bound 190.112, gap 5.58%, 1532 nodes"
std::string progressLine(const MethodProgress& p) {
  const bool inc = std::isfinite(p.objective), bnd = std::isfinite(p.bound);
  std::string gap = "-";
  if (inc && bnd && p.objective != 0)
    gap = fmt::format("{:.2f}%",
                      100.0 * std::max(0.0, p.objective - p.bound) / std::abs(p.objective));
  // The MILP's phase: before its first node it is in the root (LP, cuts, heuristics), where
  // CBC reports nothing; then the tree.
  const std::string phase = p.stage == "lns" ? std::string()
                            : p.work > 0     ? std::string("tree, ")
                                             : std::string("root LP and cuts, ");
  return fmt::format("{:8.2f} s  {}: {}incumbent {}, bound {}, gap {}, {:.0f} {}", p.seconds,
                     p.stage, phase, inc ? fmt::format("{:.3f}", p.objective) : std::string("none"),
                     bnd ? fmt::format("{:.3f}", p.bound) : std::string("none"), gap, p.work,
                     p.stage == "lns" ? "sub-MILPs" : "nodes");
}

// Seconds since this process started (the kernel's start time of the process: loading the
// program's libraries, libtorch's 0.7 s among them, counts), or 0 where unknown.
double processAgeSeconds() {
  std::FILE* f = std::fopen("/proc/self/stat", "r");
  if (!f) return 0.0;
  char buf[4096];
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = '\0';
  // Field 22 (starttime, clock ticks since boot) counts from after the ')' of the name.
  const char* p = std::strrchr(buf, ')');
  if (!p) return 0.0;
  unsigned long long start = 0;
  int field = 2;
  for (const char* q = p + 1; *q && field < 22; ++q)
    if (*q == ' ' && ++field == 22) start = std::strtoull(q + 1, nullptr, 10);
  std::FILE* u = std::fopen("/proc/uptime", "r");
  if (!u) return 0.0;
  double uptime = 0.0;
  const int got = std::fscanf(u, "%lf", &uptime);
  std::fclose(u);
  const long ticks = ::sysconf(_SC_CLK_TCK);
  if (got != 1 || ticks <= 0 || start == 0) return 0.0;
  const double age = uptime - static_cast<double>(start) / static_cast<double>(ticks);
  return age > 0.0 && age < 3600.0 ? age : 0.0;
}

}  // namespace

namespace {

// The tasks a schedule does not do in time, with what is wrong, on the terminal.
void printLateTasks(std::ostream& out, const Instance& instance, const Schedule& schedule) {
  const ValidationReport v = validateSchedule(instance, schedule);
  if (v.feasible) return;
  int shown = 0;
  out << fmt::format("{} of {} tasks on time; the others:\n", v.numFeasible, instance.numTasks());
  for (int k = 0; k < instance.numTasks(); ++k) {
    const auto& t = v.tasks[k];
    if (t.feasible) continue;
    if (++shown > 20) {
      out << fmt::format("  ... and {} more (validate --json lists them all)\n",
                         instance.numTasks() - v.numFeasible - 20);
      break;
    }
    out << fmt::format("  {}: {}\n", instance.task(k).id, t.reasons.front());
  }
}

}  // namespace

Command addSolve(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "solve",
      "schedule an instance: exact MILP (warm-startable), a heuristic or a learned policy");
  struct Opts {
    std::string instance, out, method = kDefaultMethod, warmStart, warmStartMode = "full", model;
    std::string formulation = "strong", objective = "makespan", headStart, handOff = "start",
                proofPreprocess = "auto", proofBounds = "on", proofBranching = "off";
    double headStartSeconds = 1.0, repairSeconds = 30.0, gap = 0.0, progressSeconds = 5.0;
    double trustRegionShare = MethodContext{}.trustRegionShare,
           trustRegionDelta = MethodContext{}.trustRegionDelta,
           trustRegionSeconds = MethodContext{}.trustRegionSeconds;
    int guidanceSamples = MethodContext{}.guidanceSamples;
    std::string prediction = MethodContext{}.prediction;
    int policyRollouts = MethodContext{}.policyRollouts;
    double policyTemperature = MethodContext{}.policyTemperature,
           heuristicTemperature = MethodContext{}.heuristicTemperature;
    bool firstFeasible = false;
    std::string lnsGuidance, trustRegion;
    std::uint64_t lnsSeed = 1;
    MilpSolveOptions milp;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("--method", o->method, "how to schedule:" + methodHelp())
      ->check(CLI::IsMember(methodNames()))
      ->capture_default_str();
  cmd->add_option("--warm-start", o->warmStart,
                  "the start of the methods that take one: a constructive method (" +
                      fmt::format("{}", fmt::join(methodNames(MethodKind::Constructive), ", ")) +
                      ") or a schedule file (search and pipelines default to cedf)");
  cmd->add_option("--head-start", o->headStart,
                  "milp: polish the warm start before the proof, the same as --method "
                  "repair+milp or lns+milp; the time counts against --time-limit")
      ->check(CLI::IsMember({"repair", "lns"}));
  cmd->add_option("--hand-off", o->handOff,
                  "repair+milp, lns+milp: hand the polished start to the proof as a MIP start, "
                  "as an objective cutoff just above its makespan, both, or local (local branching "
                  "around it first: neighbourhoods proven to hold nothing better are cut off)")
      ->check(CLI::IsMember({"start", "cutoff", "both", "local"}))
      ->capture_default_str();
  cmd->add_option("--proof-preprocess", o->proofPreprocess,
                  "CBC's preprocessing in the full MILP: on, off, or auto (off in the "
                  "pipelines' proof, CBC's default in milp)")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  cmd->add_option("--proof-bounds", o->proofBounds,
                  "repair+milp, lns+milp: prove on the model tightened by the bounds the "
                  "polished start implies (every latest finish at most its makespan), or not")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--proof-branching", o->proofBranching,
                  "repair+milp, lns+milp: CBC's branching priorities in the proof: off (CBC's "
                  "own), start (the polished start's assignment first) or a learned policy's "
                  "predicted assignment (bc, bcrl), most certain first")
      ->check(CLI::IsMember({"off", "start", "bc", "bcrl"}))
      ->capture_default_str();
  cmd->add_option("--head-start-time", o->headStartSeconds,
                  "lns+milp: seconds of LNS before the proof")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--repair-time", o->repairSeconds, "repair's time limit, seconds")
      ->check(CLI::Range(0.01, 1e6))
      ->capture_default_str();
  cmd->add_option("--lns-seed", o->lnsSeed, "seed of the large-neighbourhood search")
      ->capture_default_str();
  cmd->add_option("--model", o->model,
                  "model file for bc/bcrl (default: the shipped model, see docs/learning.md)");
  cmd->add_option("--warm-start-mode", o->warmStartMode,
                  "full (all values) or assignment (only who does what; the solver completes it)")
      ->check(CLI::IsMember({"full", "assignment"}))
      ->capture_default_str();
  addRegistered(cmd, "solver", o->milp.solver);
  addRegistered(cmd, "formulation", o->formulation);
  addRegistered(cmd, "objective", o->objective);
  addRegistered(cmd, "time-limit", o->milp.solverOptions.timeLimitSeconds,
                "the whole method's budget");
  addRegistered(cmd, "gap", o->gap, "stop reason \"gap\"");
  addRegistered(cmd, "node-limit", o->milp.solverOptions.nodeLimit, "stop reason \"node-limit\"");
  cmd->add_option("--trust-region", o->trustRegion,
                  "repair+milp, lns+milp: predict-and-search before the proof, a MILP where the "
                  "tasks a learned policy (bc or bcrl) is surest of keep its agent (all but a "
                  "few); its schedule becomes the proof's start, the proof stays exact")
      ->check(CLI::IsMember({"bc", "bcrl"}));
  cmd->add_option("--trust-region-share", o->trustRegionShare,
                  "--trust-region: the share of the tasks, those the policy is surest of, that "
                  "keep its predicted agent")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--trust-region-delta", o->trustRegionDelta,
                  "--trust-region: how many of those may change agent after all, as a share of "
                  "them (rounded up)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--trust-region-time", o->trustRegionSeconds,
                  "--trust-region: seconds for its MILP at most")
      ->check(CLI::Range(0.01, 1e6))
      ->capture_default_str();
  cmd->add_option("--prediction-samples", o->guidanceSamples,
                  "rollouts of the learned policy's predicted assignment (for --lns-guidance, "
                  "--trust-region and --proof-branching bc|bcrl; their time counts)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--prediction", o->prediction,
                  "how that predicted assignment is made: rollouts (the shares of "
                  "--prediction-samples sampled rollouts) or softmax (the network's softmax over "
                  "each task's agents in the greedy rollout: one rollout, no sampling)")
      ->check(CLI::IsMember({"rollouts", "softmax"}))
      ->capture_default_str();
  addRegistered(cmd, "policy-rollouts", o->policyRollouts,
                "as --method or --warm-start (bc, bcrl, cedf), seeded by --lns-seed");
  addRegistered(cmd, "policy-temperature", o->policyTemperature);
  addRegistered(cmd, "heuristic-temperature", o->heuristicTemperature);
  cmd->add_option("--lns-guidance", o->lnsGuidance,
                  "guide LNS by a learned policy's predicted assignment (bc or bcrl): an extra "
                  "neighbourhood frees the tasks it doubts or the incumbent contradicts")
      ->check(CLI::IsMember({"bc", "bcrl"}));
  addRegistered(cmd, "progress-every", o->progressSeconds,
                "time, incumbent, bound, gap, nodes; --quiet silences it and the new-incumbent "
                "lines");
  cmd->add_flag("--first-feasible", o->firstFeasible,
                "stop at the first feasible schedule of any stage; stop reason \"first-feasible\"");
  addRegistered(cmd, "solver-seed", o->milp.solverOptions.seed, "", "seed");
  addRegistered(cmd, "threads", o->milp.solverOptions.threads);
  cmd->add_flag("!--nondeterministic", o->milp.solverOptions.deterministic,
                "with threads > 1, let CBC run non-deterministically (faster, not repeatable)");
  cmd->add_option("--solver-log", o->milp.solverOptions.logLevel,
                  "0 quiet, 1 the solver's log on stderr")
      ->check(CLI::Range(0, 1))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "schedule file to write")->required();
  return [o, cmd] {
    installInterruptHandlers();
    requireOutputNotInput(o->out, {o->instance, o->warmStart, o->model});
    const Instance instance = readPlannedInstance(o->instance);
    if (!o->model.empty() && !isLearnedPolicy(o->method) && !isLearnedPolicy(o->warmStart))
      throw InputError("--model: only for --method or --warm-start bc|bcrl");
    o->milp.formulation = *formulationFromString(o->formulation);
    o->milp.objective = *objectiveFromString(o->objective);
    if (!o->headStart.empty() && o->method != "milp")
      throw InputError("--head-start: only for --method milp (repair and lns are methods)");
    if (!o->headStart.empty() && o->warmStart.empty())
      throw InputError("--head-start: needs --warm-start (the schedule to polish)");
    // `--method milp --head-start X` is the pipeline X+milp.
    const std::string method = o->headStart.empty() ? o->method : o->headStart + "+milp";
    const MethodInfo info = *findMethod(method);
    if (info.kind == MethodKind::Constructive && o->milp.objective != MilpObjective::Makespan)
      throw InputError("--objective " + o->objective + ": --method " + method +
                       " dispatches by deadlines and optimises no objective; the objective is "
                       "the MILP's (--method milp or auto)");
    MethodContext ctx;
    ctx.timeLimitSeconds = o->milp.solverOptions.timeLimitSeconds;
    ctx.seed = o->lnsSeed;
    ctx.model = o->model;
    ctx.milp = o->milp;
    ctx.repairSeconds = o->repairSeconds;
    ctx.headStartSeconds = o->headStartSeconds;
    ctx.handOff = o->handOff;
    ctx.proofPreprocess = o->proofPreprocess;
    ctx.proofBounds = o->proofBounds;
    ctx.proofBranching = o->proofBranching;
    ctx.relativeGap = o->gap;
    ctx.firstFeasible = o->firstFeasible;
    ctx.lnsGuidance = o->lnsGuidance;
    ctx.guidanceSamples = o->guidanceSamples;
    ctx.prediction = o->prediction;
    if (o->prediction == "softmax" && cmd->count("--prediction-samples") > 0)
      throw InputError("--prediction-samples: not with --prediction softmax (it samples nothing)");
    ctx.policyRollouts = o->policyRollouts;
    ctx.policyTemperature = o->policyTemperature;
    ctx.heuristicTemperature = o->heuristicTemperature;
    if ((cmd->count("--policy-rollouts") > 0 || cmd->count("--policy-temperature") > 0 ||
         cmd->count("--heuristic-temperature") > 0) &&
        !rollsOut(o->method) && !rollsOut(o->warmStart))
      throw InputError(
          "--policy-rollouts, --policy-temperature, --heuristic-temperature: only for --method "
          "or --warm-start bc|bcrl|cedf");
    ctx.trustRegion = o->trustRegion;
    for (const char* opt : {"--trust-region-share", "--trust-region-delta", "--trust-region-time"})
      if (cmd->count(opt) > 0 && o->trustRegion.empty())
        throw InputError(std::string(opt) + ": only with --trust-region");
    ctx.trustRegionShare = o->trustRegionShare;
    ctx.trustRegionDelta = o->trustRegionDelta;
    ctx.trustRegionSeconds = o->trustRegionSeconds;
    if (!o->trustRegion.empty() && findMethod(method)->kind != MethodKind::Pipeline)
      throw InputError(
          "--trust-region: only for the pipelines (repair+milp, lns+milp, or milp "
          "with --head-start), not --method " +
          method);
    ctx.startMode = *warmStartModeFromString(o->warmStartMode);
    if (!o->warmStart.empty()) {
      if (!info.takesStart)
        throw InputError("--warm-start: only " +
                         fmt::format("{}", fmt::join(methodNames(MethodKind::Exact), ", ")) +
                         ", the search methods and the pipelines take a start");
      const auto startMethod = findMethod(o->warmStart);
      if (startMethod && startMethod->kind == MethodKind::Constructive) {
        ctx.startMethod = o->warmStart;
      } else if (std::filesystem::exists(o->warmStart)) {
        ctx.start = readSchedule(o->warmStart, instance).schedule;
        ctx.startName = o->warmStart;
      } else {
        throw InputError("--warm-start: \"" + o->warmStart + "\" is neither a method (" +
                         fmt::format("{}", fmt::join(methodNames(MethodKind::Constructive), ", ")) +
                         ") nor a schedule file");
      }
    }
    if (info.kind != MethodKind::Constructive && o->progressSeconds > 0) {
      ctx.progressSeconds = o->progressSeconds;
      ctx.onProgress = [](const MethodProgress& p) { spdlog::info("{}", progressLine(p)); };
    }
    // Stage lines as the stages begin and end; an incumbent line names the stage it came from.
    auto stage = std::make_shared<std::string>(info.kind == MethodKind::Exact ? "milp" : "start");
    if (info.kind != MethodKind::Constructive)
      ctx.onStage = [stage](const MethodStageEvent& e) {
        *stage = e.stage;
        spdlog::info("{:8.2f} s  {}: {}", e.seconds, e.stage, e.text);
      };
    if (info.kind != MethodKind::Constructive)
      ctx.onIncumbent = [stage](double seconds, double objective) {
        spdlog::info("{:8.2f} s  {}: new incumbent {:.3f}", seconds, *stage, objective);
        return true;
      };
    // The plan first (it loads a learned start's model); then what is left of the budget.
    if (method == "auto") {
      MethodContext left = ctx;  // the plan as the method will see its budget
      left.timeLimitSeconds = std::max(0.05, ctx.timeLimitSeconds - processAgeSeconds());
      const AutoPlan plan = autoPlan(instance, left);
      spdlog::info(
          "auto: {}{}{}: {}", plan.method,
          plan.startMethod.empty()
              ? std::string()
              : " from " + plan.startMethod +
                    (plan.policyRollouts > 1 ? fmt::format(" best of {}", plan.policyRollouts)
                                             : std::string()),
          plan.model.empty() ? std::string()
                             : " (" + std::filesystem::path(plan.model).filename().string() + ")",
          plan.reason);
    }
    // One budget for the whole command: what the program's start, reading the input and
    // choosing the plan took is already spent (docs/limits.md).
    const double spent = processAgeSeconds();
    ctx.timeLimitSeconds = std::max(0.05, ctx.timeLimitSeconds - spent);
    const MethodResult r = runMethod(method, instance, ctx);
    std::ostream& out = resultStream(o->out);
    // The stopping rules the run had, recorded beside the stop reason.
    const nlohmann::json stopping = {
        {"time_limit", o->milp.solverOptions.timeLimitSeconds},
        {"grace", budgetGraceSeconds(o->milp.solverOptions.timeLimitSeconds)},
        {"spent_before_method", spent},
        {"gap", ctx.relativeGap},
        {"node_limit", o->milp.solverOptions.nodeLimit},
        {"first_feasible", ctx.firstFeasible}};
    // What every non-constructive schedule file records beside its method's own fields: the
    // stage that found the schedule, auto's plan, and the time of each stage.
    const auto recorded = [&](nlohmann::json extra) {
      extra["best_stage"] = r.bestStage;
      if (!r.plan.is_null()) extra["plan"] = r.plan;
      nlohmann::json stages = {{"start", r.startSeconds}, {"head_start", r.headStartSeconds}};
      if (r.milp) stages["proof_build"] = r.milp->buildSeconds;
      if (r.milp) stages["proof"] = r.milp->solve.seconds - r.startSeconds - r.headStartSeconds;
      stages["total"] = r.seconds;
      extra["stage_seconds"] = stages;
      return extra;
    };
    if (info.kind == MethodKind::Constructive) {
      nlohmann::json extra = {{"method_seconds", r.seconds}};
      if (!r.rollouts.is_null()) extra["rollouts"] = r.rollouts;
      writeSchedule(o->out, instance, *r.schedule, method, extra);
      const ValidationReport v = validateSchedule(instance, *r.schedule);
      out << fmt::format(
          "{}: makespan {:.2f} s, {} of {} tasks feasible, score {:.3f} (raw {:.3f})\nwrote {}\n",
          method, v.makespan, v.numFeasible, instance.numTasks(),
          qualityScore(instance, v).normalized, qualityScore(instance, v).raw, o->out);
      printLateTasks(out, instance, *r.schedule);
      return 0;
    }
    if (info.kind == MethodKind::Search) {
      if (!r.schedule || !r.feasible) {
        out << method << ": no feasible schedule: " << r.message << "\n";
        return r.status == SolveStatus::Interrupted ? 130 : 1;
      }
      writeSchedule(o->out, instance, *r.schedule, method,
                    recorded({{"method_seconds", r.seconds},
                              {"status", toString(r.status)},
                              {"stop_reason", r.stopReason},
                              {"stopping", stopping},
                              {"head_start", r.headStart}}));
      out << fmt::format("{}: makespan {:.2f} s, {} ({}, found by {}), wrote {}\n", method,
                         r.makespan, r.status == SolveStatus::Optimal ? "optimal" : "feasible",
                         r.stopReason, r.bestStage, o->out);
      return r.status == SolveStatus::Interrupted ? 130 : 0;
    }
    // The exact MILP, alone or after its head start.
    if (!r.milp) {
      // A pipeline needs no MILP when its repair proved the instance infeasible, or when its
      // polished start reached the makespan lower bound (then it is optimal).
      if (!r.schedule || !r.feasible) {
        out << method << ": no feasible schedule: " << r.message << "\n";
        return r.status == SolveStatus::Interrupted ? 130 : 1;
      }
      writeSchedule(o->out, instance, *r.schedule, method,
                    recorded({{"method_seconds", r.seconds},
                              {"status", toString(r.status)},
                              {"stop_reason", r.stopReason},
                              {"stopping", stopping},
                              {"head_start", r.headStart}}));
      if (method == "auto" && r.plan.value("method", "") == "lns")
        out << fmt::format("{}: makespan {:.2f} s, {} ({}, found by {}), wrote {}\n", method,
                           r.makespan, r.status == SolveStatus::Optimal ? "optimal" : "feasible",
                           r.stopReason, r.bestStage, o->out);
      else if (r.stopReason == "bound")
        out << fmt::format(
            "{}: optimal after {:.2f} s: makespan {:.2f} s reaches the lower bound (no MILP "
            "needed), wrote {}\n",
            method, r.seconds, r.makespan, o->out);
      else
        out << fmt::format(
            "{}: {} after {:.2f} s, stopped before the MILP ({}): makespan "
            "{:.2f} s, wrote {}\n",
            method, toString(r.status), r.seconds, r.stopReason, r.makespan, o->out);
      return r.status == SolveStatus::Interrupted ? 130 : 0;
    }
    const MilpScheduleResult& m = *r.milp;
    if (m.startGiven && !m.startNote.empty()) spdlog::warn("{}", m.startNote);
    if (m.solve.startGiven) spdlog::info("warm start: {}", m.solve.startNote);
    out << fmt::format(
        "milp ({}, {} formulation): {} ({}) after {:.2f} s, objective {}, bound {}, gap {}, {} "
        "nodes\n",
        r.plan.is_object() ? r.plan.value("solver", o->milp.solver) : o->milp.solver,
        o->formulation, toString(m.solve.status), r.stopReason, r.seconds,
        formatNumber(m.solve.objective), formatNumber(m.solve.bound),
        std::isfinite(m.solve.gap) ? fmt::format("{:.2f}%", 100 * m.solve.gap) : "-",
        m.solve.nodes);
    const bool interrupted = r.status == SolveStatus::Interrupted;
    if (!r.schedule) {
      const std::string why = m.readBackProblem.empty() ? m.solve.message : m.readBackProblem;
      out << "no schedule" << (why.empty() ? "" : ": " + why) << "\n";
      if (r.status == SolveStatus::Infeasible && o->milp.objective != MilpObjective::OnTime)
        out << "no schedule meets every deadline: --objective on-time schedules as many tasks "
               "on time as possible and names the late ones\n";
      // Infeasible instances are an answer (1); a time limit without incumbent too; a solver
      // error is 3; an interrupted run 130, as shells report SIGINT.
      if (interrupted) return 130;
      return r.status == SolveStatus::Error ? 3 : 1;
    }
    // An interrupted solve still keeps its best schedule, marked as such.
    nlohmann::json extra = recorded({{"solve", solveStatsToJson(m, o->milp)},
                                     {"status", toString(r.status)},
                                     {"stop_reason", r.stopReason},
                                     {"stopping", stopping},
                                     {"method_seconds", r.seconds}});
    if (!r.headStart.is_null()) extra["head_start"] = r.headStart;
    // milp with a learned start (the pipelines record it in head_start).
    if (!r.rollouts.is_null() && r.headStart.is_null()) extra["start_rollouts"] = r.rollouts;
    if (r.stopReason == "proof-failed")
      out << "the proof failed (" << m.solve.message
          << "): the head start's schedule is the answer\n";
    else if (method != "milp" && !m.schedule)
      out << "the proof found no incumbent of its own: the polished start is the answer\n";
    writeSchedule(o->out, instance, *r.schedule, method == "milp" ? "milp" : method, extra);
    out << fmt::format("makespan {:.2f} s, {}, wrote {}\n", r.makespan,
                       r.feasible ? "feasible" : "INFEASIBLE (validator)", o->out);
    printLateTasks(out, instance, *r.schedule);
    return interrupted ? 130 : 0;
  };
}

Command addValidate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validate", "check a schedule against its instance (exit 0 feasible, 1 not, 2 bad input)");
  struct Opts {
    std::string instance, schedule;
    bool json = false, ignoreFingerprint = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("SCHEDULE", o->schedule, "schedule file")->required();
  cmd->add_flag("--json", o->json, "print the report as JSON");
  cmd->add_flag("--ignore-fingerprint", o->ignoreFingerprint,
                "check a schedule whose instance fingerprint differs (a file written by an "
                "older headstart) against this instance anyway, with a warning");
  return [o] {
    const Instance instance = readPlannedInstance(o->instance);
    const ScheduleFile file = readSchedule(o->schedule, instance, o->ignoreFingerprint);
    const nlohmann::json report = validationToJson(instance, file.schedule);
    if (o->json) {
      std::cout << report.dump(2) << "\n";
    } else {
      std::cout << fmt::format(
          "{}: {} of {} tasks feasible, makespan {:.3f} s, score {:.4f} (raw {:.4f} of {})\n",
          report["feasible"].get<bool>() ? "feasible" : "INFEASIBLE",
          report["feasible_tasks"].get<int>(), instance.numTasks(),
          report["makespan"].get<double>(), report["score"]["normalized"].get<double>(),
          report["score"]["raw"].get<double>(), instance.numTasks() + 1);
      for (const auto& v : report["violations"])
        for (const auto& reason : v["reasons"])
          std::cout << fmt::format("  {}: {}\n", v["task"].get<std::string>(),
                                   reason.get<std::string>());
    }
    return report["feasible"].get<bool>() ? 0 : 1;
  };
}

Command addExportMilp(CLI::App& app) {
  auto* cmd = app.add_subcommand("export-milp",
                                 "write the scheduling MILP as MPS or LP (objective = makespan)");
  struct Opts {
    std::string instance, out, formulation = "strong", objective = "makespan";
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  addRegistered(cmd, "formulation", o->formulation);
  addRegistered(cmd, "objective", o->objective);
  cmd->add_option("--out", o->out, "model.mps or model.lp")->required();
  return [o] {
    requireOutputNotInput(o->out, {o->instance});
    const Instance instance = readInstance(o->instance);
    if (!instance.hasTravel())
      throw InputError(o->instance + ": travel: missing (a site file: run `headstart plan` first)");
    requireMilpSize(instance);
    const SchedulingMilp milp(instance, *formulationFromString(o->formulation),
                              *objectiveFromString(o->objective));
    writeModelFile(milp.model(), o->out);
    std::ostream& out = resultStream(o->out);
    out << fmt::format("wrote {}: {} columns ({} integer), {} rows, {} nonzeros\n", o->out,
                       milp.model().columns.size(), milp.model().numIntegers(),
                       milp.model().rows.size(), milp.model().numNonzeros());
    for (const auto& [family, count] : milp.rowFamilies())
      out << fmt::format("  {:5} {} rows\n", family, count);
    return 0;
  };
}

}  // namespace headstart::cli

// solve, validate, export-milp: schedules, their checks, and the model for other solvers.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/import.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/option_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/methods/outcome.hpp"
#include "headstart/methods/report_json.hpp"
#include "headstart/milp/conflict.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/milp/solve_json.hpp"
#include "headstart/schedule/itinerary.hpp"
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

// --out: a schedule file (.json, no extension, or "-" for standard output), or the itinerary
// as CSV (.csv); nothing without it (the itinerary is printed instead). Checked before the
// method runs.
// The itinerary goes to a name ending in .csv (a file named ".csv" too, which the path's
// extension would call a name without one).
bool csvOutput(const std::string& out) {
  const std::filesystem::path p(out);
  return p.extension() == ".csv" || p.filename() == ".csv";
}

void requireOutputKind(const std::string& out) {
  if (out.empty() || out == "-") return;
  requireWritableOutput(out, "--out", false);
  if (csvOutput(out)) return;
  // A name without an extension (a FIFO, a device) gets the schedule file, as always.
  const std::string ext = std::filesystem::path(out).extension().string();
  if (!ext.empty() && ext != ".json" && ext != ".csv")
    throw InputError(fmt::format(
        "--out {}: \"{}\" is neither .json (the schedule file) nor .csv (the itinerary)", out,
        ext));
}

// The unit an instance was imported in, and the clock time of its second 0 where it had
// clock times, so that `info` of the schedule file speaks them too.
void addImportedTime(const Instance& instance, nlohmann::json& extra) {
  const auto t = importedTime(instance.data().provenance);
  if (!t) return;
  extra["time_unit"] = enumName(t->unit);
  if (t->originSeconds > 0) extra["time_origin"] = clockText(t->originSeconds);
}

void writeOutput(const std::string& out, const Instance& instance, const Schedule& schedule,
                 const std::string& method, const nlohmann::json& extra) {
  if (out.empty()) return;
  if (csvOutput(out)) {
    writeFileAtomic(out, itineraryCsv(itinerary(instance, schedule),
                                      importedClockText(instance.data().provenance)));
  } else {
    nlohmann::json fields = extra;
    addImportedTime(instance, fields);
    writeSchedule(out, instance, schedule, method, fields);
  }
}

// Each better feasible schedule written to --out while the run goes on (a schedule file with
// status "feasible" and stop reason "checkpoint"), so that a process killed outright (SIGKILL,
// an MPI job ended by a dead rank, the machine's OOM killer) leaves its best; the run's end
// replaces it. At most one write per max(0.5 s, twenty times the last write's time), so the
// writing costs the search at most a twentieth of its time; a better one that comes sooner
// waits for the next better one, the next progress report or the next stage's event
// (flush), whichever is first past the interval.
class Checkpoints {
 public:
  Checkpoints(std::string out, const Instance& instance, std::string method)
      : out_(std::move(out)), instance_(instance), method_(std::move(method)) {}
  void offer(const Schedule& s) {
    const double ms = makespan(s);
    if (!(ms < best_ - 1e-9) || !validateSchedule(instance_, s).feasible) return;
    best_ = ms;
    pending_ = s;
    flush();
  }
  /// Writes the waiting schedule where the interval since the last write has passed.
  void flush() {
    if (!pending_ || seconds() - lastWrite_ < interval_) return;
    const double before = seconds();
    nlohmann::json extra = {
        {"status", "feasible"},
        {"stop_reason", "checkpoint"},
        {"objective", makespan(*pending_)},
        {"objective_kind", "makespan"},
        {"feasible", true},
        {"checkpoint",
         {{"seconds", before},
          {"note",
           "written while the run went on: the best schedule found by then; a run "
           "that ends replaces this file with its result"}}}};
    addImportedTime(instance_, extra);
    try {
      writeSchedule(out_, instance_, *pending_, method_, extra);
    } catch (const std::exception& e) {
      spdlog::warn("--out {}: a checkpoint could not be written: {}", out_, e.what());
    }
    pending_.reset();
    lastWrite_ = seconds();
    interval_ = std::max(0.5, 20.0 * (lastWrite_ - before));
  }

 private:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  std::string out_;
  const Instance& instance_;
  std::string method_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double best_ = kInf, lastWrite_ = -kInf, interval_ = 0.5;
  std::optional<Schedule> pending_;
};

// ", wrote FILE" after a summary; nothing without a file, or for "-" (the schedule is on
// standard output, these words on standard error).
std::string wrote(const std::string& out) {
  return out.empty() || out == "-" ? std::string() : ", wrote " + out;
}

// "optimal", or "feasible (time-limit)": the status, and what stopped the method where it
// says more than the status does.
std::string statusText(SolveStatus status, StopReason stop) {
  const std::string st = toString(status), why = toString(stop);
  return why == st || stop == StopReason::None || stop == StopReason::Done ? st
                                                                           : st + " (" + why + ")";
}

// The MILP's objective and bound in words, rounded to what matters: the makespan or total
// completion in seconds; the on-time objective as what it counts.
std::string objectiveText(MilpObjective objective, double value, double bound,
                          const Provenance& units) {
  auto seconds = [&units](double v) { return std::isfinite(v) ? userLength(units, v) : "-"; };
  switch (objective) {
    case MilpObjective::Makespan:
      return fmt::format("makespan {}, bound {}", seconds(value), seconds(bound));
    case MilpObjective::TotalCompletion:
      return fmt::format("total completion time {}, bound {}", seconds(value), seconds(bound));
    case MilpObjective::OnTime:
      break;
  }
  auto number = [](double v) { return std::isfinite(v) ? fmt::format("{:.2f}", v) : "-"; };
  return fmt::format(
      "objective {} (late tasks weighted above any makespan, plus the makespan), "
      "bound {}",
      number(value), number(bound));
}

// The validator's verdict on the schedule written: with the on-time objective, how many tasks
// are on time ("k of n tasks on time, makespan m s"); else feasible or not.
std::string verdictText(const Instance& instance, const Schedule& schedule,
                        MilpObjective objective) {
  const ValidationReport v = validateSchedule(instance, schedule);
  if (objective == MilpObjective::OnTime)
    return fmt::format("{} of {} tasks on time, makespan {}", v.numFeasible, instance.numTasks(),
                       userLength(instance.data().provenance, v.makespan));
  return fmt::format("makespan {}, {}", userLength(instance.data().provenance, v.makespan),
                     v.feasible ? std::string("feasible")
                                : fmt::format("not feasible ({} of {} tasks as the instance asks)",
                                              v.numFeasible, instance.numTasks()));
}

// Without --out, each agent's stops follow the summary on standard output.
void showItinerary(std::ostream& os, const std::string& out, const Instance& instance,
                   const Schedule& schedule) {
  if (out.empty())
    os << "\n"
       << itineraryTable(itinerary(instance, schedule),
                         importedClockText(instance.data().provenance),
                         importedTableUnit(instance.data().provenance));
}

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

namespace {

struct SolveOpts {
  std::string instance, out, method = kDefaultMethod, warmStart, headStart;
  MethodContext ctx;  ///< every registered option (methodOptions()) writes here
};

// The method to run (--method, or the pipeline `--method milp --head-start X` names), after
// the combinations of options `solve` refuses (each option alone is the registry's to check).
MethodInfo methodToRun(const CLI::App* cmd, const SolveOpts& o, const MethodContext& ctx) {
  if (!ctx.model.empty() && !isLearnedPolicy(o.method) && !isLearnedPolicy(o.warmStart))
    throw InputError("--model: only for --method or --warm-start bc|bcrl");
  if (!o.headStart.empty() && o.method != "milp")
    throw InputError("--head-start: only for --method milp (repair and lns are methods)");
  if (!o.headStart.empty() && o.warmStart.empty())
    throw InputError("--head-start: needs --warm-start (the schedule to polish)");
  // `--method milp --head-start X` is the pipeline X+milp.
  const std::string method = o.headStart.empty() ? o.method : o.headStart + "+milp";
  const MethodInfo info = *findMethod(method);
  if (info.kind == MethodKind::Constructive && ctx.milp.objective != MilpObjective::Makespan)
    throw InputError(std::string("--objective ") + toString(ctx.milp.objective) + ": --method " +
                     method +
                     " dispatches by deadlines and optimises no objective; the objective is "
                     "the MILP's (--method milp or auto)");
  if (ctx.prediction.mode == PredictionMode::Softmax && cmd->count("--prediction-samples") > 0)
    throw InputError("--prediction-samples: not with --prediction softmax (it samples nothing)");
  if ((cmd->count("--policy-rollouts") > 0 || cmd->count("--policy-temperature") > 0 ||
       cmd->count("--heuristic-temperature") > 0) &&
      !rollsOut(o.method) && !rollsOut(o.warmStart))
    throw InputError(
        "--policy-rollouts, --policy-temperature, --heuristic-temperature: only for --method "
        "or --warm-start bc|bcrl|cedf");
  for (const char* opt : {"--trust-region-share", "--trust-region-delta", "--trust-region-time"})
    if (cmd->count(opt) > 0 && ctx.trustRegion.policy.empty())
      throw InputError(std::string(opt) + ": only with --trust-region");
  for (const char* opt : {"--local-branching-share", "--local-branching-time"})
    if (cmd->count(opt) > 0 && ctx.proof.handOff != HandOff::Local)
      throw InputError(std::string(opt) + ": only with --hand-off local");
  if (!ctx.trustRegion.policy.empty() && findMethod(method)->kind != MethodKind::Pipeline)
    throw InputError(
        "--trust-region: only for the pipelines (repair+milp, lns+milp, or milp "
        "with --head-start), not --method " +
        method);
  return info;
}

// Stage lines as the stages begin and end, progress lines, and incumbent lines that name the
// stage they came from, on the log.
void watchOnTerminal(MethodContext& ctx, const MethodInfo& info) {
  if (info.kind != MethodKind::Constructive && ctx.progressSeconds > 0) {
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
}

// auto's plan on the log, as the method will see its budget (it loads a learned start's
// model).
void logPlan(const Instance& instance, const MethodContext& ctx) {
  MethodContext left = ctx;
  left.timeLimitSeconds = std::max(0.05, ctx.timeLimitSeconds - processAgeSeconds());
  const AutoPlan plan = autoPlan(instance, left);
  spdlog::info("auto: {}{}{}: {}", plan.method,
               plan.startMethod.empty()
                   ? std::string()
                   : " from " + plan.startMethod +
                         (plan.policyRollouts > 1 ? fmt::format(" best of {}", plan.policyRollouts)
                                                  : std::string()),
               plan.model.empty()
                   ? std::string()
                   : " (" + std::filesystem::path(plan.model).filename().string() + ")",
               plan.reason);
}

// The schedule file and the summary on stdout (or the file named by --out -); the exit status.
// Every schedule file has the result contract (`contract`) at its top level.
int writeResultFiles(const SolveOpts& o, const Instance& instance, const MethodContext& ctx,
                     const std::string& method, const MethodInfo& info, const MethodResult& r,
                     const nlohmann::json& settings, double spent, const nlohmann::json& contract) {
  std::ostream& out = resultStream(o.out);
  const Provenance& units = instance.data().provenance;
  // The stopping rules the run had, recorded beside the stop reason.
  const nlohmann::json stopping = {{"time_limit", o.ctx.timeLimitSeconds},
                                   {"grace", budgetGraceSeconds(o.ctx.timeLimitSeconds)},
                                   {"spent_before_method", spent},
                                   {"gap", ctx.relativeGap},
                                   {"node_limit", ctx.milp.solverOptions.nodeLimit},
                                   {"first_feasible", ctx.firstFeasible}};
  // What every non-constructive schedule file records beside its method's own fields: the
  // stage that found the schedule, auto's plan, and the time of each stage.
  const auto recorded = [&](nlohmann::json extra) {
    extra["best_stage"] = r.bestStage;
    if (r.plan) extra["plan"] = toJson(*r.plan);
    nlohmann::json stages = {{"start", r.startSeconds}, {"head_start", r.headStartSeconds}};
    if (r.milp) stages["proof_build"] = r.milp->buildSeconds;
    if (r.milp) stages["proof"] = r.milp->solve.seconds - r.startSeconds - r.headStartSeconds;
    stages["total"] = r.seconds;
    extra["stage_seconds"] = stages;
    extra["settings"] = settings;
    extra.update(contract);
    return extra;
  };
  if (info.kind == MethodKind::Constructive) {
    // A learned policy's rollout given up at the time limit: no schedule, nothing written.
    if (!r.schedule) {
      out << method << ": no schedule: " << r.message << "\n";
      return 1;
    }
    nlohmann::json extra = {{"method_seconds", r.seconds}};
    if (r.rollouts) extra["rollouts"] = toJson(*r.rollouts);
    extra.update(contract);
    writeOutput(o.out, instance, *r.schedule, method, extra);
    const ValidationReport v = validateSchedule(instance, *r.schedule);
    out << fmt::format("{}: makespan {}, {} of {} tasks feasible, score {:.3f} (raw {:.3f}){}\n",
                       method, userLength(units, v.makespan), v.numFeasible, instance.numTasks(),
                       qualityScore(instance, v).normalized, qualityScore(instance, v).raw,
                       o.out.empty() || o.out == "-" ? std::string() : "\nwrote " + o.out);
    printLateTasks(out, instance, *r.schedule);
    showItinerary(out, o.out, instance, *r.schedule);
    return 0;
  }
  // A search, or a pipeline that needed no MILP: its repair proved the instance infeasible,
  // or its polished start reached the makespan lower bound (then it is optimal).
  if (info.kind == MethodKind::Search || !r.milp) {
    if (!r.schedule || !r.feasible) {
      out << method << ": no feasible schedule: " << r.message << "\n";
      // The least-late schedule repair reached is written, with status and stop reason
      // no-solution, never nothing (exit 1 all the same: docs/errors.md).
      if (r.leastLate && r.status != SolveStatus::Infeasible) {
        writeOutput(o.out, instance, *r.leastLate, method,
                    recorded({{"method_seconds", r.seconds},
                              {"status", toString(SolveStatus::NoSolution)},
                              {"stop_reason", toString(StopReason::NoSolution)},
                              {"least_late", true},
                              {"stopping", stopping},
                              {"head_start", toJson(r.headStart)}}));
        const ValidationReport v = validateSchedule(instance, *r.leastLate);
        double late = 0.0;
        for (int k = 0; k < instance.numTasks(); ++k)
          late += std::max(0.0, r.leastLate->tasks[k].finish - instance.task(k).deadlineSeconds);
        out << fmt::format(
            "the least-late schedule found: {} of {} tasks on time, {} late in total, "
            "makespan {}{}\n",
            v.numFeasible, instance.numTasks(), userLength(units, late),
            userLength(units, v.makespan),
            o.out.empty() || o.out == "-" ? std::string() : " (written to " + o.out + ")");
        printLateTasks(out, instance, *r.leastLate);
      }
      return r.status == SolveStatus::Interrupted ? interruptExitCode() : 1;
    }
    writeOutput(o.out, instance, *r.schedule, method,
                recorded({{"method_seconds", r.seconds},
                          {"status", toString(r.status)},
                          {"stop_reason", toString(r.stopReason)},
                          {"stopping", stopping},
                          {"head_start", toJson(r.headStart)}}));
    if (info.kind == MethodKind::Search || (method == "auto" && r.plan && r.plan->method == "lns"))
      out << fmt::format("{}: makespan {}, {} ({}, found by {}){}\n", method,
                         userLength(units, r.makespan),
                         r.status == SolveStatus::Optimal ? "optimal" : "feasible",
                         toString(r.stopReason), r.bestStage, wrote(o.out));
    else if (r.stopReason == StopReason::Bound)
      out << fmt::format(
          "{}: optimal after {:.2f} s: makespan {} reaches the lower bound (no MILP "
          "needed){}\n",
          method, r.seconds, userLength(units, r.makespan), wrote(o.out));
    else
      out << fmt::format(
          "{}: {} after {:.2f} s, stopped before the MILP ({}): makespan "
          "{}{}\n",
          method, toString(r.status), r.seconds, toString(r.stopReason),
          userLength(units, r.makespan), wrote(o.out));
    showItinerary(out, o.out, instance, *r.schedule);
    return r.status == SolveStatus::Interrupted ? interruptExitCode() : 0;
  }
  const MilpScheduleResult& m = *r.milp;
  if (m.startGiven && !m.startNote.empty()) spdlog::warn("{}", m.startNote);
  if (m.solve.startGiven) spdlog::info("warm start: {}", m.solve.startNote);
  const std::string engine = r.plan ? r.plan->solver : ctx.milp.solver;
  out << fmt::format(
      "milp ({}, {} formulation): {} after {:.2f} s, {}, gap {}, {} nodes\n",
      r.escalation ? fmt::format("{} until {:.2f} s, then {}", r.escalation->from, r.escalation->at,
                                 r.escalation->to)
                   : engine,
      toString(ctx.milp.formulation), statusText(m.solve.status, r.stopReason), r.seconds,
      objectiveText(ctx.milp.objective, m.solve.objective, m.solve.bound, units),
      std::isfinite(m.solve.gap) ? fmt::format("{:.2f}%", 100 * m.solve.gap) : "-", m.solve.nodes);
  const bool interrupted = r.status == SolveStatus::Interrupted;
  if (!r.schedule) {
    const std::string why = m.readBackProblem.empty() ? m.solve.message : m.readBackProblem;
    out << "no schedule" << (why.empty() ? "" : ": " + why) << "\n";
    if (r.status == SolveStatus::Infeasible && ctx.milp.objective != MilpObjective::OnTime)
      out << "no schedule meets every deadline: --objective on-time schedules as many tasks "
             "on time as possible and names the late ones; `headstart explain "
          << o.instance << "` names the tasks in conflict\n";
    // Infeasible instances are an answer (1); a time limit without incumbent too; a solver
    // error is 3; an interrupted run 128 + the signal (130 for SIGINT, 143 for SIGTERM), as shells
    // say.
    if (interrupted) return interruptExitCode();
    return r.status == SolveStatus::Error ? 3 : 1;
  }
  // An interrupted solve still keeps its best schedule, marked as such.
  // The MILP's record is the last engine's: the second one's after an escalation.
  MilpSolveOptions recordedMilp = ctx.milp;
  if (r.escalation) recordedMilp.solver = r.escalation->to;
  nlohmann::json extra = recorded({{"solve", solveStatsToJson(m, recordedMilp)},
                                   {"status", toString(r.status)},
                                   {"stop_reason", toString(r.stopReason)},
                                   {"stopping", stopping},
                                   {"method_seconds", r.seconds}});
  if (!r.headStart.empty()) extra["head_start"] = toJson(r.headStart);
  if (r.escalation) {
    extra["escalation"] = toJson(*r.escalation);
    extra["solve"]["escalated_from"] = r.escalation->from;
  }
  // milp with a learned start (the pipelines record it in head_start).
  if (r.rollouts && r.headStart.empty()) extra["start_rollouts"] = toJson(*r.rollouts);
  if (r.stopReason == StopReason::ProofFailed)
    out << "the proof failed (" << m.solve.message
        << "): the head start's schedule is the answer\n";
  else if (method != "milp" && !m.schedule)
    out << "the proof found no incumbent of its own: the polished start is the answer\n";
  writeOutput(o.out, instance, *r.schedule, method == "milp" ? "milp" : method, extra);
  out << verdictText(instance, *r.schedule, ctx.milp.objective) << wrote(o.out) << "\n";
  printLateTasks(out, instance, *r.schedule);
  showItinerary(out, o.out, instance, *r.schedule);
  return interrupted ? interruptExitCode() : 0;
}

// The schedule file and the summary, then the result contract's line last (with a weak
// bound's reason before it): the same fields as the file's top level and Python's Result.
int writeResult(const SolveOpts& o, const Instance& instance, const MethodContext& ctx,
                const std::string& method, const MethodInfo& info, const MethodResult& r,
                const nlohmann::json& settings, double spent) {
  const ResultSummary summary =
      summarizeResult(instance, r, ctx.milp.objective, ctx.milp.solver, ctx.lns.deterministic);
  nlohmann::json contract = toJson(summary);
  // The unit the instance was imported in, so that `info` of the file speaks it too.
  const int code = writeResultFiles(o, instance, ctx, method, info, r, settings, spent, contract);
  std::ostream& out = resultStream(o.out);
  if (!summary.boundNote.empty()) out << "note: " << summary.boundNote << "\n";
  const Provenance& units = instance.data().provenance;
  out << resultLine(summary, [&units](double v) { return userLength(units, v); }) << "\n";
  return code;
}

}  // namespace

Command addSolve(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "solve",
      "schedule an instance: exact MILP (warm-startable), a heuristic or a learned policy");
  auto o = std::make_shared<SolveOpts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("--method", o->method, "how to schedule:" + methodHelp())
      ->check(CLI::IsMember(methodNames()))
      ->capture_default_str();
  cmd->add_option("--warm-start", o->warmStart,
                  "the start of the methods that take one: a constructive method (" +
                      fmt::format("{}", fmt::join(methodNames(MethodKind::Constructive), ", ")) +
                      "), cpsat (CP-SAT's whole model for at most half the budget) or a "
                      "schedule file (search and pipelines default to cedf)");
  cmd->add_option("--head-start", o->headStart,
                  "milp: polish the warm start before the proof, the same as --method "
                  "repair+milp or lns+milp; the time counts against --time-limit")
      ->check(CLI::IsMember({"repair", "lns"}));
  // The method options, from the registry (docs/options.md): their defaults are
  // MethodContext's.
  addOptionSet(cmd, methodOptions(), o->ctx,
               {{"policy-rollouts",
                 "as --method or --warm-start (bc, bcrl, cedf), seeded by "
                 "--lns-seed"},
                {"progress-every",
                 "time, incumbent, bound, gap, nodes; --quiet silences it "
                 "and the new-incumbent lines"}});
  cmd->add_option_function<int>(
         "--seed", [o](int seed) { o->ctx.milp.solverOptions.seed = seed; },
         "the same as --solver-seed")
      ->check(CLI::Range(static_cast<int>(registeredSpec("solver-seed").min),
                         static_cast<int>(registeredSpec("solver-seed").max)));
  cmd->add_flag("!--nondeterministic", o->ctx.milp.solverOptions.deterministic,
                "with threads > 1, let CBC run non-deterministically (faster, not repeatable)");
  cmd->add_option("--out", o->out,
                  "FILE.json: the schedule file; FILE.csv: the itinerary (each agent's stops); "
                  "-: the schedule file on standard output; without --out the itinerary is "
                  "printed");
  return [o, cmd] {
    installInterruptHandlers();
    // Under mpirun the ranks but 0 do rank 0's LNS neighbourhoods (docs/search.md); rank 0
    // lets them go however its solve ends.
    if (parallelRank() > 0) {
      serveLnsRanks();
      return 0;
    }
    struct ReleaseRanks {
      ~ReleaseRanks() { releaseLnsRanks(); }
    } releaseRanks;
    MethodContext ctx = o->ctx;
    ctx.lns.acrossRanks = parallelSize() > 1;
    requireOutputNotInput(o->out, {o->instance, o->warmStart, ctx.model});
    requireOutputKind(o->out);
    // The on-time objective schedules as many tasks on time as it can: a task that never can
    // be (its window shorter than its fastest duration) is accepted, said, and scheduled late.
    const bool onTime = ctx.milp.objective == MilpObjective::OnTime;
    const Instance instance = readPlannedInstance(o->instance, onTime);
    if (!instance.neverOnTime().empty()) {
      std::vector<std::string> ids;
      for (const int k : instance.neverOnTime())
        ids.push_back(
            fmt::format("{} (window {:.1f} s, fastest {:.1f} s)", instance.task(k).id,
                        instance.task(k).deadlineSeconds - instance.task(k).releaseSeconds,
                        instance.fastestDuration(k)));
      spdlog::warn(
          "{} of {} tasks can never be on time, their window being shorter than their "
          "fastest duration; they are scheduled late: {}",
          ids.size(), instance.numTasks(), fmt::join(ids, ", "));
    }
    const MethodInfo info = methodToRun(cmd, *o, ctx);
    const std::string& method = info.name;
    if (!o->warmStart.empty()) {
      if (!info.takesStart)
        throw InputError("--warm-start: only " +
                         fmt::format("{}", fmt::join(methodNames(MethodKind::Exact), ", ")) +
                         ", the search methods and the pipelines take a start");
      setStart(ctx, o->warmStart, instance, "--warm-start");
    }
    watchOnTerminal(ctx, info);
    // A schedule file (not the itinerary, which has no status to say it is unfinished; not
    // standard output or a FIFO, written once) gets the best schedule as the run improves it.
    std::shared_ptr<Checkpoints> checkpoints;
    if (!o->out.empty() && o->out != "-" && !csvOutput(o->out) &&
        !std::filesystem::is_fifo(o->out) && info.kind != MethodKind::Constructive) {
      checkpoints = std::make_shared<Checkpoints>(o->out, instance, method);
      ctx.onBetterSchedule = [checkpoints](const Schedule& s) { checkpoints->offer(s); };
      // Progress reports (LNS and the MILP, every --progress-every seconds) and stage events write
      // a waiting one.
      if (ctx.progressSeconds > 0)
        ctx.onProgress = [checkpoints, then = ctx.onProgress](const MethodProgress& p) {
          checkpoints->flush();
          if (then) then(p);
        };
      ctx.onStage = [checkpoints, then = ctx.onStage](const MethodStageEvent& e) {
        checkpoints->flush();
        if (then) then(e);
      };
    }
    if (method == "auto") logPlan(instance, ctx);
    // One budget for the whole command: what the program's start, reading the input and
    // choosing the plan took is already spent (docs/limits.md).
    const nlohmann::json settings = optionsToJson(methodOptions(), ctx);
    const double spent = processAgeSeconds();
    ctx.timeLimitSeconds = std::max(0.05, ctx.timeLimitSeconds - spent);
    const MethodResult r = runMethod(method, instance, ctx);
    return writeResult(*o, instance, ctx, method, info, r, settings, spent);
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
    // A task that can never be on time is the validator's to report, not the reader's to
    // refuse (InstanceData::bestEffort).
    const Instance instance = readPlannedInstance(o->instance, true);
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

Command addExplain(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "explain",
      "why an instance has no feasible schedule: a smallest set of tasks that cannot all be "
      "done as it asks (exit 0 a conflict found, 1 the instance is feasible or undecided, 2 "
      "bad input)");
  struct Opts {
    std::string instance;
    ConflictOptions conflict;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("--time-limit", o->conflict.timeLimitSeconds,
                  "seconds for the whole search, every proof in it")
      ->check(CLI::Range(0.01, 1e7))
      ->capture_default_str();
  cmd->add_option("--solver", o->conflict.solver,
                  "the proofs' MILP engine (default: highs where installed, else cbc)")
      ->check(CLI::IsMember({"cbc", "glpk", "highs"}));
  cmd->add_option("--threads", o->conflict.threads, "the engine's threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "print the result as JSON");
  return [o] {
    installInterruptHandlers();
    const Instance instance = readPlannedInstance(o->instance, true);
    const ConflictResult c = findConflict(instance, o->conflict);
    const Provenance& units = instance.data().provenance;
    nlohmann::json tasks = nlohmann::json::array();
    for (int k : c.tasks) {
      const Task& t = instance.task(k);
      std::vector<std::string> able;
      for (int i = 0; i < instance.numAgents(); ++i)
        if (instance.canDo(i, k)) able.push_back(instance.agent(i).id);
      tasks.push_back({{"id", t.id},
                       {"release", t.releaseSeconds},
                       {"deadline", t.deadlineSeconds},
                       {"fastest", instance.fastestDuration(k)},
                       {"agents", able}});
    }
    nlohmann::json order = nlohmann::json::array();
    std::vector<char> in(static_cast<std::size_t>(instance.numTasks()), 0);
    for (int k : c.tasks) in[k] = 1;
    for (const OrderConstraint& oc : instance.order())
      if (in[oc.before] && in[oc.after])
        order.push_back({{"before", instance.task(oc.before).id},
                         {"after", instance.task(oc.after).id},
                         {"wait", oc.waitSeconds}});
    const char* outcome = toString(c.outcome);
    if (o->json) {
      std::cout << nlohmann::json({{"outcome", outcome},
                                   {"tasks", tasks},
                                   {"order", order},
                                   {"minimal", c.minimal},
                                   {"proofs", c.proofs},
                                   {"seconds", c.seconds},
                                   {"engine", c.engine},
                                   {"explanation", c.explanation}})
                       .dump(2)
                << "\n";
    } else if (c.outcome == ConflictResult::Outcome::Conflict) {
      const std::string what =
          c.tasks.size() == 1
              ? std::string("this task cannot be done as the instance asks, even alone")
              : fmt::format("these {} tasks cannot all be done as the instance asks{}",
                            c.tasks.size(),
                            c.minimal ? "; dropping any one of them leaves a feasible rest" : "");
      std::cout << fmt::format(
          "{}: {}{} ({} proofs by bound propagation and {}, {:.2f} s):\n", instance.name(), what,
          c.minimal ? ""
                    : " (the time ran out before every task was tried: perhaps not the smallest)",
          c.proofs, c.engine, c.seconds);
      for (const auto& t : tasks)
        std::cout << fmt::format("  {}: window {} to {}, at least {} of work, by {}\n",
                                 t["id"].get<std::string>(),
                                 userMoment(units, t["release"].get<double>()),
                                 userMoment(units, t["deadline"].get<double>()),
                                 userLength(units, t["fastest"].get<double>()),
                                 fmt::join(t["agents"].get<std::vector<std::string>>(), ", "));
      for (const auto& oc : order)
        std::cout << fmt::format("  order: {} before {} (wait {})\n",
                                 oc["before"].get<std::string>(), oc["after"].get<std::string>(),
                                 userLength(units, oc["wait"].get<double>()));
      if (!c.explanation.empty()) std::cout << "  bound propagation: " << c.explanation << "\n";
    } else if (c.outcome == ConflictResult::Outcome::Feasible) {
      std::cout << instance.name() << ": the instance has a schedule; nothing to explain\n";
    } else {
      std::cout << fmt::format(
          "{}: neither a schedule nor a proof that none exists within {:.0f} s (--time-limit)\n",
          instance.name(), o->conflict.timeLimitSeconds);
    }
    return c.outcome == ConflictResult::Outcome::Conflict ? 0 : 1;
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

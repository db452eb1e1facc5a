// solve, validate, export-milp: schedules, their checks, and the model for other solvers.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <cmath>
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
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"

namespace headstart::cli {

Command addSolve(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "solve",
      "schedule an instance: exact MILP (warm-startable), a heuristic or a learned policy");
  struct Opts {
    std::string instance, out, method = "milp", warmStart, warmStartMode = "full", model;
    std::string formulation = "strong", objective = "makespan", headStart;
    double headStartSeconds = 1.0, repairSeconds = 30.0;
    std::uint64_t lnsSeed = 1;
    MilpSolveOptions milp;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("--method", o->method,
                  "milp (exact), edf, cedf (heuristics), bc or bcrl (the learned policies), "
                  "repair (make --warm-start feasible by sub-MILPs) or lns (repair, then "
                  "large-neighbourhood search for --time-limit seconds)")
      ->check(CLI::IsMember({"milp", "edf", "cedf", "bc", "bcrl", "repair", "lns"}))
      ->capture_default_str();
  cmd->add_option("--warm-start", o->warmStart,
                  "milp, repair, lns: the start, a method (edf, cedf, bc, bcrl) or a schedule "
                  "file (repair and lns default to cedf)");
  cmd->add_option("--head-start", o->headStart,
                  "milp: polish the warm start before the proof: repair (feasible by sub-MILPs) "
                  "or lns (repair, then --head-start-time seconds of large-neighbourhood "
                  "search); the time counts against --time-limit")
      ->check(CLI::IsMember({"repair", "lns"}));
  cmd->add_option("--head-start-time", o->headStartSeconds,
                  "milp --head-start lns: seconds of LNS before the proof")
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
  cmd->add_option("--solver", o->milp.solver, "cbc or glpk")
      ->check(CLI::IsMember({"cbc", "glpk"}))
      ->capture_default_str();
  cmd->add_option("--formulation", o->formulation, "paper (C1-C10 as printed) or strong")
      ->check(CLI::IsMember({"paper", "strong"}))
      ->capture_default_str();
  cmd->add_option("--objective", o->objective, "makespan or total-completion")
      ->check(CLI::IsMember({"makespan", "total-completion"}))
      ->capture_default_str();
  cmd->add_option("--time-limit", o->milp.solverOptions.timeLimitSeconds,
                  "solver time limit, seconds")
      ->check(CLI::Range(0.01, 1e7))
      ->capture_default_str();
  cmd->add_option("--seed", o->milp.solverOptions.seed, "solver seed")
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  cmd->add_option("--threads", o->milp.solverOptions.threads, "solver threads (CBC)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("!--nondeterministic", o->milp.solverOptions.deterministic,
                "with threads > 1, let CBC run non-deterministically (faster, not repeatable)");
  cmd->add_option("--solver-log", o->milp.solverOptions.logLevel,
                  "0 quiet, 1 the solver's log on stderr")
      ->check(CLI::Range(0, 1))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "schedule file to write")->required();
  return [o] {
    installInterruptHandlers();
    requireOutputNotInput(o->out, {o->instance, o->warmStart, o->model});
    const Instance instance = readInstance(o->instance);
    if (!instance.hasTravel())
      throw InputError(o->instance + ": travel: missing (a site file: run `headstart plan` first)");
    if (!o->model.empty() && !isLearnedPolicy(o->method) && !isLearnedPolicy(o->warmStart))
      throw InputError("--model: only for --method or --warm-start bc|bcrl");
    o->milp.formulation = *formulationFromString(o->formulation);
    o->milp.objective = *objectiveFromString(o->objective);
    const bool searchMethod = o->method == "repair" || o->method == "lns";
    if (!o->headStart.empty() && o->method != "milp")
      throw InputError("--head-start: only for --method milp (repair and lns are methods)");
    if (!o->headStart.empty() && o->warmStart.empty())
      throw InputError("--head-start: needs --warm-start (the schedule to polish)");
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    // The start: a method's schedule or a file.
    auto startSchedule = [&](const std::string& name) {
      if (auto policy = makePolicy(name, o->model)) return policy->schedule(instance);
      if (std::filesystem::exists(name)) return readSchedule(name, instance).schedule;
      throw InputError("--warm-start: \"" + name +
                       "\" is neither a method (edf, cedf, bc, bcrl) nor a schedule file");
    };
    if (o->method != "milp" && !searchMethod) {
      if (!o->warmStart.empty())
        throw InputError("--warm-start: only milp, repair and lns take a start");
      const auto policy = makePolicy(o->method, o->model);
      const Schedule s = policy->schedule(instance);
      const double seconds = elapsed();
      writeSchedule(o->out, instance, s, o->method, {{"method_seconds", seconds}});
      const ValidationReport r = validateSchedule(instance, s);
      resultStream(o->out) << fmt::format(
          "{}: makespan {:.2f} s, {} of {} tasks feasible, score {:.3f} (raw {:.3f})\nwrote {}\n",
          o->method, r.makespan, r.numFeasible, instance.numTasks(),
          qualityScore(instance, r).normalized, qualityScore(instance, r).raw, o->out);
      return 0;
    }
    // Repair and LNS, alone (--method repair|lns) or as the head start of the proof.
    const std::string stage = searchMethod ? o->method : o->headStart;
    std::optional<Schedule> polished;
    nlohmann::json headStartJson;
    if (!stage.empty()) {
      const std::string startName = o->warmStart.empty() ? "cedf" : o->warmStart;
      const Schedule raw = startSchedule(startName);
      RepairOptions ro;
      ro.timeLimitSeconds = std::min(o->repairSeconds, o->milp.solverOptions.timeLimitSeconds);
      const RepairResult rep = repairSchedule(instance, raw, ro);
      spdlog::info("repair of {}: {} ({:.2f} s)", startName, rep.message, rep.seconds);
      headStartJson = {{"start", startName},
                       {"repair",
                        {{"feasible", rep.schedule.has_value()},
                         {"start_feasible", rep.startFeasible},
                         {"violated_tasks", rep.violatedTasks},
                         {"freed_tasks", rep.freedTasks},
                         {"reassigned_tasks", rep.reassignedTasks},
                         {"retimed_tasks", rep.retimedTasks},
                         {"rounds", rep.rounds},
                         {"seconds", rep.seconds},
                         {"message", rep.message}}}};
      if (!rep.schedule) {
        resultStream(o->out) << "repair: no feasible schedule: " << rep.message << "\n";
        if (searchMethod) return 1;
      } else {
        polished = rep.schedule;
      }
      const bool runLns = stage == "lns" && polished;
      if (runLns) {
        LnsOptions lo;
        lo.seed = o->lnsSeed;
        lo.timeLimitSeconds =
            searchMethod ? std::max(0.0, o->milp.solverOptions.timeLimitSeconds - elapsed())
                         : o->headStartSeconds;
        if (!searchMethod) lo.maxStall = 8;
        const LnsResult lr = improveByLns(instance, *polished, lo);
        spdlog::info(
            "lns: makespan {:.2f} -> {:.2f} s in {} iterations, {} improvements ({:.2f} s)",
            lr.startMakespan, lr.makespan, lr.iterations, lr.improvements, lr.seconds);
        polished = lr.schedule;
        nlohmann::json traj = nlohmann::json::array();
        for (const auto& e : lr.trajectory) traj.push_back({e.seconds, e.objective});
        headStartJson["lns"] = {{"start_makespan", lr.startMakespan},
                                {"makespan", lr.makespan},
                                {"iterations", lr.iterations},
                                {"improvements", lr.improvements},
                                {"seconds", lr.seconds},
                                {"seed", o->lnsSeed},
                                {"stop_reason", lr.stopReason},
                                {"trajectory", traj}};
      }
      headStartJson["seconds"] = elapsed();
      if (searchMethod) {
        writeSchedule(o->out, instance, *polished, o->method,
                      {{"method_seconds", elapsed()}, {"head_start", headStartJson}});
        const ValidationReport r = validateSchedule(instance, *polished);
        resultStream(o->out) << fmt::format("{}: makespan {:.2f} s, {}, wrote {}\n", o->method,
                                            r.makespan, r.feasible ? "feasible" : "INFEASIBLE",
                                            o->out);
        return 0;
      }
    }
    std::optional<WarmStart> start;
    if (!o->warmStart.empty()) {
      WarmStart ws;
      ws.mode = *warmStartModeFromString(o->warmStartMode);
      ws.source = o->warmStart;
      ws.schedule = polished ? *polished : startSchedule(o->warmStart);
      if (polished) ws.source += "+" + stage;
      start = std::move(ws);
    }
    // The head start's time counts against the limit.
    o->milp.solverOptions.timeLimitSeconds =
        std::max(0.01, o->milp.solverOptions.timeLimitSeconds - elapsed());
    const MilpScheduleResult r = solveSchedulingMilp(instance, o->milp, start ? &*start : nullptr);
    if (start && !r.startNote.empty()) spdlog::warn("{}", r.startNote);
    if (r.solve.startGiven) spdlog::info("warm start: {}", r.solve.startNote);
    std::ostream& out = resultStream(o->out);
    out << fmt::format(
        "milp ({}, {} formulation): {} after {:.2f} s, objective {}, bound {}, gap {}, {} nodes\n",
        o->milp.solver, o->formulation, toString(r.solve.status), r.solve.seconds,
        formatNumber(r.solve.objective), formatNumber(r.solve.bound),
        std::isfinite(r.solve.gap) ? fmt::format("{:.2f}%", 100 * r.solve.gap) : "-",
        r.solve.nodes);
    const bool interrupted = r.solve.status == SolveStatus::Interrupted;
    if (!r.schedule) {
      const std::string why = r.readBackProblem.empty() ? r.solve.message : r.readBackProblem;
      out << "no schedule" << (why.empty() ? "" : ": " + why) << "\n";
      // Infeasible instances are an answer (1); a time limit without incumbent too; a solver
      // error is 3; an interrupted run 130, as shells report SIGINT.
      if (interrupted) return 130;
      return r.solve.status == SolveStatus::Error ? 3 : 1;
    }
    // An interrupted solve still keeps its best schedule, marked as such.
    nlohmann::json extra = {{"solve", solveStatsToJson(r, o->milp)}};
    if (!headStartJson.is_null()) extra["head_start"] = headStartJson;
    writeSchedule(o->out, instance, *r.schedule, "milp", extra);
    const ValidationReport v = validateSchedule(instance, *r.schedule);
    out << fmt::format("makespan {:.2f} s, {}, wrote {}\n", v.makespan,
                       v.feasible ? "feasible" : "INFEASIBLE (validator)", o->out);
    return interrupted ? 130 : 0;
  };
}

Command addValidate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validate", "check a schedule against its instance (exit 0 feasible, 1 not, 2 bad input)");
  struct Opts {
    std::string instance, schedule;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("SCHEDULE", o->schedule, "schedule file")->required();
  cmd->add_flag("--json", o->json, "print the report as JSON");
  return [o] {
    const Instance instance = readInstance(o->instance);
    const ScheduleFile file = readSchedule(o->schedule, instance);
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
  cmd->add_option("--formulation", o->formulation, "paper or strong")
      ->check(CLI::IsMember({"paper", "strong"}))
      ->capture_default_str();
  cmd->add_option("--objective", o->objective, "makespan or total-completion")
      ->check(CLI::IsMember({"makespan", "total-completion"}))
      ->capture_default_str();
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

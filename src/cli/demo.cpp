// demo: the main job on an embedded default, end to end: a 10 x 20 site, its travel, the
// heuristics, the exact solver cold and warm-started, pictures, and a summary table.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <thread>

#include "commands.hpp"
#include "headstart/bench/bench.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/render/render.hpp"
#include "headstart/schedule/validator.hpp"
#include "info.hpp"
#include "options.hpp"

namespace headstart::cli {

namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::string out = "out/demo";
  std::uint64_t seed = 7;
  double timeLimit = 60;
  bool noBench = false;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

// Each constructive method's schedule, then the MILP cold and warm-started from cEDF and
// bcrl, as one table; the pictures of the site and of the cold MILP's schedule.
void demoMethods(const DemoOptions& o, const Instance& instance, const fs::path& dir) {
  struct Row {
    std::string method;
    double seconds;
    std::string status;
    ValidationReport report;
  };
  std::vector<Row> rows;
  std::map<std::string, Schedule> starts;
  for (const std::string& name : methodNames(MethodKind::Constructive)) {
    const auto policy = makePolicy(name);  // bc, bcrl: the shipped models
    const auto t0 = std::chrono::steady_clock::now();
    const Schedule s = policy->schedule(instance);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeSchedule((dir / (name + ".json")).string(), instance, s, name);
    rows.push_back({name, secs, "-", validateSchedule(instance, s)});
    starts[name] = s;
  }
  MilpSolveOptions milp;
  milp.solverOptions.timeLimitSeconds = o.timeLimit;
  std::optional<Schedule> best;
  for (const std::string from : {"", "cedf", "bcrl"}) {
    const bool warm = !from.empty();
    const WarmStart ws{warm ? starts.at(from) : Schedule{}, WarmStartMode::Full, from};
    const MilpScheduleResult r = solveSchedulingMilp(instance, milp, warm ? &ws : nullptr);
    const std::string label = warm ? "milp warm-started from " + from : "milp cold";
    if (!r.schedule) {
      rows.push_back({label, r.solve.seconds, toString(r.solve.status), {}});
      continue;
    }
    rows.push_back({label, r.solve.seconds, toString(r.solve.status),
                    validateSchedule(instance, *r.schedule)});
    if (!warm) {
      best = r.schedule;
      writeSchedule((dir / "milp.json").string(), instance, *r.schedule, "milp");
    }
  }
  std::cout << "| method | time (s) | solver status | feasible tasks | makespan (s) | score "
               "(raw, of 21) |\n"
               "|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    std::cout << fmt::format("| {} | {:.3f} | {} | {}/{} | {:.2f} | {:.3f} |\n", r.method,
                             r.seconds, r.status, r.report.numFeasible, instance.numTasks(),
                             r.report.makespan,
                             r.report.tasks.empty() ? 0.0 : qualityScore(instance, r.report).raw);
  if (best) {
    RenderOptions ro;
    ro.schedule = &*best;
    renderInstance(instance, (dir / "schedule.png").string(), ro);
  }
}

// The experiment at the quick preset: every method as a warm start, against cold and oracle.
void demoBench(const DemoOptions& o, const fs::path& dir) {
  const BenchPreset preset = *benchPreset("quick");
  BenchOptions bench;
  bench.outDir = (dir / "bench").string();
  bench.runs = preset.runs;
  bench.jobs = o.jobs;
  bench.timeLimitSeconds = preset.timeLimitSeconds;
  bench.oracleTimeLimitSeconds = preset.oracleTimeLimitSeconds;
  std::vector<std::string> methods = methodNames(MethodKind::Constructive);
  methods.insert(methods.begin(), "baseline");
  methods.push_back("oracle");
  for (const std::string& m : methods) bench.methods.push_back(*parseBenchMethod(m));
  GeneratorParams quick;
  quick.numAgents = preset.agents;
  quick.numTasks = preset.tasks;
  for (int n = 0; n < preset.instances; ++n) {
    const std::string path =
        (dir / "bench" / "instances" / fmt::format("site-{}.json", 1 + n)).string();
    if (!fs::exists(path)) {
      const GeneratedInstance g = generateWithWitness(quick, 1 + static_cast<std::uint64_t>(n));
      writeInstance(path, g.instance, &g.witness);
    }
    bench.instancePaths.push_back(path);
  }
  std::cout << fmt::format(
      "\nbench, quick preset: {} instances of {}x{}, methods baseline, edf, cedf, bc, bcrl, "
      "oracle, "
      "{} solver seeds, {} s limit\n",
      preset.instances, preset.agents, preset.tasks, preset.runs, preset.timeLimitSeconds);
  runBench(bench);
  const std::string report = writeBenchReport(bench.outDir, bench.instancePaths, bench.methods);
  std::cout << "\n"
            << readFile((dir / "bench" / "summary.md").string()) << "\nreport:   " << report
            << "\n";
}

}  // namespace

Command addDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "end to end on a default 10 x 20 site: plan, heuristics, learned policies, MILP cold and "
      "warm, pictures, then the quick-preset experiment");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--seed", o->seed, "instance seed")->capture_default_str();
  addRegistered(cmd, "time-limit", o->timeLimit, "per solve");
  cmd->add_flag("--no-bench", o->noBench, "skip the quick-preset experiment at the end");
  addRegistered(cmd, "jobs", o->jobs, "of the bench (default: one per core)");
  return [o] {
    installInterruptHandlers();
    const fs::path dir(o->out);
    GeneratorParams params;  // the paper's size: 10 agents x 20 tasks
    const GeneratedInstance generated = generateWithWitness(params, o->seed);
    const Instance& instance = generated.instance;
    const std::string instancePath = (dir / "instance.json").string();
    writeInstance(instancePath, instance, &generated.witness);
    std::cout << describeInstance(instance, &generated.witness) << "\n";
    renderInstance(instance, (dir / "site.png").string(), {});
    renderInstance(instance, (dir / "site.svg").string(), {});
    demoMethods(*o, instance, dir);
    std::cout << fmt::format(
        "\ninstance: {}\npicture:  {} (site), {} (MILP schedule with Gantt chart)\n", instancePath,
        (dir / "site.png").string(), (dir / "schedule.png").string());
    if (o->noBench) return 0;
    demoBench(*o, dir);
    return interruptRequested() ? interruptExitCode() : 0;
  };
}

}  // namespace headstart::cli

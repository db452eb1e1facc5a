// bench: the experiment, on generated or given instances.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "headstart/bench/bench.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "options.hpp"

namespace headstart::cli {

namespace fs = std::filesystem;

namespace {
std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}
}  // namespace

Command addBench(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench", "run the warm-start experiment: methods x instances x solver seeds");
  struct Opts {
    std::string instances, out, methods = "baseline,edf,cedf,oracle", formulations = "strong",
                                planner = "visibility", preset;
    int generate = 0;
    std::uint64_t seed = 1;
    GeneratorParams params;
    BenchOptions bench;
  };
  auto o = std::make_shared<Opts>();
  auto* group = cmd->add_option_group("instances", "where the instances come from");
  group->add_option("--instances", o->instances, "folder of instance files (*.json)");
  group->add_option("--generate", o->generate, "generate this many instances into OUT/instances")
      ->check(CLI::Range(1, 100000));
  group->require_option(0, 1);
  cmd->add_option("--preset", o->preset,
                  "quick: 4 instances of 10x20, 2 seeds, 30 s (a few minutes on 2 cores); "
                  "paper: 100 instances of 10x20, 10 seeds, 120 s (the paper's experiment); "
                  "scale: 10 instances of 20x100, 1 seed, 120 s, primal gaps at fixed times. "
                  "Options given explicitly override the preset")
      ->check(CLI::IsMember({"quick", "paper", "scale"}));
  addGeneratorOptions(cmd, o->params);
  cmd->add_option("--seed", o->seed, "seed of the first generated instance")->capture_default_str();
  cmd->add_option("--methods", o->methods,
                  "comma-separated: baseline (cold), oracle (best known solution), edf, cedf; "
                  "add :assignment for an assignment-only start (e.g. cedf:assignment)")
      ->capture_default_str();
  cmd->add_option("--formulations", o->formulations, "comma-separated: paper, strong")
      ->capture_default_str();
  cmd->add_option("--solver", o->bench.solver, "cbc or glpk")
      ->check(CLI::IsMember({"cbc", "glpk"}))
      ->capture_default_str();
  cmd->add_option("--runs", o->bench.runs, "solver seeds per instance and method")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--time-limit", o->bench.timeLimitSeconds, "solver time limit per run, seconds")
      ->check(CLI::Range(0.1, 1e6))
      ->capture_default_str();
  cmd->add_option("--oracle-time-limit", o->bench.oracleTimeLimitSeconds,
                  "time limit of the reference solve that finds the best known solution")
      ->check(CLI::Range(0.1, 1e6))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder: runs.jsonl, summary.md, summary.json")
      ->required();
  return [o, cmd] {
    installInterruptHandlers();
    BenchOptions& b = o->bench;
    if (!o->preset.empty()) {
      auto unset = [&](const char* name) { return cmd->count(name) == 0; };
      const BenchPreset p = *benchPreset(o->preset);
      if (unset("--generate") && o->instances.empty()) o->generate = p.instances;
      if (unset("--agents")) o->params.numAgents = p.agents;
      if (unset("--tasks")) o->params.numTasks = p.tasks;
      if (unset("--runs")) b.runs = p.runs;
      if (unset("--time-limit")) b.timeLimitSeconds = p.timeLimitSeconds;
      if (unset("--oracle-time-limit")) b.oracleTimeLimitSeconds = p.oracleTimeLimitSeconds;
    }
    if (o->generate == 0 && o->instances.empty())
      throw InputError("bench: give --instances DIR, --generate N or --preset NAME");
    b.outDir = o->out;
    for (const auto& m : splitList(o->methods)) {
      const auto method = parseBenchMethod(m);
      if (!method) throw InputError("--methods: unknown method \"" + m + "\"");
      b.methods.push_back(*method);
    }
    b.formulations.clear();
    for (const auto& f : splitList(o->formulations)) {
      const auto form = formulationFromString(f);
      if (!form)
        throw InputError("--formulations: unknown formulation \"" + f + "\" (paper, strong)");
      b.formulations.push_back(*form);
    }
    if (o->generate > 0) {
      o->params.validate();
      const fs::path dir = fs::path(o->out) / "instances";
      for (int n = 0; n < o->generate; ++n) {
        const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(n);
        const std::string path = (dir / fmt::format("site-{}.json", seed)).string();
        if (!fs::exists(path)) writeInstance(path, generateInstance(o->params, seed));
        b.instancePaths.push_back(path);
      }
    } else {
      if (!fs::is_directory(o->instances))
        throw InputError("--instances: " + o->instances + " is not a folder");
      for (const auto& e : fs::directory_iterator(o->instances))
        if (e.path().extension() == ".json") b.instancePaths.push_back(e.path().string());
      std::sort(b.instancePaths.begin(), b.instancePaths.end());
      if (b.instancePaths.empty())
        throw InputError("--instances: no .json files in " + o->instances);
    }
    const int ran = runBench(b);
    if (parallelRank() != 0) return interruptRequested() ? 130 : 0;  // rank 0 reports
    const std::string report = writeBenchReport(o->out, b.instancePaths.front(), b.methods);
    std::cout << readFile((fs::path(o->out) / "summary.md").string())
              << fmt::format("\n{} runs done now; report: {}\n", ran, report);
    return interruptRequested() ? 130 : 0;
  };
}

}  // namespace headstart::cli

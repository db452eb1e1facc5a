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
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "options.hpp"

namespace headstart::cli {

namespace fs = std::filesystem;

Command addBench(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench", "run the warm-start experiment: methods x instances x solver seeds");
  struct Opts {
    std::string out, methods = "baseline,edf,cedf,oracle", formulations = "strong", preset;
    InstanceSource source;
    std::vector<std::string> models;
    BenchOptions bench;
  };
  auto o = std::make_shared<Opts>();
  addInstanceSourceOptions(cmd, o->source);
  cmd->add_option("--preset", o->preset,
                  "quick: 4 instances of 10x20, 2 seeds, 30 s, the paper's methods with the "
                  "learned starts (a few minutes on 2 cores); "
                  "paper: 100 instances of 10x20, 10 seeds, 120 s, the paper's methods (its "
                  "experiment); paper-small: the same on 10 instances and 2 seeds (about 20 "
                  "minutes with --jobs 2; docs/paper.md); "
                  "scale: 10 instances of 20x100, 1 seed, 120 s, primal gaps at fixed times; "
                  "feasibility: 10 tight sites (--family tight) of 20x100, 60 s, auto, "
                  "cedf+lns and bcrl+lns, the share scheduled within 10 s and 60 s. "
                  "Options given explicitly override the preset")
      ->check(CLI::IsMember(benchPresetNames()));
  cmd->add_option("--methods", o->methods,
                  "comma-separated: baseline (cold), oracle (best known solution), " +
                      joinNames(methodNames(MethodKind::Constructive)) +
                      " (a constructive method's start); START+repair (the start made feasible by "
                      "sub-MILPs) and START+lns (repaired, then --head-start-time s of "
                      "large-neighbourhood search) before the proof, e.g. bcrl+lns; "
                      "START@N (cedf, bc, bcrl) for the best of N rollouts whatever "
                      "--policy-rollouts (e.g. cedf@1024+lns); auto (solve's default, the "
                      "recommended method: its own start and plan, docs/search.md); "
                      "add :assignment for an assignment-only start (e.g. cedf:assignment)")
      ->capture_default_str();
  cmd->add_option("--model", o->models,
                  "NAME=FILE: the model file of a learned method (bc, bcrl) instead of the shipped "
                  "one; repeatable");
  addRegistered(cmd, "jobs", o->bench.jobs,
                "each runs its share of the runs with a one-thread solver (runs side by side "
                "compete for the machine: keep 1 for timings)");
  // The stages' options (the same as solve's, with the folder's defaults: docs/options.md)
  // and the time limits, from the registry.
  addOptionSet(cmd, benchOptionSet(), o->bench,
               {{"hand-off", "a method's +local turns local on for that method"},
                {"proof-bounds", "a method's +bounds turns it on for that method"},
                {"proof-branching", "a method's +prio or +lprio sets it for that method"},
                {"trust-region", "a method's +pas runs it (bcrl when none is set here)"},
                {"policy-rollouts", "seeded by the run's seed; a method's @N overrides it"},
                {"head-start-time", "START+lns methods (counted in their time)"}});
  cmd->add_option("--formulations", o->formulations, "comma-separated: paper, strong")
      ->capture_default_str();
  addRegistered(cmd, "solver", o->bench.solver);
  cmd->add_option("--runs", o->bench.runs, "solver seeds per instance and method")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder: runs.jsonl, summary.md, summary.json")
      ->required();
  return [o, cmd] {
    installInterruptHandlers();
    BenchOptions& b = o->bench;
    if (!o->preset.empty()) {
      auto unset = [&](const char* name) { return cmd->count(name) == 0; };
      const BenchPreset p = *benchPreset(o->preset);
      if (unset("--generate") && o->source.dir.empty()) o->source.generate = p.instances;
      if (unset("--agents")) o->source.params.numAgents = p.agents;
      if (unset("--tasks")) o->source.params.numTasks = p.tasks;
      if (unset("--runs")) b.runs = p.runs;
      if (unset("--time-limit")) b.timeLimitSeconds = p.timeLimitSeconds;
      if (unset("--oracle-time-limit")) b.oracleTimeLimitSeconds = p.oracleTimeLimitSeconds;
      if (unset("--methods") && !p.methods.empty()) o->methods = p.methods;
      if (unset("--family") && !p.family.empty()) {
        // The family's knobs, each given on the command line kept.
        GeneratorParams& g = o->source.params;
        const GeneratorParams given = g;
        applySiteFamily(g, p.family);
        if (!unset("--release-slack")) g.releaseSlack = given.releaseSlack;
        if (!unset("--deadline-slack")) g.deadlineSlack = given.deadlineSlack;
        if (!unset("--precedence-density")) g.precedenceDensity = given.precedenceDensity;
        if (!unset("--skill-probability")) g.skillProbability = given.skillProbability;
      }
    }
    if (o->source.generate == 0 && o->source.dir.empty())
      throw InputError("bench: give --instances DIR, --generate N or --preset NAME");
    if (o->out == "-")
      throw InputError(
          "--out: - is standard output, but bench writes a folder (runs.jsonl, "
          "summary.md, the report): name a folder");
    requireWritableOutput(o->out, "--out", true);
    b.outDir = o->out;
    for (const auto& m : splitList(o->methods)) {
      const auto method = parseBenchMethod(m);
      if (!method) throw InputError("--methods: unknown method \"" + m + "\"");
      for (const auto& other : b.methods)
        if (other.label() == method->label())
          throw InputError("--methods: \"" + m + "\" is named twice");
      b.methods.push_back(*method);
    }
    b.models = parseModelOptions(o->models);
    b.formulations.clear();
    for (const auto& f : splitList(o->formulations)) {
      const auto form = formulationFromString(f);
      if (!form)
        throw InputError("--formulations: unknown formulation \"" + f + "\" (paper, strong)");
      b.formulations.push_back(*form);
    }
    b.instancePaths = resolveInstances(o->source, o->out);
    if (o->source.generate > 0) {
      b.settings["generator"] = o->source.params.toJson();
      b.settings["generator_seed"] = o->source.seed;
    }
    const int ran = runBench(b);
    if (parallelRank() != 0)
      return interruptRequested() ? interruptExitCode() : 0;  // rank 0 reports
    const std::string report = writeBenchReport(o->out, b.instancePaths, b.methods, b.models);
    std::cout << readFile((fs::path(o->out) / "summary.md").string())
              << fmt::format("\n{} runs done now; report: {}\n", ran, report);
    return interruptRequested() ? interruptExitCode() : 0;
  };
}

}  // namespace headstart::cli

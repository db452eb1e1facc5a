// The parallel LNS against the sequential one, paired: on each instance (generated from
// --seed), from the same repaired cEDF start, LNS with one worker and with --threads workers
// for --seconds each, in alternating order; per run the sub-MILPs solved per second and the
// primal integral over the run (gap to the better final makespan of the pair, as bench's
// primal_integral). Prints one JSON line per pair and a summary (median and quartiles of the
// ratios, with the commit, the CPU and the seeds). Not a Google Benchmark: its unit is a
// whole search of a fixed wall-clock budget, not a repeated call.
//   headstart_bench_lns_threads --agents 20 --tasks 100 --instances 10 --seconds 60
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>
#include <vector>

#include "headstart/bench/bench.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/core/stats.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/search/lns.hpp"

using namespace headstart;
using nlohmann::json;

namespace {

struct Run {
  LnsResult lns;
  std::vector<std::pair<double, double>> incumbents;  // (seconds, makespan), from the start
};

Run search(const Instance& inst, const Schedule& start, int workers, double seconds,
           std::uint64_t seed) {
  LnsOptions o;
  o.workers = workers;
  o.timeLimitSeconds = seconds;
  o.seed = seed;
  Run run;
  run.lns = improveByLns(inst, start, o);
  run.incumbents.push_back({0.0, run.lns.startMakespan});
  for (const auto& e : run.lns.trajectory) run.incumbents.push_back({e.seconds, e.objective});
  return run;
}

json quartiles(const std::vector<double>& v) {
  return {{"median", median(v)},
          {"q1", quantile(v, 0.25)},
          {"q3", quantile(v, 0.75)},
          {"min", v.empty() ? 0.0 : *std::min_element(v.begin(), v.end())},
          {"max", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("parallel LNS (--threads workers) against one worker, paired, per instance");
  int agents = 20, tasks = 100, instances = 10, threads = 2, repeats = 1, firstLnsSeed = 1;
  double seconds = 60.0;
  std::uint64_t seed = 930000;
  app.add_option("--agents", agents)->capture_default_str();
  app.add_option("--tasks", tasks)->capture_default_str();
  app.add_option("--instances", instances, "instances, seeds --seed, --seed + 1, ...")
      ->capture_default_str();
  app.add_option("--seed", seed)->capture_default_str();
  app.add_option("--seconds", seconds, "each search's budget")->capture_default_str();
  app.add_option("--threads", threads, "workers of the parallel run")->capture_default_str();
  app.add_option("--repeats", repeats, "LNS seeds per instance (--first-lns-seed, the next, ...)")
      ->capture_default_str();
  app.add_option("--first-lns-seed", firstLnsSeed, "the first LNS seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  std::vector<double> throughput, integral, finalRatio;
  for (int i = 0; i < instances; ++i) {
    GeneratorParams p;
    p.numAgents = agents;
    p.numTasks = tasks;
    const Instance inst = generateInstance(p, seed + static_cast<std::uint64_t>(i));
    RepairOptions ro;
    ro.timeLimitSeconds = 120;
    const RepairResult rep = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst), ro);
    if (!rep.schedule) {
      std::cout << json{{"instance_seed", seed + i}, {"skipped", rep.message}}.dump() << "\n";
      continue;
    }
    for (int r = firstLnsSeed; r < firstLnsSeed + repeats; ++r) {
      const bool oneFirst = (i + r) % 2 == 0;
      Run one, many;
      if (oneFirst) one = search(inst, *rep.schedule, 1, seconds, r);
      many = search(inst, *rep.schedule, threads, seconds, r);
      if (!oneFirst) one = search(inst, *rep.schedule, 1, seconds, r);
      const double best = std::min(one.lns.makespan, many.lns.makespan);
      const double pi1 = primalIntegral(one.incumbents, best, seconds);
      const double piN = primalIntegral(many.incumbents, best, seconds);
      const double rate1 = static_cast<double>(one.lns.iterations) / one.lns.seconds;
      const double rateN = static_cast<double>(many.lns.iterations) / many.lns.seconds;
      throughput.push_back(rateN / rate1);
      if (pi1 > 0) integral.push_back(piN / pi1);
      finalRatio.push_back(many.lns.makespan / one.lns.makespan);
      std::cout << json{{"instance_seed", seed + i},
                        {"lns_seed", r},
                        {"start_makespan", one.lns.startMakespan},
                        {"one",
                         {{"makespan", one.lns.makespan},
                          {"sub_milps", one.lns.iterations},
                          {"seconds", one.lns.seconds},
                          {"primal_integral", pi1}}},
                        {"threads",
                         {{"workers", threads},
                          {"makespan", many.lns.makespan},
                          {"sub_milps", many.lns.iterations},
                          {"seconds", many.lns.seconds},
                          {"primal_integral", piN}}}}
                       .dump()
                << std::endl;
    }
  }
  const RunProvenance prov = runProvenance();
  std::cout << json{{"summary",
                     {{"size", fmt::format("{} x {}", agents, tasks)},
                      {"instances", instances},
                      {"first_seed", seed},
                      {"repeats", repeats},
                      {"first_lns_seed", firstLnsSeed},
                      {"seconds", seconds},
                      {"threads", threads},
                      {"pairs", throughput.size()},
                      {"throughput_ratio", quartiles(throughput)},
                      {"primal_integral_ratio", quartiles(integral)},
                      {"pairs_with_a_positive_integral", integral.size()},
                      {"final_makespan_ratio", quartiles(finalRatio)},
                      {"commit", prov.commit},
                      {"cpu", prov.cpu},
                      {"cores", prov.cores}}}}
                   .dump(2)
            << std::endl;
  return 0;
}

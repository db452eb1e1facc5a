// Planner benchmark: time to plan all pairs (Google Benchmark, setup outside the timed loop)
// at 10 x 20 and 20 x 100 for both planners, then the roadmap's path length over the exact
// length on the same sites (median, 95th percentile, maximum), with commit, seed and CPU.
#include <benchmark/benchmark.h>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <map>

#include "headstart/core/provenance.hpp"
#include "headstart/core/stats.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/motion/planner.hpp"

using namespace headstart;

namespace {

constexpr int kSites = 5;  // sites per size; seeds 1..kSites

Instance bareSite(int agents, int tasks, std::uint64_t seed) {
  GeneratorParams p;
  p.numAgents = agents;
  p.numTasks = tasks;
  InstanceData d = generateInstance(p, seed).data();
  d.travel.reset();
  return Instance(d);
}

const std::vector<Instance>& sites(int agents, int tasks) {
  static std::map<std::pair<int, int>, std::vector<Instance>> cache;
  auto& v = cache[{agents, tasks}];
  if (v.empty())
    for (int s = 1; s <= kSites; ++s) v.push_back(bareSite(agents, tasks, s));
  return v;
}

PlannerOptions options(PlannerKind kind) {
  PlannerOptions o;
  o.kind = kind;
  o.seed = 1;
  o.storePaths = PlannerOptions::StorePaths::Always;
  return o;
}

void planAllPairs(benchmark::State& state, PlannerKind kind, int agents, int tasks) {
  const auto& v = sites(agents, tasks);
  std::size_t n = 0;
  for (auto _ : state) {
    Instance planned = planInstance(v[n++ % v.size()], options(kind));
    benchmark::DoNotOptimize(planned);
  }
  state.counters["pairs"] = static_cast<double>((agents + tasks) * tasks);
}

BENCHMARK_CAPTURE(planAllPairs, visibility_10x20, PlannerKind::Visibility, 10, 20)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(planAllPairs, roadmap_10x20, PlannerKind::Roadmap, 10, 20)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(planAllPairs, visibility_20x100, PlannerKind::Visibility, 20, 100)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(planAllPairs, roadmap_20x100, PlannerKind::Roadmap, 20, 100)
    ->Unit(benchmark::kMillisecond);

void lengthRatios(int agents, int tasks) {
  std::vector<double> ratios;
  for (const Instance& site : sites(agents, tasks)) {
    const Instance exact = planInstance(site, options(PlannerKind::Visibility));
    const Instance sampled = planInstance(site, options(PlannerKind::Roadmap));
    for (int i = 0; i < site.numAgents(); ++i)
      for (int k = 0; k < site.numTasks(); ++k) {
        if (exact.travelFromStart(i, k) > 0)
          ratios.push_back(sampled.travelFromStart(i, k) / exact.travelFromStart(i, k));
        for (int j = k + 1; j < site.numTasks(); ++j)
          if (exact.travelDistanceBetween(i, k, j) > 0)
            ratios.push_back(sampled.travelDistanceBetween(i, k, j) /
                             exact.travelDistanceBetween(i, k, j));
      }
  }
  fmt::print("| {}x{} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} |\n", agents, tasks, ratios.size(),
             quantile(ratios, 0.5), quantile(ratios, 0.95), quantile(ratios, 1.0),
             *std::min_element(ratios.begin(), ratios.end()));
}

}  // namespace

int main(int argc, char** argv) {
  const RunProvenance p = runProvenance();
  benchmark::AddCustomContext("commit", p.commit);
  benchmark::AddCustomContext("host", p.host);
  benchmark::AddCustomContext("sites", fmt::format("seeds 1..{} per size, roadmap seed 1", kSites));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  fmt::print(
      "\nRoadmap (PRM*, {} milestones, shortcut) path length / exact (visibility) length,\n"
      "all agent-start-to-task and task-to-task pairs of {} sites per size\n"
      "commit {}, CPU {}\n\n",
      PlannerOptions{}.roadmapMilestones, kSites, p.commit, p.cpu);
  fmt::print("| size | pairs | median | p95 | max | min |\n|---|---|---|---|---|---|\n");
  lengthRatios(10, 20);
  lengthRatios(20, 100);
  return 0;
}

// MILP engines on the search's small sub-MILPs: one LNS-sized neighbourhood of a 20 x 100
// instance (12 tasks freed from a repaired cEDF schedule, the rest fixed, the schedule as the
// MIP start), solved by CBC as the LNS solves it (in this process, preprocessing and cuts
// off) and by HiGHS (a Node worker per solve). The counter `outside_s` is the time per solve
// outside HiGHS's own run (the worker's start, the model's transfer, its exit): what a
// persistent worker would save at most; `engine_s` HiGHS's run itself.
//   headstart_bench_engines [--seed N] [google benchmark flags]
#include <benchmark/benchmark.h>

#include "bench_args.hpp"

#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "headstart/gen/generator.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/search/subproblem.hpp"
#include "headstart/world/schedule.hpp"

using namespace headstart;

namespace {

struct Neighbourhood {
  MilpModel model;
  MilpStart start;
};

Neighbourhood makeNeighbourhood(const Instance& inst, std::uint64_t seed) {
  MethodContext ctx;
  ctx.timeLimitSeconds = 30;
  ctx.startMethod = "cedf";
  const MethodResult repaired = runMethod("repair", inst, ctx);
  if (!repaired.schedule) throw std::runtime_error("repair found no schedule: " + repaired.message);
  std::vector<char> freed(inst.numTasks(), 0);
  std::mt19937_64 rng(seed);
  for (int k = 0; k < 12;) {
    const auto t = static_cast<std::size_t>(rng() % freed.size());
    if (!freed[t]) freed[t] = 1, ++k;
  }
  // The fixed tasks in the schedule's order; the freed ones are the sub-MILP's to place.
  auto base = agentSequences(*repaired.schedule, inst.numAgents());
  for (auto& seq : base) std::erase_if(seq, [&](int t) { return freed[t] != 0; });
  const SubproblemMilp milp(inst, base, freed, {}, 1e-4, 0.0, 0.0,
                            2.0 * makespan(*repaired.schedule) + 1.0);
  Neighbourhood n{milp.model(), {}};
  const std::vector<double> x = milp.valuesOf(*repaired.schedule);
  for (std::size_t c = 0; c < x.size(); ++c) n.start.push_back({static_cast<int>(c), x[c]});
  return n;
}

void solveWith(benchmark::State& state, const Neighbourhood* n, const char* engine) {
  if (std::string(engine) == "highs" && !highsUnavailable().empty()) {
    state.SkipWithError(highsUnavailable().c_str());
    return;
  }
  SolverOptions so;
  so.timeLimitSeconds = 10;
  so.threads = 1;
  so.preprocess = false;
  so.cbcArguments = {"-cuts", "off"};
  // CBC in this process, as the LNS's sub-MILPs run (SubproblemOptions::isolate is off);
  // HiGHS in its worker, the only way it runs.
  const auto solver = makeSolver(engine, false);
  double startup = 0.0, total = 0.0;
  for (auto _ : state) {
    const SolveResult r = solver->solve(n->model, so, &n->start);
    if (r.solution.empty())
      state.SkipWithError((std::string("no solution: ") + toString(r.status) + " " + r.message +
                           " (start of " + std::to_string(n->start.size()) + " values)")
                              .c_str());
    startup += r.startupSeconds;
    total += r.seconds;
  }
  state.counters["outside_s"] = benchmark::Counter(startup, benchmark::Counter::kAvgIterations);
  state.counters["engine_s"] =
      benchmark::Counter(total - startup, benchmark::Counter::kAvgIterations);
  state.counters["columns"] = static_cast<double>(n->model.columns.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  const std::uint64_t seed = benchargs::takeSeed(argc, argv, rest, 930000);
  GeneratorParams p;
  p.numAgents = 20;
  p.numTasks = 100;
  const Instance inst = generateInstance(p, seed);
  static const Neighbourhood n = makeNeighbourhood(inst, seed);
  for (const char* engine : {"cbc", "highs"})
    benchmark::RegisterBenchmark((std::string("SubMilp/") + engine).c_str(), solveWith, &n, engine)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  int count = static_cast<int>(rest.size());
  benchmark::Initialize(&count, rest.data());
  benchmark::AddCustomContext("instance_seed", std::to_string(seed));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

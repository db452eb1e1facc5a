// What the keeper of the parallel LNS's one incumbent does for each answer (docs/search.md,
// "How it scales past two"), timed per size: the validator's check of an offered schedule,
// and a schedule's round trip through the byte format of jobs, answers and updates (an
// answer is decoded, the next job and the update to the other workers are encoded). The
// keeper saturates when workers x (this time) reaches one job's time.
//   headstart_bench_keeper [--seed N] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "bench_args.hpp"
#include "headstart/core/bytes.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;

namespace {

struct Size {
  int agents;
  int tasks;
};
constexpr Size kSizes[] = {{20, 100}, {50, 500}, {100, 1000}};

void validate(benchmark::State& state, const GeneratedInstance* g) {
  for (auto _ : state) {
    const ValidationReport v = validateSchedule(g->instance, g->witness);
    if (!v.feasible) state.SkipWithError("the witness is not feasible");
    benchmark::DoNotOptimize(v);
  }
}

void roundTrip(benchmark::State& state, const GeneratedInstance* g) {
  for (auto _ : state) {
    ByteWriter w;
    w.put(g->witness.tasks);
    ByteReader r(w.bytes);
    std::vector<ScheduledTask> back;
    r.get(back);
    if (back.size() != g->witness.tasks.size()) state.SkipWithError("round trip lost tasks");
    benchmark::DoNotOptimize(back);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  const std::uint64_t seed = benchargs::takeSeed(argc, argv, rest, 950000);
  static std::vector<GeneratedInstance> made;
  made.reserve(std::size(kSizes));
  for (const Size& s : kSizes) {
    GeneratorParams p;
    p.numAgents = s.agents;
    p.numTasks = s.tasks;
    made.push_back(generateWithWitness(p, seed));
  }
  for (std::size_t i = 0; i < made.size(); ++i) {
    const std::string size =
        std::to_string(kSizes[i].agents) + "x" + std::to_string(kSizes[i].tasks);
    benchmark::RegisterBenchmark(("Keeper/validate/" + size).c_str(), validate, &made[i])
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Keeper/round_trip/" + size).c_str(), roundTrip, &made[i])
        ->Unit(benchmark::kMicrosecond);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

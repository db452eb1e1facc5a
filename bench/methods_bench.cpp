// Method benchmark: one call of a registered method on a 10 x 20 instance (Google Benchmark,
// the instance made outside the timed loop), as the Python bindings' overhead benchmark
// (bench/python_overhead.py) makes the same calls from Python beside it.
//   headstart_bench_methods [--seed N] [google benchmark flags]
#include <benchmark/benchmark.h>

#include "bench_args.hpp"

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "headstart/gen/generator.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"

using namespace headstart;

namespace {

// The calls measured: name, method, start method, LNS iterations. The same list is in
// bench/python_overhead.py.
struct Call {
  const char* label;
  const char* method;
  const char* start;
  long long lnsIterations;
};
constexpr Call kCalls[] = {
    {"cedf", "cedf", "", 0},
    {"bcrl", "bcrl", "", 0},
    {"repair_edf", "repair", "edf", 0},
    {"lns_cedf_30", "lns", "cedf", 30},
    {"milp", "milp", "", 0},
};

void runCall(benchmark::State& state, const Instance* inst, Call call) {
  MethodContext ctx;
  ctx.timeLimitSeconds = 60;
  ctx.startMethod = call.start;
  ctx.lns.iterations = call.lnsIterations;
  for (auto _ : state) {
    MethodResult r = runMethod(call.method, *inst, ctx);
    benchmark::DoNotOptimize(r);
    if (!r.schedule) state.SkipWithError(("no schedule: " + r.message).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  const std::uint64_t seed = benchargs::takeSeed(argc, argv, rest, 3);
  GeneratorParams p;
  p.numAgents = 10;
  p.numTasks = 20;
  static const Instance inst = generateInstance(p, seed);
  setTorchThreads(1);
  for (const Call& c : kCalls) {
    if (std::string(c.method) == "bcrl" && torchVersion() == "no libtorch") continue;
    benchmark::RegisterBenchmark(c.label, runCall, &inst, c)->Unit(benchmark::kMillisecond);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::AddCustomContext("instance_seed", std::to_string(seed));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

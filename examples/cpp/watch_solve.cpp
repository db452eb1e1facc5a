// Watch a solve and stop it: generate a 10 x 20 site, run the LNS head start and the proof
// (lns+milp from constraint-aware EDF), print every new incumbent as it comes, and stop as
// soon as one is within 1% of the makespan lower bound (the incumbent callback returns
// false). Then validate the answer with the independent validator.
//   watch_solve [SEED]
#include <cstdio>
#include <cstdlib>

#include "headstart/gen/generator.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/schedule/validator.hpp"

int main(int argc, char** argv) {
  using namespace headstart;
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 3;
  GeneratorParams params;
  params.numAgents = 10;
  params.numTasks = 20;
  const Instance site = generateInstance(params, seed);
  const double bound = makespanLowerBound(site);
  std::printf("%s: %d agents, %d tasks, makespan lower bound %.2f s\n", site.name().c_str(),
              site.numAgents(), site.numTasks(), bound);

  MethodContext ctx;
  ctx.timeLimitSeconds = 60;
  ctx.startMethod = "cedf";
  ctx.onIncumbent = [bound](double seconds, double makespan) {
    std::printf("%7.2f s  incumbent %.2f s (%.2f%% above the bound)\n", seconds, makespan,
                100 * (makespan - bound) / makespan);
    return (makespan - bound) / makespan > 0.01;  // false: good enough, stop
  };
  const MethodResult r = runMethod("lns+milp", site, ctx);
  const ValidationReport v = validateSchedule(site, *r.schedule);
  std::printf("%s (%s) after %.2f s: makespan %.2f s, validator: %s\n", toString(r.status),
              toString(r.stopReason), r.seconds, v.makespan,
              v.feasible ? "feasible" : "INFEASIBLE");
  return v.feasible ? 0 : 1;
}

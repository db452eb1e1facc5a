// CP-SAT as an engine (its own scheduling model, in headstart's worker process headstart-cpsat):
// it agrees with CBC and a brute force on seeded small instances in both objectives, its bound
// never passes CBC's optimum, a feasible start is its first incumbent, an instance CBC proves
// infeasible gets no schedule, a one-second limit ends within the grace, a killed worker is an
// error naming the signal, a missing worker says what to install before any work, and a tight
// 20 x 100 site of the kind the MILP engines found nothing on in 30 s is scheduled. Skipped, with
// the reason, where OR-Tools is not installed (make deps installs it; CI runs these).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "brute_force.hpp"
#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;
using ::testing::HasSubstr;

namespace {

#define REQUIRE_CPSAT()                                               \
  do {                                                                \
    if (const std::string why = cpsatUnavailable(); !why.empty()) {   \
      GTEST_SKIP() << "CP-SAT is not installed here (" << why << ")"; \
    }                                                                 \
  } while (0)

using headstart::test::milpOptions;

using headstart::test::ScopedEnv;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The instance with every third task's deadline pulled in to its release plus its fastest
// duration and a little: some tasks must be late (for the on-time objective).
Instance withNarrowDeadlines(const Instance& inst) {
  InstanceData d = inst.data();
  for (int k = 0; k < inst.numTasks(); k += 3)
    d.tasks[k].deadlineSeconds = d.tasks[k].releaseSeconds + inst.fastestDuration(k) + 0.5;
  d.bestEffort = true;
  return Instance(std::move(d));
}

int lateTasks(const Instance& inst, const Schedule& s) {
  int late = 0;
  for (int k = 0; k < inst.numTasks(); ++k)
    late += s.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6;
  return late;
}

}  // namespace

// Differential: CP-SAT, CBC and (at 3 x 5) a brute force on the makespan; CBC on the on-time
// objective (late tasks first, then the makespan). CP-SAT's model is a restriction at its
// time resolution (1e-4 s here), so its makespan may pass the optimum by what rounding adds
// along a chain, never fall below it, and its bound never passes it.
TEST(CpSat, AgreesWithCbcAndBruteForceInBothObjectives) {
  REQUIRE_CPSAT();
  const int count = headstart::test::seeds(8, 4), tiny = count / 2;
  for (int seed = 0; seed < count; ++seed) {
    GeneratorParams p =
        seed < tiny ? headstart::test::paramsOfSize(3, 5) : headstart::test::paramsOfSize(5, 10);
    p.numObstacles = 3;
    p.precedenceDensity = 0.3;
    const Instance inst = generateInstance(p, static_cast<std::uint64_t>(700 + seed));
    const auto cbc = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
    const auto cp = solveSchedulingMilp(inst, milpOptions("cpsat", Formulation::Strong));
    ASSERT_EQ(cbc.solve.status, SolveStatus::Optimal) << seed;
    ASSERT_TRUE(cp.schedule) << seed << ": " << toString(cp.solve.status) << " "
                             << cp.solve.message;
    EXPECT_TRUE(validateSchedule(inst, *cp.schedule).feasible) << seed;
    const double slack = (2.0 * inst.numTasks() + 1.0) * 1e-4 + 1e-6;
    EXPECT_GE(cp.solve.objective, cbc.solve.objective - 1e-6) << seed;
    EXPECT_LE(cp.solve.objective, cbc.solve.objective + slack) << seed;
    EXPECT_LE(cp.solve.bound, cbc.solve.objective + 1e-6) << seed;
    EXPECT_NEAR(cp.solve.objective, makespan(*cp.schedule), 1e-9);
    if (p.numTasks == 5) {
      EXPECT_NEAR(cp.solve.objective, headstart::test::bruteForceMakespan(inst), slack) << seed;
    }
    // On time: the same number of late tasks as CBC's proven optimum, a makespan close to it.
    const Instance narrow = withNarrowDeadlines(inst);
    MilpSolveOptions o = milpOptions("cbc", Formulation::Strong);
    o.objective = MilpObjective::OnTime;
    const auto cbcLate = solveSchedulingMilp(narrow, o);
    o.solver = "cpsat";
    const auto cpLate = solveSchedulingMilp(narrow, o);
    ASSERT_EQ(cbcLate.solve.status, SolveStatus::Optimal) << seed << ": " << cbcLate.solve.message;
    ASSERT_TRUE(cbcLate.schedule && cpLate.schedule) << seed << ": " << cpLate.solve.message;
    EXPECT_EQ(lateTasks(narrow, *cpLate.schedule), lateTasks(narrow, *cbcLate.schedule)) << seed;
    EXPECT_GE(lateTasks(narrow, *cpLate.schedule), 1) << seed;
    EXPECT_NEAR(cpLate.solve.objective, cbcLate.solve.objective, slack + 1e-6) << seed;
  }
}

// A feasible start (CBC's optimum) as a hint: CP-SAT's first incumbent is no worse than it;
// an assignment-only hint reaches the same optimum.
TEST(CpSat, AFeasibleHintIsItsFirstIncumbent) {
  REQUIRE_CPSAT();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(8, 16), 5);
  const auto cold = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
  ASSERT_TRUE(cold.schedule);
  for (const WarmStartMode mode : {WarmStartMode::Full, WarmStartMode::Assignment}) {
    const WarmStart ws{*cold.schedule, mode, "oracle"};
    const auto warm = solveSchedulingMilp(inst, milpOptions("cpsat", Formulation::Strong), &ws);
    ASSERT_TRUE(warm.schedule) << warm.solve.message;
    EXPECT_THAT(warm.solve.startNote, HasSubstr("hinted"));
    ASSERT_FALSE(warm.solve.trajectory.empty());
    const double slack = (2.0 * inst.numTasks() + 1.0) * 1e-4 + 1e-6;
    if (mode == WarmStartMode::Full) {
      EXPECT_LE(warm.solve.trajectory.front().objective, cold.solve.objective + slack);
    }
    EXPECT_NEAR(warm.solve.objective, cold.solve.objective, slack);
  }
}

// One agent, two tasks whose windows each fit one alone, never both: CBC proves it
// infeasible, CP-SAT finds no schedule.
TEST(CpSat, AnInstanceCbcProvesInfeasibleGetsNoSchedule) {
  REQUIRE_CPSAT();
  GeneratorParams p = headstart::test::paramsOfSize(1, 2);
  p.precedenceDensity = 0.0;
  p.skillProbability = 1.0;
  const Instance base = generateInstance(p, 11);
  InstanceData d = base.data();
  for (int k = 0; k < 2; ++k) {
    d.tasks[k].releaseSeconds = 0.0;
    const double reach = std::max(base.travelFromStart(0, 0), base.travelFromStart(0, 1));
    d.tasks[k].deadlineSeconds = reach + base.duration(0, k) + 0.1;
  }
  const Instance inst(std::move(d));
  const auto cbc = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
  ASSERT_EQ(cbc.solve.status, SolveStatus::Infeasible) << cbc.solve.message;
  const auto cp = solveSchedulingMilp(inst, milpOptions("cpsat", Formulation::Strong));
  EXPECT_FALSE(cp.schedule);
  EXPECT_TRUE(cp.solve.status == SolveStatus::Infeasible ||
              cp.solve.status == SolveStatus::NoSolution)
      << toString(cp.solve.status) << ": " << cp.solve.message;
}

// One second at 20 x 100: the solve ends within the budget's grace, with a validated
// schedule if it found one.
TEST(CpSat, ATimeLimitOfOneSecondEndsWithinTheGrace) {
  REQUIRE_CPSAT();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(20, 100), 930000);
  MilpSolveOptions o = milpOptions("cpsat", Formulation::Strong, 1.0);
  o.solverOptions.killAfterSeconds = 0.1 * budgetGraceSeconds(1.0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = solveSchedulingMilp(inst, o);
  const double wall = secondsSince(t0);
  EXPECT_NE(r.solve.status, SolveStatus::Error) << r.solve.message;
  EXPECT_LT(wall, 1.0 + budgetGraceSeconds(1.0) + r.buildSeconds)
      << "model built in " << r.buildSeconds << " s";
  if (r.schedule) {
    EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
  }
}

// The worker killed mid-solve: an error naming the signal, never a crash.
TEST(CpSat, AWorkerKilledMidSolveIsAnErrorNamingTheSignal) {
  REQUIRE_CPSAT();
  const auto dir =
      std::filesystem::temp_directory_path() / ("headstart-cpsat-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto wrapper = dir / "headstart-cpsat";
  {
    std::ofstream f(wrapper);
    f << "#!/bin/sh\n(sleep 1; kill -9 $$) &\nexec '" << cpsatWorkerPath() << "' \"$@\"\n";
  }
  std::filesystem::permissions(wrapper, std::filesystem::perms::owner_all);
  const ScopedEnv env("HEADSTART_CPSAT_WORKER", wrapper.string());
  const Instance inst = generateInstance(headstart::test::paramsOfSize(20, 100), 930001);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = solveSchedulingMilp(inst, milpOptions("cpsat", Formulation::Strong, 30.0));
  EXPECT_LT(secondsSince(t0), 20.0);
  EXPECT_EQ(r.solve.status, SolveStatus::Error);
  EXPECT_THAT(r.solve.message, HasSubstr("the CP-SAT worker ended without a result"));
  EXPECT_THAT(r.solve.message, HasSubstr("Killed"));
  std::filesystem::remove_all(dir);
}

// Without its worker: the error names what to set or install, and the methods refuse it as
// bad input before any work; the methods whose sub-problems are MILPs refuse cpsat.
TEST(CpSat, WithoutItsWorkerTheErrorNamesWhatToInstall) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(3, 5), 1);
  MethodContext ctx;
  ctx.milp.solver = "cpsat";
  ctx.timeLimitSeconds = 5;
  for (const char* method : {"lns", "auto", "lns+milp"}) {
    try {
      (void)runMethod(method, inst, ctx);
      ADD_FAILURE() << method << " accepted --solver cpsat";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("--method milp")) << method;
    }
  }
  const ScopedEnv env("HEADSTART_CPSAT_WORKER", "/nonexistent/headstart-cpsat");
  EXPECT_THAT(cpsatUnavailable(), HasSubstr("HEADSTART_CPSAT_WORKER=/nonexistent/headstart-cpsat"));
  const auto r = solveSchedulingMilp(inst, milpOptions("cpsat", Formulation::Strong));
  EXPECT_EQ(r.solve.status, SolveStatus::Error);
  EXPECT_THROW(runMethod("milp", inst, ctx), InputError);
}

// A tight 20 x 100 site (windows at 5% slack, 40% order density, half the skills; the
// generator's witness proves a schedule exists), of the kind on which issue 42 found no
// schedule by CBC, HiGHS or auto in 30 s (this instance was not run on them): CP-SAT
// schedules it (the test stops at its first schedule; the limit is far, so the verdict does
// not depend on the machine's speed).
TEST(CpSat, SchedulesATightSiteTheMilpEnginesDidNot) {
  REQUIRE_CPSAT();
  GeneratorParams p = headstart::test::paramsOfSize(20, 100);
  p.deadlineSlack = 0.05;
  p.releaseSlack = 0.05;
  p.precedenceDensity = 0.4;
  p.skillProbability = 0.5;
  const Instance inst = generateInstance(p, 22);
  MilpSolveOptions o = milpOptions("cpsat", Formulation::Strong, 300.0);
  // One worker and a fixed seed: CP-SAT's search is then the same on any machine, and the
  // limit (12 times the 25 s it took here) decides nothing.
  o.solverOptions.threads = 1;
  o.solverOptions.onIncumbent = [](const IncumbentEvent&) { return false; };
  const auto r = solveSchedulingMilp(inst, o);
  ASSERT_TRUE(r.schedule) << toString(r.solve.status) << ": " << r.solve.message;
  EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
}

namespace {

double totalLateness(const Instance& inst, const Schedule& s) {
  double late = 0.0;
  for (int k = 0; k < inst.numTasks(); ++k)
    late += std::max(0.0, s.tasks[k].finish - inst.task(k).deadlineSeconds);
  return late;
}

Instance tightSite(int agents, int tasks, std::uint64_t seed) {
  GeneratorParams p = headstart::test::paramsOfSize(agents, tasks);
  p.deadlineSlack = 0.05;
  p.releaseSlack = 0.05;
  p.precedenceDensity = 0.4;
  p.skillProbability = 0.5;
  return generateInstance(p, seed);
}

}  // namespace

// A sub-problem with soft deadlines from an infeasible start (cEDF's, late on a tight site),
// every task free, the start as the hint: CP-SAT's schedule is never later in total than
// the start, and no task finishes past its cap (the later of its deadline and its finish
// in the start).
TEST(CpSat, ASoftSubproblemIsNeverLaterThanItsHint) {
  REQUIRE_CPSAT();
  const Instance inst = tightSite(20, 100, 22);
  const Schedule start = ConstraintAwareEdfPolicy().schedule(inst);
  const double before = totalLateness(inst, start);
  ASSERT_GT(before, 0.0) << "the start should be late for this test to mean anything";
  CpSatSubproblem sub;
  sub.base.assign(static_cast<std::size_t>(inst.numAgents()), {});
  sub.lateWeight = 100.0;
  for (int k = 0; k < inst.numTasks(); ++k)
    sub.latestFinish.push_back(std::max(inst.task(k).deadlineSeconds, start.tasks[k].finish));
  SolverOptions so;
  so.timeLimitSeconds = 60.0;
  so.threads = 1;
  so.onIncumbent = [](const IncumbentEvent&) { return false; };
  const auto r = solveCpSatSubproblem(inst, sub, so, &start);
  ASSERT_TRUE(r.schedule) << toString(r.solve.status) << ": " << r.solve.message;
  EXPECT_LE(totalLateness(inst, *r.schedule), before + 1e-6);
  const double slack = (2.0 * inst.numTasks() + 1.0) * 1e-4 + 1e-6;
  for (int k = 0; k < inst.numTasks(); ++k)
    EXPECT_LE(r.schedule->tasks[k].finish, sub.latestFinish[k] + slack) << inst.task(k).id;
}

// A sub-problem with hard deadlines: six tasks of a feasible schedule (CBC's optimum) freed,
// the others fixed, the schedule its hint: CP-SAT returns a feasible schedule no longer than
// the hint (within what rounding adds), with every fixed task on its agent, in its order.
TEST(CpSat, ASubproblemKeepsItsFixedTasksOnTheirAgentsInOrder) {
  REQUIRE_CPSAT();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(6, 14), 9);
  const auto cbc = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
  ASSERT_TRUE(cbc.schedule);
  CpSatSubproblem sub;
  sub.base = agentSequences(*cbc.schedule, inst.numAgents());
  std::vector<char> freed(static_cast<std::size_t>(inst.numTasks()), 0);
  for (int k = 0; k < inst.numTasks(); k += 2) freed[static_cast<std::size_t>(k)] = k < 12;
  for (auto& seq : sub.base)
    seq.erase(std::remove_if(seq.begin(), seq.end(),
                             [&](int k) { return freed[static_cast<std::size_t>(k)] != 0; }),
              seq.end());
  SolverOptions so;
  so.timeLimitSeconds = 60.0;
  so.threads = 1;
  const auto r = solveCpSatSubproblem(inst, sub, so, &*cbc.schedule);
  ASSERT_TRUE(r.schedule) << toString(r.solve.status) << ": " << r.solve.message;
  EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
  EXPECT_LE(makespan(*r.schedule), makespan(*cbc.schedule) + (2.0 * inst.numTasks() + 1) * 1e-4);
  const auto after = agentSequences(*r.schedule, inst.numAgents());
  for (int i = 0; i < inst.numAgents(); ++i) {
    std::vector<int> kept;
    for (int k : after[static_cast<std::size_t>(i)])
      if (!freed[static_cast<std::size_t>(k)]) kept.push_back(k);
    EXPECT_EQ(kept, sub.base[static_cast<std::size_t>(i)]) << "agent " << i;
  }
}

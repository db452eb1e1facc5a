// The HiGHS backend (native HiGHS from the pinned highsbox wheel, in headstart's worker
// process headstart-highs): it agrees with CBC on the optimum, takes a start as its first
// incumbent, honours a cutoff, a time limit, a node limit and a callback's stop, survives its
// worker's death, and says what to install where the worker is missing. Skipped, with the
// reason, where HiGHS is not installed (make deps installs it; CI runs these).
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "brute_force.hpp"
#include "fixtures.hpp"
#include "headstart/bench/bench.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;
using ::testing::HasSubstr;

namespace {

#define REQUIRE_HIGHS()                                              \
  do {                                                               \
    if (const std::string why = highsUnavailable(); !why.empty()) {  \
      GTEST_SKIP() << "HiGHS is not installed here (" << why << ")"; \
    }                                                                \
  } while (0)

using headstart::test::milpOptions;

using headstart::test::ScopedEnv;

std::filesystem::path scratchDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("headstart-highs-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// Differential: HiGHS, CBC and (on the smallest) a brute force find the same optimum, in both
// formulations, and HiGHS's schedule validates.
TEST(Highs, AgreesWithCbcOnTheOptimumOfSeededInstances) {
  REQUIRE_HIGHS();
  int compared = 0;
  // 8 seeds, the last 3 at 5 x 10; 4 under the sanitizers (CBC is several times slower there).
  const int count = headstart::test::seeds(8, 4), tiny = count - 3;
  for (int seed = 0; seed < count; ++seed) {
    GeneratorParams p =
        seed < tiny ? headstart::test::paramsOfSize(3, 5) : headstart::test::paramsOfSize(5, 10);
    p.numObstacles = 3;
    p.precedenceDensity = 0.3;
    const Instance inst = generateInstance(p, static_cast<std::uint64_t>(seed));
    const double brute = p.numTasks == 5 ? headstart::test::bruteForceMakespan(inst) : kInf;
    for (const Formulation f : {Formulation::Paper, Formulation::Strong}) {
      const auto cbc = solveSchedulingMilp(inst, milpOptions("cbc", f));
      const auto highs = solveSchedulingMilp(inst, milpOptions("highs", f));
      ASSERT_EQ(cbc.solve.status, SolveStatus::Optimal) << seed;
      ASSERT_EQ(highs.solve.status, SolveStatus::Optimal)
          << seed << " " << toString(f) << ": " << highs.solve.message;
      EXPECT_NEAR(highs.solve.objective, cbc.solve.objective, 1e-5 * cbc.solve.objective)
          << seed << " " << toString(f);
      if (std::isfinite(brute)) {
        EXPECT_NEAR(highs.solve.objective, brute, 1e-5) << seed;
      }
      ASSERT_TRUE(highs.schedule);
      EXPECT_TRUE(validateSchedule(inst, *highs.schedule).feasible) << seed;
      EXPECT_LE(highs.solve.bound, highs.solve.objective + 1e-9);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2 * count);
}

TEST(Highs, TakesAFeasibleStartAsItsFirstIncumbent) {
  REQUIRE_HIGHS();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(8, 16), 5);
  const auto cold = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
  ASSERT_TRUE(cold.schedule);
  const WarmStart ws{*cold.schedule, WarmStartMode::Full, "oracle"};
  const auto warm = solveSchedulingMilp(inst, milpOptions("highs", Formulation::Strong), &ws);
  EXPECT_EQ(warm.solve.status, SolveStatus::Optimal) << warm.solve.message;
  ASSERT_TRUE(warm.solve.startAccepted.has_value());
  EXPECT_TRUE(*warm.solve.startAccepted) << warm.solve.startNote;
  ASSERT_FALSE(warm.solve.trajectory.empty());
  EXPECT_NEAR(warm.solve.trajectory.front().objective, cold.solve.objective,
              1e-5 * cold.solve.objective);
  EXPECT_LT(warm.solve.trajectory.front().seconds, warm.solve.seconds);
  // An assignment-only start is completed by HiGHS (the LP with its integers fixed).
  const WarmStart partial{*cold.schedule, WarmStartMode::Assignment, "oracle"};
  const auto completed =
      solveSchedulingMilp(inst, milpOptions("highs", Formulation::Strong), &partial);
  EXPECT_EQ(completed.solve.status, SolveStatus::Optimal);
  EXPECT_NEAR(completed.solve.objective, cold.solve.objective, 1e-5 * cold.solve.objective);
}

// A cutoff below the optimum leaves nothing to find: infeasible under the cutoff, as CBC says.
TEST(Highs, ACutoffBelowTheOptimumIsInfeasibleUnderTheCutoff) {
  REQUIRE_HIGHS();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(5, 10), 3);
  const SchedulingMilp milp(inst, Formulation::Strong, MilpObjective::Makespan);
  const auto solver = makeSolver("highs");
  ASSERT_TRUE(solver);
  SolverOptions so;
  so.timeLimitSeconds = 30;
  const SolveResult free = solver->solve(milp.model(), so, nullptr);
  ASSERT_EQ(free.status, SolveStatus::Optimal) << free.message;
  for (const auto& [cutoff, expected] : {std::pair{free.objective * 0.99, SolveStatus::Infeasible},
                                         std::pair{free.objective * 1.01, SolveStatus::Optimal}}) {
    so.cutoff = cutoff;
    const SolveResult r = solver->solve(milp.model(), so, nullptr);
    EXPECT_EQ(r.status, expected) << "cutoff " << cutoff << ": " << r.message;
    if (expected == SolveStatus::Optimal) {
      EXPECT_NEAR(r.objective, free.objective, 1e-6);
    }
  }
  const auto cbc = makeSolver("cbc");
  so.cutoff = free.objective * 0.99;
  EXPECT_EQ(cbc->solve(milp.model(), so, nullptr).status, SolveStatus::Infeasible);
}

// One second on an instance HiGHS cannot solve in one: the solve ends within the budget's
// grace (the worker killed a tenth of it past the limit if it does not stop), with a time
// limit's status and, if it found one, a validated schedule.
TEST(Highs, ATimeLimitOfOneSecondEndsWithinTheGrace) {
  REQUIRE_HIGHS();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(20, 100), 930000);
  MilpSolveOptions o = milpOptions("highs", Formulation::Strong, 1.0);
  o.solverOptions.killAfterSeconds = 0.1 * budgetGraceSeconds(1.0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = solveSchedulingMilp(inst, o);
  const double wall = secondsSince(t0);
  EXPECT_TRUE(r.solve.status == SolveStatus::NoSolution || r.solve.status == SolveStatus::Feasible)
      << toString(r.solve.status) << ": " << r.solve.message;
  EXPECT_LT(r.solve.seconds, 1.0 + budgetGraceSeconds(1.0));
  EXPECT_LT(wall, 1.0 + budgetGraceSeconds(1.0) + r.buildSeconds)
      << "model built in " << r.buildSeconds << " s";
  if (r.schedule) {
    EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
  }
}

// Stopping rules: a node limit and the incumbent callback's stop end the search with the
// best so far; an interrupt ends it as interrupted.
TEST(Highs, StopsAtANodeLimitAtTheCallbacksWordAndOnAnInterrupt) {
  REQUIRE_HIGHS();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(10, 20), 24002);
  const SchedulingMilp milp(inst, Formulation::Strong, MilpObjective::Makespan);
  const auto solver = makeSolver("highs");
  SolverOptions so;
  so.timeLimitSeconds = 60;
  int heard = 0;
  so.onIncumbent = [&](const IncumbentEvent&) { return ++heard < 1; };
  std::vector<double> streamed;
  so.onSolution = [&](const std::vector<double>& x) { streamed = x; };
  const SolveResult stopped = solver->solve(milp.model(), so, nullptr);
  EXPECT_TRUE(stopped.stoppedByCallback) << toString(stopped.status) << ": " << stopped.message;
  EXPECT_EQ(stopped.status, SolveStatus::Feasible);
  EXPECT_EQ(heard, 1);
  ASSERT_EQ(streamed.size(), milp.model().columns.size());
  EXPECT_LE(milp.model().worstViolation(stopped.solution).first, 1e-5);

  so.onIncumbent = nullptr;
  so.nodeLimit = 1;
  const SolveResult limited = solver->solve(milp.model(), so, nullptr);
  EXPECT_TRUE(limited.status == SolveStatus::Feasible ||
              limited.status == SolveStatus::NoSolution || limited.status == SolveStatus::Optimal)
      << toString(limited.status) << ": " << limited.message;
  EXPECT_LE(limited.nodes, 2);

  so.nodeLimit = 0;
  so.onIncumbent = [](const IncumbentEvent&) {
    setInterruptRequested(true);
    return true;
  };
  const SolveResult interrupted = solver->solve(milp.model(), so, nullptr);
  setInterruptRequested(false);
  EXPECT_EQ(interrupted.status, SolveStatus::Interrupted) << interrupted.message;
}

// The worker killed mid-solve (here by a wrapper that kills it after a while): an error
// status that says so, with the incumbent it had streamed, never a crash.
TEST(Highs, AWorkerKilledMidSolveIsAClearStopNotACrash) {
  REQUIRE_HIGHS();
  const std::filesystem::path dir = scratchDir("killed");
  const std::filesystem::path wrapper = dir / "headstart-highs";
  {
    std::ofstream f(wrapper);
    // exec keeps the shell's process id: the subshell kills the worker itself.
    f << "#!/bin/sh\n(sleep 1.5; kill -9 $$) &\nexec '" << highsWorkerPath() << "' \"$@\"\n";
  }
  std::filesystem::permissions(wrapper, std::filesystem::perms::owner_all);
  const ScopedEnv env("HEADSTART_HIGHS_WORKER", wrapper.string());
  const Instance inst = generateInstance(headstart::test::paramsOfSize(20, 100), 930001);
  const SchedulingMilp milp(inst, Formulation::Strong, MilpObjective::Makespan);
  SolverOptions so;
  so.timeLimitSeconds = 30;
  const auto t0 = std::chrono::steady_clock::now();
  const SolveResult r = makeSolver("highs")->solve(milp.model(), so, nullptr);
  EXPECT_LT(secondsSince(t0), 20.0);
  EXPECT_TRUE(r.status == SolveStatus::Error || r.status == SolveStatus::Feasible)
      << toString(r.status);
  EXPECT_THAT(r.message, HasSubstr("the HiGHS worker ended without a result"));
  EXPECT_THAT(r.message, HasSubstr("Killed"));
  EXPECT_FALSE(r.killed) << "not killed by the budget";
}

// Without its worker the error names what to set or install, at once, and the methods refuse
// it as bad input (exit 2 from the CLI) before any work.
TEST(Highs, WithoutItsWorkerTheErrorNamesWhatToInstall) {
  const ScopedEnv env("HEADSTART_HIGHS_WORKER", "/nonexistent/headstart-highs");
  const std::string why = highsUnavailable();
  EXPECT_THAT(why, HasSubstr("HEADSTART_HIGHS_WORKER=/nonexistent/headstart-highs"));
  const Instance inst = generateInstance(headstart::test::paramsOfSize(3, 5), 1);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = solveSchedulingMilp(inst, milpOptions("highs", Formulation::Strong));
  EXPECT_EQ(r.solve.status, SolveStatus::Error);
  EXPECT_THAT(r.solve.message, HasSubstr("not an executable"));
  MethodContext ctx;
  ctx.milp.solver = "highs";
  ctx.timeLimitSeconds = 5;
  EXPECT_THROW(runMethod("milp", inst, ctx), InputError);
  EXPECT_THROW(
      runMethod("auto", generateInstance(headstart::test::paramsOfSize(10, 20), 24000), ctx),
      InputError);
  EXPECT_LT(secondsSince(t0), 5.0);
}

TEST(Highs, BranchingPrioritiesAreRefusedWithTheReason) {
  REQUIRE_HIGHS();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(5, 10), 3);
  MethodContext ctx;
  ctx.milp.solver = "highs";
  ctx.proof.branching = ProofBranching::Start;
  ctx.timeLimitSeconds = 5;
  try {
    (void)runMethod("lns+milp", inst, ctx);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("HiGHS takes none"));
  }
  // auto proves with HiGHS where the context leaves the default (CBC), and names it.
  ctx.proof.branching = ProofBranching::Off;
  ctx.milp.solver = "cbc";
  const Instance small = generateInstance(headstart::test::paramsOfSize(10, 20), 24000);
  EXPECT_EQ(autoPlan(small, ctx).solver, "highs");
  EXPECT_THAT(autoPlan(small, ctx).reason, HasSubstr("HiGHS's proof"));
  ctx.milp.solver = "highs";
  EXPECT_EQ(autoPlan(small, ctx).solver, "highs");
  const MethodResult r = runMethod("auto", small, ctx);
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.plan->solver, "highs");
  ASSERT_TRUE(r.schedule);
  EXPECT_TRUE(validateSchedule(small, *r.schedule).feasible);
}

// bench's engine suffix: anywhere among the suffixes, once, on every method.
TEST(Highs, BenchMethodsTakeTheEngineSuffixInAnyOrder) {
  const auto a = parseBenchMethod("cedf@64+lns+bounds+highs");
  const auto b = parseBenchMethod("cedf@64+lns+highs+bounds");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->label(), b->label());
  EXPECT_EQ(a->solver, "highs");
  EXPECT_TRUE(a->proofBounds);
  ASSERT_TRUE(parseBenchMethod("baseline+highs"));
  EXPECT_EQ(parseBenchMethod("baseline+highs")->label(), "baseline+highs");
  EXPECT_EQ(parseBenchMethod("edf+highs:assignment")->label(), "edf+highs:assignment");
  EXPECT_EQ(parseBenchMethod("auto+cbc")->solver, "cbc");
  EXPECT_FALSE(parseBenchMethod("baseline+highs+cbc"));
  EXPECT_FALSE(parseBenchMethod("baseline+highs+highs"));
  EXPECT_FALSE(parseBenchMethod("baseline+gurobi"));
}

// Escalation (EscalationOptions): a full MILP CBC has not closed within a tenth of a second
// goes on in HiGHS from the best schedule so far, and the method stays exact: the same
// optimum as cold CBC given the whole budget, a validated schedule, a monotone trajectory,
// the second engine's start no worse than what the first had; for a pipeline, the polished
// start stays the head start's record.
TEST(Highs, AnUnfinishedProofEscalatesToHighsAndStaysExact) {
  REQUIRE_HIGHS();
  int escalated = 0;
  for (int seed = 0; seed < headstart::test::seeds(4, 2); ++seed) {
    const Instance inst = generateInstance(headstart::test::paramsOfSize(10, 20), 24000 + seed);
    MethodContext cold;
    cold.timeLimitSeconds = 60;
    const MethodResult reference = runMethod("milp", inst, cold);
    ASSERT_EQ(reference.status, SolveStatus::Optimal) << "seed " << seed;
    for (const char* method : {"milp", "lns+milp"}) {
      SCOPED_TRACE(fmt::format("seed {} {}", seed, method));
      MethodContext ctx;
      ctx.timeLimitSeconds = 60;
      ctx.escalation.engine = "highs";
      ctx.escalation.after = 0.1;
      ctx.lns.headStartSeconds = 0.2;
      const MethodResult r = runMethod(method, inst, ctx);
      ASSERT_TRUE(r.schedule);
      EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
      EXPECT_EQ(r.status, SolveStatus::Optimal) << r.message;
      EXPECT_NEAR(r.makespan, reference.makespan, 1e-4 * reference.makespan);
      for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
        EXPECT_LT(r.trajectory[i].objective, r.trajectory[i - 1].objective);
        EXPECT_GE(r.trajectory[i].seconds, r.trajectory[i - 1].seconds);
      }
      if (!r.escalation) {
        // CBC closed it in its tenth of a second (or the head start reached the bound).
        EXPECT_TRUE(r.stopReason == StopReason::Optimal || r.stopReason == StopReason::Bound)
            << toString(r.stopReason);
        continue;
      }
      ++escalated;
      const EscalationReport& e = *r.escalation;
      EXPECT_EQ(e.from, "cbc");
      EXPECT_EQ(e.to, "highs");
      EXPECT_NE(e.firstStatus, SolveStatus::Optimal);
      EXPECT_EQ(e.status, SolveStatus::Optimal);
      EXPECT_GT(e.at, 0.0);
      EXPECT_LE(e.at + e.seconds, r.seconds + 1e-6);
      if (std::isfinite(e.firstObjective)) {
        EXPECT_LE(e.startMakespan, e.firstObjective + 1e-6 * e.firstObjective);
        EXPECT_NEAR(e.cutoff, e.startMakespan, 1e-3 * e.startMakespan);
      }
      EXPECT_EQ(r.milp->solve.status, SolveStatus::Optimal);
      EXPECT_NEAR(r.milp->solve.objective, reference.makespan, 1e-4 * reference.makespan);
      if (std::string(method) == "lns+milp") {
        ASSERT_TRUE(r.usedStart);
        ASSERT_TRUE(r.headStart.lns);
        EXPECT_NEAR(makespan(*r.usedStart), r.headStart.lns->makespan, 1e-6);
        EXPECT_LE(e.startMakespan, makespan(*r.usedStart) + 1e-6);
      }
    }
  }
  // A tenth of a second is too little for CBC on most 10 x 20 instances: the stage ran.
  EXPECT_GE(escalated, 1);
}

// The second engine has only what is left: a budget of 3 s with escalation after 1 s ends
// within the budget's grace; and the options that cannot mean anything are refused by name.
TEST(Highs, EscalationKeepsTheBudgetAndRefusesWhatCannotMeanAnything) {
  REQUIRE_HIGHS();
  const Instance inst = generateInstance(headstart::test::paramsOfSize(20, 60), 7);
  MethodContext ctx;
  ctx.timeLimitSeconds = 3;
  ctx.escalation.engine = "highs";
  ctx.escalation.after = 1;
  const auto t0 = std::chrono::steady_clock::now();
  const MethodResult r = runMethod("milp", inst, ctx);
  EXPECT_LE(secondsSince(t0), 3 + budgetGraceSeconds(3));
  if (r.escalation) {
    EXPECT_GE(r.escalation->at, 0.5);
  }
  MethodContext same = ctx;
  same.escalation.engine = "cbc";
  try {
    (void)runMethod("milp", inst, same);
    ADD_FAILURE() << "escalation to the MILP's own engine was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--escalate-to cbc is the full MILP's own engine"));
  }
  MethodContext onTime = ctx;
  onTime.milp.objective = MilpObjective::OnTime;
  try {
    (void)runMethod("milp", inst, onTime);
    ADD_FAILURE() << "escalation with the on-time objective was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("objective on-time"));
  }
}

TEST(Highs, BenchMethodsTakeTheEscalationSuffixInAnyOrder) {
  const auto a = parseBenchMethod("cedf@64+to-highs+lns");
  const auto b = parseBenchMethod("cedf@64+lns+to-highs");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->label(), b->label());
  EXPECT_EQ(a->label(), "cedf@64+lns+to-highs");
  EXPECT_EQ(a->escalateTo, "highs");
  EXPECT_EQ(parseBenchMethod("baseline+to-highs")->label(), "baseline+to-highs");
  EXPECT_EQ(parseBenchMethod("baseline+highs+to-cbc")->escalateTo, "cbc");
  EXPECT_FALSE(parseBenchMethod("baseline+to-highs+to-cbc"));
  EXPECT_FALSE(parseBenchMethod("baseline+to-gurobi"));
  EXPECT_FALSE(parseBenchMethod("baseline+to-"));
}

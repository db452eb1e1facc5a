// The MILP: two solvers and a brute force agree; optimal schedules validate; the paper's
// missing sequencing row matters; both formulations give the same optimum; warm starts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include <cmath>

#include <csignal>
#include <functional>

#include "brute_force.hpp"
#include "fixtures.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/milp/conflict.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "milp/solvers.hpp"

using namespace headstart;

namespace {

using headstart::test::milpOptions;

Instance tiny(int seed) {
  GeneratorParams p = headstart::test::paramsOfSize(3, 5);
  p.numObstacles = 3;
  p.precedenceDensity = 0.3;
  return generateInstance(p, seed);
}

}  // namespace

class Tiny : public ::testing::TestWithParam<int> {};

TEST_P(Tiny, CbcGlpkAndBruteForceAgreeOnTheOptimum) {
  const Instance inst = tiny(GetParam());
  const double brute = headstart::test::bruteForceMakespan(inst);
  ASSERT_TRUE(std::isfinite(brute));  // the witness is feasible, so an optimum exists
  for (const std::string solver : {"cbc", "glpk"})
    for (const Formulation f : {Formulation::Paper, Formulation::Strong}) {
      const MilpScheduleResult r = solveSchedulingMilp(inst, milpOptions(solver, f));
      ASSERT_EQ(r.solve.status, SolveStatus::Optimal) << solver << " " << toString(f);
      EXPECT_NEAR(r.solve.objective, brute, 1e-5) << solver << " " << toString(f);
      ASSERT_TRUE(r.schedule);
      EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
      EXPECT_NEAR(makespan(*r.schedule), brute, 1e-5);
    }
}
INSTANTIATE_TEST_SUITE_P(Seeds, Tiny, ::testing::Range(0, 8));

// Property over many seeds: whatever the solver returns as optimal validates, and the
// schedule read back is no longer than the MILP's objective.
TEST(Milp, OptimalSchedulesAlwaysValidate) {
  int proven = 0;
  const int count = headstart::test::seeds(20, 8);
  for (int seed = 100; seed < 100 + count; ++seed) {
    const Instance inst = generateInstance(headstart::test::paramsOfSize(4, 8), seed);
    const MilpScheduleResult r =
        solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong, 30));
    if (r.solve.status != SolveStatus::Optimal) continue;
    ++proven;
    ASSERT_TRUE(r.schedule) << r.readBackProblem;
    const ValidationReport v = validateSchedule(inst, *r.schedule);
    EXPECT_TRUE(v.feasible) << "seed " << seed;
    EXPECT_LE(v.makespan, r.solve.objective + 1e-6);
  }
  EXPECT_GE(proven, count - 2);
}

TEST(Milp, PaperAndStrongFormulationsGiveTheSameOptimum) {
  for (int seed = 1; seed <= headstart::test::seeds(4, 2); ++seed) {
    const Instance inst = generateInstance(headstart::test::paramsOfSize(5, 10), seed);
    const auto paper = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper, 120));
    const auto strong = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong, 120));
    ASSERT_EQ(paper.solve.status, SolveStatus::Optimal);
    ASSERT_EQ(strong.solve.status, SolveStatus::Optimal);
    EXPECT_NEAR(paper.solve.objective, strong.solve.objective, 1e-5) << "seed " << seed;
  }
}

// Without the row S_jk + S_kj >= A_ij + A_ik - 1, two tasks on one agent may both have
// S = 0 and overlap. One agent, two far-apart tasks: the true optimum travels between them;
// the printed model (C1-C10 only) lets them run at the same time.
TEST(Milp, TheMissingSequencingRowPreventsOverlap) {
  InstanceData d = headstart::test::smallSite();
  d.obstacles.clear();
  d.agents = {{"a0", {10, 2}, 1.0, 0.5}};
  d.tasks = {{"t0", {2, 10}, 0, 500, {10}}, {"t1", {18, 10}, 0, 500, {10}}};
  const Instance inst = headstart::test::plannedSmall(d);
  SchedulingMilp milp(inst, Formulation::Paper, MilpObjective::Makespan);
  const double withRow =
      solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper)).solve.objective;

  MilpModel printed = milp.model();
  std::erase_if(printed.rows, [](const MilpRow& r) { return r.name.rfind("SEQ_", 0) == 0; });
  ASSERT_LT(printed.rows.size(), milp.model().rows.size());
  auto cbc = makeSolver("cbc");
  const SolveResult loose = cbc->solve(printed, SolverOptions{}, nullptr);
  ASSERT_EQ(loose.status, SolveStatus::Optimal);
  const double travelToFirst = std::hypot(8.0, 8.0);
  EXPECT_NEAR(loose.objective, travelToFirst + 10, 1e-5);    // both tasks at once: overlap
  EXPECT_NEAR(withRow, travelToFirst + 10 + 16 + 10, 1e-5);  // one after the other
  const int s01 = milp.sequenceColumn(0, 0, 1), s10 = milp.sequenceColumn(0, 1, 0);
  EXPECT_LT(loose.solution[s01] + loose.solution[s10], 0.5);
}

TEST(Milp, OracleStartIsAcceptedAndNeedsNoMoreNodesThanCold) {
  int cheaper = 0, compared = 0, accepted = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    const Instance inst = generateInstance(headstart::test::paramsOfSize(5, 10), seed);
    MilpSolveOptions o = milpOptions("cbc", Formulation::Paper, 60);
    const MilpScheduleResult cold = solveSchedulingMilp(inst, o);
    ASSERT_EQ(cold.solve.status, SolveStatus::Optimal);
    ASSERT_TRUE(cold.schedule);
    const WarmStart oracle{*cold.schedule, WarmStartMode::Full, "oracle"};
    const MilpScheduleResult warm = solveSchedulingMilp(inst, o, &oracle);
    EXPECT_TRUE(warm.startFeasible);
    // Unknown only when CBC's preprocessing solved the model before the start was injected.
    if (warm.solve.startAccepted.has_value()) {
      EXPECT_TRUE(*warm.solve.startAccepted) << warm.solve.startNote;
      ++accepted;
    } else {
      EXPECT_EQ(cold.solve.nodes, 0) << warm.solve.startNote;
    }
    EXPECT_EQ(warm.solve.status, SolveStatus::Optimal);
    EXPECT_NEAR(warm.solve.objective, cold.solve.objective, 1e-5);
    if (cold.solve.nodes > 0) {
      ++compared;
      cheaper += warm.solve.nodes < cold.solve.nodes;
    }
    EXPECT_LE(warm.solve.nodes, cold.solve.nodes) << "seed " << seed;
  }
  EXPECT_GT(compared, 0) << "no instance needed branching cold";
  EXPECT_GE(accepted, 3);
  EXPECT_EQ(cheaper, compared);
}

TEST(Milp, InfeasibleStartIsReportedAndTheSolveStillEndsCorrectly) {
  GeneratorParams p = headstart::test::paramsOfSize(5, 10);
  p.skillProbability = 1.0;
  const Instance inst = generateInstance(p, 3);
  // Every task on agent a0, one after the other: its deadlines cannot all hold, whatever the
  // times, so no solver can complete the assignment into a solution.
  std::vector<std::vector<int>> seqs(inst.numAgents());
  seqs[0] = inst.topologicalOrder();
  const Schedule bad = timeSequences(inst, seqs, OrderHandling::Respect).schedule;
  for (const Formulation f : {Formulation::Paper, Formulation::Strong}) {
    const auto cold = solveSchedulingMilp(inst, milpOptions("cbc", f));
    ASSERT_EQ(cold.solve.status, SolveStatus::Optimal);
    for (const std::string solver : {"cbc", "glpk"}) {
      const WarmStart ws{bad, WarmStartMode::Full, "one-agent"};
      const auto r = solveSchedulingMilp(inst, milpOptions(solver, f), &ws);
      EXPECT_FALSE(r.startFeasible);
      EXPECT_FALSE(r.startNote.empty());
      ASSERT_TRUE(r.solve.startAccepted.has_value());
      EXPECT_FALSE(*r.solve.startAccepted)
          << solver << " " << toString(f) << ": " << r.solve.startNote;
      EXPECT_EQ(r.solve.status, SolveStatus::Optimal) << solver;
      EXPECT_NEAR(r.solve.objective, cold.solve.objective, 1e-5) << solver;
    }
  }
}

// CBC fixes the integer values of a start and recomputes the times by LP, so a start with
// the right assignment and orders but wrong times is repaired, not rejected.
TEST(Milp, CbcRepairsTheTimesOfAStart) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(5, 10), 3);
  const auto cold = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper));
  ASSERT_TRUE(cold.schedule);
  Schedule shifted = *cold.schedule;
  for (auto& t : shifted.tasks) t.start += 1000, t.finish += 1000;
  const WarmStart ws{shifted, WarmStartMode::Full, "shifted"};
  const auto r = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper), &ws);
  EXPECT_FALSE(r.startFeasible);
  ASSERT_TRUE(r.solve.startAccepted.has_value());
  EXPECT_TRUE(*r.solve.startAccepted) << r.solve.startNote;
  EXPECT_NEAR(r.solve.objective, cold.solve.objective, 1e-5);
}

TEST(Milp, AssignmentOnlyStartIsCompletedBySolver) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(5, 10), 1);
  const auto cold = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper));
  ASSERT_TRUE(cold.schedule);
  const WarmStart ws{*cold.schedule, WarmStartMode::Assignment, "oracle"};
  const auto warm = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper), &ws);
  EXPECT_EQ(warm.solve.status, SolveStatus::Optimal);
  EXPECT_NEAR(warm.solve.objective, cold.solve.objective, 1e-5);
  ASSERT_TRUE(warm.solve.startAccepted.has_value());
  EXPECT_TRUE(*warm.solve.startAccepted) << warm.solve.startNote;
}

TEST(Milp, TimeLimitWithoutIncumbentIsNoSolution) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(10, 20), 7);
  const auto r = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper, 0.01));
  EXPECT_TRUE(r.solve.status == SolveStatus::NoSolution || r.solve.status == SolveStatus::Feasible)
      << toString(r.solve.status);
  // Either way the result must be consistent: no incumbent, no schedule and an infinite
  // objective; an incumbent, a schedule the validator accepts and a finite objective.
  if (r.solve.status == SolveStatus::NoSolution) {
    EXPECT_FALSE(r.schedule);
    EXPECT_FALSE(std::isfinite(r.solve.objective));
    EXPECT_FALSE(std::isfinite(r.solve.secondsToFirst));
  } else {
    ASSERT_TRUE(r.schedule);
    EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
    EXPECT_TRUE(std::isfinite(r.solve.objective));
  }
}

TEST(Milp, InfeasibleInstanceIsReportedAsSuch) {
  // Two tasks only agent a0 can do, each 10 s long, both due by 15 s.
  InstanceData d = headstart::test::smallSite();
  d.obstacles.clear();
  d.agents = {{"a0", {10, 10}, 1.0, 0.5}};
  d.tasks = {{"t0", {10, 11}, 0, 15, {10}}, {"t1", {10, 9}, 0, 15, {10}}};
  const Instance inst = headstart::test::plannedSmall(d);
  for (const std::string solver : {"cbc", "glpk"})
    for (const Formulation f : {Formulation::Paper, Formulation::Strong})
      EXPECT_EQ(solveSchedulingMilp(inst, milpOptions(solver, f)).solve.status,
                SolveStatus::Infeasible)
          << solver << " " << toString(f);
}

TEST(Milp, StrongFormulationFixesVariables) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(10, 20), 7);
  const SchedulingMilp paper(inst, Formulation::Paper, MilpObjective::Makespan);
  const SchedulingMilp strong(inst, Formulation::Strong, MilpObjective::Makespan);
  EXPECT_GT(strong.fixedSequences(), 0);
  EXPECT_LT(strong.model().columns.size(), paper.model().columns.size());
  EXPECT_EQ(paper.fixedSequences(), 0);
  EXPECT_EQ(paper.fixedAssignments(), 0);
}

TEST(Milp, TotalCompletionObjective) {
  const Instance inst = tiny(3);
  MilpSolveOptions o = milpOptions("cbc", Formulation::Strong);
  o.objective = MilpObjective::TotalCompletion;
  const auto r = solveSchedulingMilp(inst, o);
  ASSERT_EQ(r.solve.status, SolveStatus::Optimal);
  ASSERT_TRUE(r.schedule);
  double sum = 0;
  for (const auto& t : r.schedule->tasks) sum += t.finish;
  EXPECT_LE(sum, r.solve.objective + 1e-6);  // left-shifted by the timing engine
  // The makespan optimum's total completion cannot beat it.
  const auto ms = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
  double msSum = 0;
  for (const auto& t : ms.schedule->tasks) msSum += t.finish;
  EXPECT_GE(msSum, r.solve.objective - 1e-6);
}

// Each solve runs in a child process: the same answer as in-process, and a crash of the
// solver library is an Error status with a message instead of the end of the program.
TEST(Milp, IsolatedSolvesGiveTheSameResultAndSurviveACrash) {
  for (int seed = 1; seed <= 3; ++seed) {
    const Instance inst = generateInstance(headstart::test::paramsOfSize(4, 8), seed);
    const SchedulingMilp milp(inst, Formulation::Strong, MilpObjective::Makespan);
    const SolveResult in = makeSolver("cbc", false)->solve(milp.model(), SolverOptions{}, nullptr);
    const SolveResult out = makeSolver("cbc", true)->solve(milp.model(), SolverOptions{}, nullptr);
    ASSERT_EQ(in.status, SolveStatus::Optimal);
    EXPECT_EQ(out.status, in.status);
    EXPECT_EQ(out.objective, in.objective);
    EXPECT_EQ(out.nodes, in.nodes);
    EXPECT_EQ(out.solution, in.solution);
    EXPECT_EQ(out.trajectory.size(), in.trajectory.size());
  }
  struct Crashing : MilpSolver {
    std::string name() const override { return "crashing"; }
    SolveResult solve(const MilpModel&, const SolverOptions&, const MilpStart*) override {
      std::raise(SIGSEGV);
      return {};
    }
  };
  auto s = detail::isolated(std::make_unique<Crashing>());
  const SolveResult r = s->solve(MilpModel{}, SolverOptions{}, nullptr);
  EXPECT_EQ(r.status, SolveStatus::Error);
  EXPECT_THAT(r.message,
              ::testing::HasSubstr("the crashing solver process ended without a result"));
}

// An accepted start is the first incumbent of the trajectory, with its cost, dated when CBC
// took it (before the search), not at the end of the solve.
TEST(Milp, AnAcceptedStartIsDatedWhenCbcTakesIt) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(8, 16), 5);
  const auto cold = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong));
  ASSERT_TRUE(cold.schedule);
  const WarmStart ws{*cold.schedule, WarmStartMode::Full, "oracle"};
  const auto warm = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Strong), &ws);
  ASSERT_TRUE(warm.solve.startAccepted.has_value());
  ASSERT_TRUE(*warm.solve.startAccepted) << warm.solve.startNote;
  ASSERT_FALSE(warm.solve.trajectory.empty());
  const auto& first = warm.solve.trajectory.front();
  EXPECT_NEAR(first.objective, cold.solve.objective, 1e-4 * cold.solve.objective);
  EXPECT_LT(first.seconds, warm.solve.seconds) << "dated at the end of the solve";
  EXPECT_NEAR(warm.solve.secondsToFirst, first.seconds, 1e-9);
}

// A time limit is wall-clock time for every backend: a run on an instance neither proves in a
// second ends near its limit, with the status of a time limit (not a proof, not an error).
TEST(Milp, TimeLimitIsWallClockForEveryBackend) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(12, 30), 17);
  for (const std::string solver : {"cbc", "glpk"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = solveSchedulingMilp(inst, milpOptions(solver, Formulation::Paper, 1.0));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(r.solve.status == SolveStatus::Feasible ||
                r.solve.status == SolveStatus::NoSolution)
        << solver << ": " << toString(r.solve.status);
    // Generous for loaded or sanitized builds (ASan makes GLPK's nodes several times
    // slower); what is excluded is a limit that is never enforced or restarts per phase.
    EXPECT_LT(r.solve.seconds, 10.0) << solver;
    EXPECT_LT(wall, 30.0) << solver << " (including the model build)";
  }
}

// The makespan lower bound is the strong formulation's bound on Cmax and below every optimum;
// on some instances it is the optimum (the pipelines then need no proof).
TEST(Milp, MakespanLowerBoundIsTheStrongBoundAndBelowTheOptimum) {
  int atTheBound = 0;
  for (int seed = 1; seed <= 12; ++seed) {
    const Instance inst =
        generateInstance(headstart::test::paramsOfSize(3 + seed % 3, 6 + seed % 5),
                         static_cast<std::uint64_t>(900 + seed));
    const double lb = makespanLowerBound(inst);
    const SchedulingMilp strong(inst, Formulation::Strong, MilpObjective::Makespan);
    double cmaxLower = -1;
    for (const auto& c : strong.model().columns)
      if (c.name == "Cmax") cmaxLower = c.lower;
    EXPECT_NEAR(lb, cmaxLower, 1e-9 * lb) << seed;
    const auto r = solveSchedulingMilp(inst, milpOptions("cbc", Formulation::Paper));
    ASSERT_EQ(r.solve.status, SolveStatus::Optimal) << seed;
    EXPECT_LE(lb, r.solve.objective * (1 + 1e-9)) << seed;
    atTheBound += lb >= r.solve.objective * (1 - 1e-9);
  }
  RecordProperty("instances_at_the_bound", atTheBound);
}

// The bounds an incumbent implies are valid: with the makespan bound of a feasible schedule
// the strong model keeps that schedule and the optimum (differential against the brute force
// and the unbounded model), has no more columns, and with a bound below the optimum it has
// no solution at all (so the bound is applied, not ignored).
TEST(Milp, IncumbentBoundsKeepTheOptimumAndCutBelowIt) {
  int smaller = 0;
  for (int seed = 0; seed < headstart::test::seeds(8, 4); ++seed) {
    GeneratorParams p = headstart::test::paramsOfSize(3, 5);
    p.numObstacles = 3;
    p.precedenceDensity = 0.3;
    const GeneratedInstance g = seed % 2 == 0
                                    ? generateWithWitness(p, seed)  // tiny(seed), with its witness
                                    : generateWithWitness(headstart::test::paramsOfSize(4, 8),
                                                          static_cast<std::uint64_t>(700 + seed));
    const Instance& inst = g.instance;
    const Schedule& incumbent = g.witness;
    ASSERT_TRUE(validateSchedule(inst, incumbent).feasible);
    const double ms = makespan(incumbent);
    const double bound = ms + std::max(1e-6, 1e-6 * ms);
    const SchedulingMilp full(inst, Formulation::Strong, MilpObjective::Makespan);
    const SchedulingMilp bounded(inst, Formulation::Strong, MilpObjective::Makespan, bound);
    ASSERT_FALSE(bounded.provenInfeasible()) << seed << ": " << bounded.infeasibility();
    const auto values = bounded.valuesOf(incumbent);
    EXPECT_EQ(values.problem, "") << seed;
    EXPECT_LE(bounded.model().worstViolation(values.x).first, 1e-6) << seed;
    EXPECT_LE(bounded.model().columns.size(), full.model().columns.size());
    smaller += bounded.model().columns.size() < full.model().columns.size();

    MilpSolveOptions o = milpOptions("cbc", Formulation::Strong);
    const MilpScheduleResult cold = solveSchedulingMilp(inst, o);
    ASSERT_EQ(cold.solve.status, SolveStatus::Optimal) << seed;
    if (seed % 2 == 0) {
      EXPECT_NEAR(cold.solve.objective, headstart::test::bruteForceMakespan(inst), 1e-5);
    }
    o.makespanBound = bound;
    const MilpScheduleResult tight = solveSchedulingMilp(inst, o);
    ASSERT_EQ(tight.solve.status, SolveStatus::Optimal) << seed;
    EXPECT_NEAR(tight.solve.objective, cold.solve.objective, 1e-5) << seed;
    ASSERT_TRUE(tight.schedule);
    EXPECT_TRUE(validateSchedule(inst, *tight.schedule).feasible);

    o.makespanBound = cold.solve.objective - 0.5;
    const MilpScheduleResult below = solveSchedulingMilp(inst, o);
    EXPECT_EQ(below.solve.status, SolveStatus::Infeasible) << seed;
    EXPECT_FALSE(below.schedule) << seed;
  }
  EXPECT_GT(smaller, 0) << "no bound fixed anything";
}

// A conflict (headstart explain) against brute force: on tiny sites whose deadlines were
// pulled in until no schedule exists (brute force over every assignment and order says so),
// findConflict's tasks are infeasible together and every one of them is needed (each
// dropped leaves a rest brute force schedules); the proofs it ran are the MILP engine's.
TEST(Milp, AConflictIsInfeasibleAndEachOfItsTasksIsNeeded) {
  int tested = 0;
  for (std::uint64_t seed = 1; seed <= 60 && tested < headstart::test::seeds(4, 2); ++seed) {
    const Instance base = generateInstance(headstart::test::paramsOfSize(3, 6), seed);
    InstanceData d = base.data();
    for (int k = 0; k < base.numTasks(); ++k) {
      Task& t = d.tasks[k];
      double fits = kInf;  // the earliest an able agent can finish it, alone
      for (int i = 0; i < base.numAgents(); ++i)
        if (base.canDo(i, k))
          fits = std::min(
              fits, std::max(t.releaseSeconds, base.travelFromStart(i, k)) + base.duration(i, k));
      // Each window alone still fits the task; together they are too tight.
      t.deadlineSeconds = std::max(fits + 0.5, 0.6 * t.deadlineSeconds);
    }
    const Instance inst(d);
    // Sites bound propagation already refuses need no MILP: only those it passes count.
    if (!boundPropagationInfeasibility(inst).empty() ||
        std::isfinite(headstart::test::bruteForceMakespan(inst)))
      continue;
    ++tested;
    const ConflictResult c = findConflict(inst, {});
    ASSERT_EQ(c.outcome, ConflictResult::Outcome::Conflict) << "seed " << seed;
    EXPECT_TRUE(c.minimal);
    ASSERT_FALSE(c.tasks.empty());
    EXPECT_FALSE(std::isfinite(headstart::test::bruteForceMakespan(taskSubset(inst, c.tasks))))
        << "seed " << seed << ": the conflict has a schedule";
    for (std::size_t n = 0; n < c.tasks.size(); ++n) {
      std::vector<int> rest = c.tasks;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(n));
      if (rest.empty()) continue;
      EXPECT_TRUE(std::isfinite(headstart::test::bruteForceMakespan(taskSubset(inst, rest))))
          << "seed " << seed << ": task " << inst.task(c.tasks[n]).id << " is not needed";
    }
  }
  EXPECT_GE(tested, headstart::test::seeds(4, 2)) << "too few infeasible sites among the seeds";
}

// The sub-instance keeps its tasks' data, the order between them and their travel.
TEST(Milp, ATaskSubsetKeepsItsTasksOrderAndTravel) {
  const Instance inst = generateInstance(headstart::test::paramsOfSize(3, 8), 5);
  ASSERT_FALSE(inst.order().empty());
  const OrderConstraint& oc = inst.order().front();
  const std::vector<int> keep = {oc.after, oc.before, 7 == oc.before || 7 == oc.after ? 0 : 7};
  const Instance sub = taskSubset(inst, keep);
  std::vector<int> sorted = keep;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(sub.numTasks(), 3);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(sub.task(a).id, inst.task(sorted[a]).id);
    for (int i = 0; i < inst.numAgents(); ++i) {
      EXPECT_DOUBLE_EQ(sub.travelFromStart(i, a), inst.travelFromStart(i, sorted[a]));
      for (int b = 0; b < 3; ++b)
        EXPECT_DOUBLE_EQ(sub.travelBetween(i, a, b), inst.travelBetween(i, sorted[a], sorted[b]));
    }
  }
  bool kept = false;
  for (const OrderConstraint& o : sub.order())
    kept = kept || (sub.task(o.before).id == inst.task(oc.before).id &&
                    sub.task(o.after).id == inst.task(oc.after).id);
  EXPECT_TRUE(kept);
  EXPECT_THROW(taskSubset(inst, {1, 1}), std::invalid_argument);
}

// The contract every registered method keeps (issue 10, "one method seam"): structurally
// valid schedules, a reported feasibility equal to the validator's, a status consistent with
// both, an incumbent trajectory on the method's clock, and, between the exact methods, the
// same proven optimum whatever the start and its polish.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numeric>
#include <set>
#include <tuple>

#include <unistd.h>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/methods/report_json.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

using namespace headstart;
using ::testing::HasSubstr;

namespace {

bool available(const MethodInfo& m) {
#ifndef HEADSTART_TEST_LEARNED
  if (m.name == "bc" || m.name == "bcrl") return false;
#endif
  (void)m;
  return true;
}

MethodContext context() {
  MethodContext c;
  c.timeLimitSeconds = 60;  // small instances: every solve proves long before (nothing timed)
  c.lns.headStartSeconds = 0.2;
  c.lns.iterations = 20;  // lns would otherwise search for the whole budget
  return c;
}

void checkContract(const Instance& inst, const MethodResult& r, const std::string& what) {
  SCOPED_TRACE(what);
  if (r.schedule) {
    ASSERT_EQ(static_cast<int>(r.schedule->tasks.size()), inst.numTasks());
    for (int k = 0; k < inst.numTasks(); ++k) {
      const int a = r.schedule->tasks[k].agent;
      if (a < 0) continue;  // unscheduled: allowed, and then infeasible
      ASSERT_LT(a, inst.numAgents());
      EXPECT_TRUE(inst.canDo(a, k)) << "task " << k << " on agent " << a;
    }
    const ValidationReport v = validateSchedule(inst, *r.schedule);
    EXPECT_EQ(r.feasible, v.feasible);
    if (v.feasible) {
      EXPECT_NEAR(r.makespan, v.makespan, 1e-9);
    }
  } else {
    EXPECT_FALSE(r.feasible);
  }
  switch (r.status) {
    case SolveStatus::Optimal:
    case SolveStatus::Feasible:
      EXPECT_TRUE(r.schedule && r.feasible) << toString(r.status);
      break;
    case SolveStatus::Infeasible:
      EXPECT_FALSE(r.feasible);
      break;
    case SolveStatus::NoSolution:
      EXPECT_FALSE(r.feasible);
      break;
    default:
      ADD_FAILURE() << "status " << toString(r.status) << ": " << r.message;
  }
  EXPECT_NE(r.stopReason, StopReason::None);
  double lastT = 0, lastObj = kInf;
  for (const auto& e : r.trajectory) {
    EXPECT_GE(e.seconds, lastT - 1e-9);
    EXPECT_LE(e.seconds, r.seconds + 1e-9);
    EXPECT_LT(e.objective, lastObj + 1e-9);
    lastT = e.seconds, lastObj = e.objective;
  }
  if (r.feasible && !r.trajectory.empty()) {
    // The makespan objective's tie terms are tiny: the last incumbent is the schedule's.
    EXPECT_NEAR(r.trajectory.back().objective, r.makespan, 1e-3 * r.makespan)
        << r.trajectory.size() << " events, first " << r.trajectory.front().objective
        << ", last at " << r.trajectory.back().seconds
        << (r.milp ? fmt::format(", milp objective {}", r.milp->solve.objective) : "");
  }
}

}  // namespace

TEST(Methods, EveryRegisteredMethodKeepsTheContract) {
  ASSERT_GE(methodRegistry().size(), 9u);
  std::set<std::string> names;
  for (const MethodInfo& m : methodRegistry()) {
    EXPECT_TRUE(names.insert(m.name).second) << m.name << " registered twice";
    EXPECT_FALSE(m.description.empty()) << m.name;
    ASSERT_TRUE(findMethod(m.name)) << m.name;
    EXPECT_EQ(findMethod(m.name)->kind, m.kind) << m.name;
  }
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(4, 2)); ++seed) {
    const int agents = 2 + static_cast<int>(seed), tasks = 4 + 2 * static_cast<int>(seed);
    const Instance inst = generateInstance(test::paramsOfSize(agents, tasks), 700 + seed);
    std::vector<double> proven;
    for (const MethodInfo& m : methodRegistry()) {
      if (!available(m)) continue;
      const std::string what = fmt::format("{} on {} x {} seed {}", m.name, agents, tasks, seed);
      const MethodResult r = runMethod(m.name, inst, context());
      EXPECT_EQ(r.method, m.name);
      checkContract(inst, r, what);
      if (m.kind == MethodKind::Exact || m.kind == MethodKind::Pipeline) {
        ASSERT_EQ(r.status, SolveStatus::Optimal) << what << ": " << r.message;
        proven.push_back(r.makespan);
        // Only a pipeline whose polished start reached the makespan lower bound skips the
        // MILP: its proof is the bound.
        ASSERT_TRUE(r.milp.has_value() ||
                    (m.kind == MethodKind::Pipeline && r.stopReason == StopReason::Bound))
            << what << ": stop " << r.stopReason;
        if (r.stopReason == StopReason::Bound) {
          EXPECT_LE(r.makespan, makespanLowerBound(inst) * (1 + 1e-9) + 1e-9) << what;
        }
      }
      if (m.kind == MethodKind::Search) {
        // A witness exists, so repair must find a feasible schedule; LNS is no worse than
        // the repaired start it began from.
        EXPECT_TRUE(r.feasible) << what << ": " << r.message;
        ASSERT_TRUE(r.rawStart && r.usedStart) << what;
        ASSERT_FALSE(r.trajectory.empty()) << what;
        EXPECT_LE(r.makespan, r.trajectory.front().objective + 1e-9) << what;
      }
      if (m.kind == MethodKind::Pipeline) {
        // auto runs the method of its plan (the full MILP from CP-SAT's start where CP-SAT is
        // installed: no repair, no LNS).
        ASSERT_TRUE(m.name != "auto" || r.plan) << what;
        const std::string planned = m.name == "auto" ? r.plan->method : m.name;
        EXPECT_EQ(r.headStart.repair.has_value(), planned != "milp") << what;
        EXPECT_EQ(r.headStart.lns.has_value(), planned == "lns+milp" || planned == "lns") << what;
        EXPECT_LE(r.headStartSeconds, r.seconds) << what;
      }
    }
    // Every hand-off of the polished start proves the same optimum, also on the model the
    // start's bounds tighten, with branching hints, and after local branching.
    struct Way {
      std::string handOff, bounds, branching;
    };
    for (const Way& way :
         {Way{"cutoff", "off", "off"}, Way{"both", "off", "off"}, Way{"start", "on", "start"},
          Way{"local", "on", "off"}, Way{"local", "off", "start"}})
      for (const std::string pipeline : {"repair+milp", "lns+milp"}) {
        MethodContext c = context();
        c.proof.handOff = *enumFromName<HandOff>(way.handOff);
        c.proof.bounds = std::string(way.bounds) == "on";
        c.proof.branching = *enumFromName<ProofBranching>(way.branching);
        const MethodResult r = runMethod(pipeline, inst, c);
        const std::string what =
            fmt::format("{} hand-off {} bounds {} branching {} seed {}", pipeline, way.handOff,
                        way.bounds, way.branching, seed);
        checkContract(inst, r, what);
        ASSERT_EQ(r.status, SolveStatus::Optimal) << what << ": " << r.message;
        proven.push_back(r.makespan);
        if (r.stopReason == StopReason::Bound && !r.milp)
          continue;  // the head start reached the bound
        if (way.handOff == "local") {
          ASSERT_TRUE(r.headStart.localBranching) << what;
          EXPECT_GE(r.headStart.localBranching->rounds.size(), 1u) << what;
        } else if (way.handOff != "start") {
          ASSERT_TRUE(r.headStart.handOff) << what;
          EXPECT_EQ(enumName(*r.headStart.handOff), way.handOff) << what;
        }
        ASSERT_TRUE(r.milp) << what;
        if (way.bounds == "on") {
          EXPECT_TRUE(r.headStart.proofBound) << what;
        }
        if (way.branching == "start") {
          ASSERT_TRUE(r.headStart.branching && r.headStart.branching->hints) << what;
          EXPECT_EQ(*r.headStart.branching->hints, inst.numTasks()) << what;
        }
      }
    ASSERT_FALSE(proven.empty());
    for (double p : proven) EXPECT_NEAR(p, proven.front(), 1e-5 * proven.front()) << seed;
  }
}

TEST(Methods, StartsAreTakenOnlyWhereTheyMeanSomething) {
  const Instance inst = generateInstance(test::paramsOfSize(3, 6), 5);
  MethodContext c = context();
  c.startMethod = "edf";
  EXPECT_THAT([&] { runMethod("cedf", inst, c); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("takes no start")));
  c.startMethod = "lns";
  EXPECT_THAT([&] { runMethod("repair", inst, c); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not a constructive method")));
  EXPECT_THAT([&] { runMethod("simplex", inst, context()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not registered")));
  // A misspelt choice is refused where text becomes the option's value, with the nearest.
  EXPECT_THAT(
      [&] {
        (void)parseOptionText(methodOptions().require("hand_off", "test").spec, "cutof",
                              "--hand-off");
      },
      ::testing::ThrowsMessage<InputError>(HasSubstr("not \"cutof\" (did you mean cutoff?)")));
  // A given start is used as given, and named.
  c.startMethod.clear();
  c.start = runMethod("edf", inst, context()).schedule;
  c.startName = "my.json";
  const MethodResult r = runMethod("repair+milp", inst, c);
  EXPECT_EQ(r.startSource, "my.json");
  ASSERT_TRUE(r.rawStart);
  EXPECT_EQ(r.rawStart->tasks.size(), c.start->tasks.size());
  checkContract(inst, r, "repair+milp from a given start");
}

TEST(Methods, TheBestOfALearnedPolicysRolloutsAsMethodAndAsStart) {
  const Instance inst = generateInstance(test::paramsOfSize(5, 12), 31);
  MethodContext c = context();
  c.rollouts.count = 8;
  c.seed = 4;
  // As the method: the library's best of rollouts, recorded; the heuristics are unaffected.
  const MethodResult r = runMethod("bcrl", inst, c);
  ASSERT_TRUE(r.rollouts);
  EXPECT_EQ(r.rollouts->rollouts, 8);
  EXPECT_EQ(r.rollouts->seed, 4u);
  const BestRollout best = sharedModel(findShippedModel("bcrl"))->bestRollout(inst, 8, 4, 0.5);
  ASSERT_TRUE(r.schedule);
  EXPECT_TRUE(*r.schedule == best.schedule);
  EXPECT_EQ(r.rollouts->chosen, best.chosen);
  EXPECT_EQ(r.feasible, best.violation == 0.0);
  // --threads 2: the sampled rollouts over two worker processes, the same schedules.
  MethodContext two = c;
  two.milp.solverOptions.threads = 2;
  const MethodResult r2 = runMethod("bcrl", inst, two);
  ASSERT_TRUE(r2.schedule && r2.rollouts);
  EXPECT_TRUE(*r2.schedule == *r.schedule);
  EXPECT_EQ(r2.rollouts->rollouts, 8);
  EXPECT_EQ(r2.rollouts->chosen, r.rollouts->chosen);
  // Never worse than the greedy schedule by the same ranking.
  const MethodResult greedy = runMethod("bcrl", inst, context());
  EXPECT_FALSE(greedy.rollouts);
  const ValidationReport vb = validateSchedule(inst, *r.schedule),
                         vg = validateSchedule(inst, *greedy.schedule);
  EXPECT_LE(std::pair(violationShare(inst, vb), vb.makespan),
            std::pair(violationShare(inst, vg), vg.makespan));
  const MethodResult h = runMethod("edf", inst, c);
  EXPECT_FALSE(h.rollouts);
  EXPECT_TRUE(*h.schedule == *runMethod("edf", inst, context()).schedule);
  // cEDF, the non-learned counterpart: the best of its greedy schedule and randomised ones.
  c.rollouts.heuristicTemperature = 0.8;
  const MethodResult ce = runMethod("cedf", inst, c);
  ASSERT_TRUE(ce.rollouts);
  EXPECT_TRUE(ce.rollouts->model.empty());
  EXPECT_FALSE(toJson(*ce.rollouts).contains("model"));
  EXPECT_DOUBLE_EQ(ce.rollouts->temperature, 0.8);
  const ConstraintAwareEdfPolicy cedf;
  std::vector<Schedule> all = {cedf.schedule(inst)};
  for (std::uint64_t s = 0; s < 7; ++s) all.push_back(cedf.sample(inst, 4 + s, 0.8));
  EXPECT_TRUE(*ce.schedule == bestOf(inst, all).schedule);
  c.rollouts.heuristicTemperature = 0.5;
  // As a start: the same schedule, recorded in head_start.
  c.startMethod = "bcrl";
  const MethodResult s = runMethod("repair", inst, c);
  ASSERT_TRUE(s.rawStart);
  EXPECT_TRUE(*s.rawStart == best.schedule);
  ASSERT_TRUE(s.headStart.startRollouts);
  EXPECT_EQ(s.headStart.startRollouts->chosen, best.chosen);
  EXPECT_EQ(toJson(s.headStart).at("start_rollouts").at("chosen").get<int>(), best.chosen);
  checkContract(inst, s, "repair from the best of bcrl's rollouts");
  for (const auto& [rollouts, temperature] :
       {std::pair{0, 0.5}, std::pair{10001, 0.5}, std::pair{4, 0.0}, std::pair{4, -1.0}}) {
    MethodContext bad = context();
    bad.rollouts.count = rollouts;
    bad.rollouts.policyTemperature = temperature;
    bad.rollouts.heuristicTemperature = temperature;
    EXPECT_THAT([&] { runMethod("bcrl", inst, bad); },
                ::testing::ThrowsMessage<InputError>(HasSubstr("policy")))
        << rollouts << " " << temperature;
  }
}

// Rollouts end with the budget: the most the context asks for (10,000) within a budget of
// one second ends within its grace, the report saying how many were made (bcrl's: fewer;
// 10,000 of cEDF's fit in it at 20 x 100), and the stop rule
// gets each rollout's time; a stop that says yes at once leaves the greedy schedule alone.
// The Release suite holds the product's grace; under the sanitizers, where the last rollout or
// sub-MILP that a budget cuts takes several times as long (3.30 s for 3.04 on a loaded run),
// twice that grace.
TEST(Methods, RolloutsEndWhenTheBudgetDoes) {
  const Instance inst = generateInstance(test::paramsOfSize(20, 100), 33);
  const auto grace = [](double limit) {
    return (test::kUnderSanitizer ? 2.0 : 1.0) * headstart::budgetGraceSeconds(limit);
  };
  for (const char* method : {"bcrl", "cedf"}) {
    SCOPED_TRACE(method);
    MethodContext c = context();
    c.rollouts.count = 10000;
    c.timeLimitSeconds = 1.0;
    const auto t0 = std::chrono::steady_clock::now();
    const MethodResult r = runMethod(method, inst, c);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LE(wall, 1.0 + grace(1.0));
    const bool learned = std::string(method) == "bcrl";
    if (learned && !r.rollouts) {
      // Where even the greedy rollout would outlast the second at its pace (the sanitizers
      // beside a loaded core), it is given up: no schedule, and the budget kept all the same.
      EXPECT_FALSE(r.schedule.has_value());
      EXPECT_NE(r.status, SolveStatus::Error);
      continue;
    }
    ASSERT_TRUE(r.rollouts);
    EXPECT_GE(r.rollouts->rollouts, 1);
    // bcrl's rollouts take milliseconds here, too many for a second; cEDF's fit (then the
    // wall time above is what is checked).
    if (learned) {
      EXPECT_LT(r.rollouts->rollouts, 10000);
    }
    // As a start inside a search: its rollouts end by half the budget.
    c.timeLimitSeconds = 2.0;
    c.startMethod = method;
    const auto t1 = std::chrono::steady_clock::now();
    const MethodResult s = runMethod("lns", inst, c);
    EXPECT_LE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count(),
              2.0 + grace(2.0));
    ASSERT_TRUE(s.headStart.startRollouts);
    if (learned) {
      EXPECT_LT(s.headStart.startRollouts->rollouts, 10000);
    }
    EXPECT_LE(s.startSeconds, 1.0 + grace(2.0));
    MethodContext at = context();
    at.rollouts.count = 50;
    std::vector<double> seen;
    const auto stopAtOnce = [&seen](double last) {
      seen.push_back(last);
      return true;
    };
    std::optional<RolloutReport> report;
    const Schedule one = constructiveSchedule(method, inst, at, &report, stopAtOnce);
    ASSERT_TRUE(report);
    EXPECT_EQ(report->rollouts, 1);
    EXPECT_TRUE(one == *runMethod(method, inst, context()).schedule);
    ASSERT_EQ(seen.size(), 1u);
    EXPECT_GT(seen.front(), 0.0);
    int calls = 0;
    const Schedule three =
        constructiveSchedule(method, inst, at, &report, [&calls](double) { return ++calls > 2; });
    EXPECT_EQ(report->rollouts, 3);
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(static_cast<int>(three.tasks.size()), inst.numTasks());
    // Over worker processes (--threads 2) each worker asks the stop rule too.
    MethodContext workers = at;
    workers.rollouts.count = 200;
    workers.milp.solverOptions.threads = 2;
    const Schedule greedy =
        constructiveSchedule(method, inst, workers, &report, [](double) { return true; });
    EXPECT_EQ(report->rollouts, 1);
    EXPECT_TRUE(greedy == one);
  }
}

TEST(Methods, AnInfeasibleInstanceIsProvenSoOrHasNoSolution) {
  InstanceData d = test::smallSite();
  d.obstacles.clear();
  d.agents.resize(1);
  d.tasks.resize(2);
  d.tasks[0] = {"t0", {2, 3}, 0, 12, {10}};
  d.tasks[1] = {"t1", {2, 4}, 0, 12, {10}};
  const Instance inst = test::plannedSmall(d);
  for (const MethodInfo& m : methodRegistry()) {
    if (!available(m)) continue;
    const MethodResult r = runMethod(m.name, inst, context());
    checkContract(inst, r, m.name + " on an infeasible instance");
    EXPECT_FALSE(r.feasible) << m.name;
    if (m.kind != MethodKind::Constructive) {
      EXPECT_EQ(r.status, SolveStatus::Infeasible) << m.name << ": " << r.message;
    }
  }
}

TEST(Methods, TheIncumbentCallbackSeesEveryImprovementAndCanStop) {
  // Every registered method (milp and the pipelines through an isolated CBC process, whose
  // events come back through a pipe): the callback's events improve strictly, run forward in
  // time on the method's clock, and the last one is the result's makespan; a callback that
  // says stop at its first event ends the method with that schedule, stop reason "callback".
  const Instance inst = generateInstance(test::paramsOfSize(5, 10), 21);
  for (const MethodInfo& m : methodRegistry()) {
    if (!available(m)) continue;
    SCOPED_TRACE(m.name);
    std::vector<std::pair<double, double>> seen;
    MethodContext c = context();
    c.onIncumbent = [&](double t, double v) {
      seen.emplace_back(t, v);
      return true;
    };
    const MethodResult r = runMethod(m.name, inst, c);
    if (!r.feasible) {
      EXPECT_TRUE(seen.empty());
      continue;
    }
    ASSERT_FALSE(seen.empty());
    for (std::size_t n = 1; n < seen.size(); ++n) {
      EXPECT_LT(seen[n].second, seen[n - 1].second);
      EXPECT_GE(seen[n].first, seen[n - 1].first);
    }
    EXPECT_NEAR(seen.back().second, r.makespan, 1e-6 * std::max(1.0, r.makespan));
    EXPECT_LE(seen.back().first, r.seconds + 1e-9);

    if (m.kind == MethodKind::Constructive) continue;  // one event, nothing left to stop
    std::vector<double> first;
    c.onIncumbent = [&](double, double v) {
      first.push_back(v);
      return false;
    };
    const MethodResult s = runMethod(m.name, inst, c);
    ASSERT_EQ(first.size(), 1u);
    ASSERT_TRUE(s.schedule);
    EXPECT_TRUE(s.feasible);
    EXPECT_NEAR(s.makespan, first[0], 1e-6 * std::max(1.0, first[0]));
    // Where the first schedule was already optimal, the method may prove it before the stop
    // takes effect (the lower bound, or a MILP that ends first).
    if (s.stopReason != StopReason::Bound && s.stopReason != StopReason::Optimal) {
      EXPECT_EQ(s.stopReason, StopReason::Callback);
    }
  }
  // The MILP stopped at its first incumbent, on an instance whose cold proof takes seconds.
  const Instance hard = generateInstance(test::paramsOfSize(10, 20), 21005);
  {
    MethodContext c = context();
    std::vector<double> first;
    c.onIncumbent = [&](double, double v) {
      first.push_back(v);
      return false;
    };
    const MethodResult s = runMethod("milp", hard, c);
    ASSERT_GE(first.size(), 1u);
    EXPECT_EQ(s.stopReason, StopReason::Callback) << s.message;
    EXPECT_NE(s.status, SolveStatus::Optimal);
    ASSERT_TRUE(s.schedule);
    EXPECT_TRUE(s.feasible);
  }
  // The solvers in this process (CBC's event handler, GLPK's callback) stop the same way.
  const SchedulingMilp milp(hard, Formulation::Strong, MilpObjective::Makespan);
  for (const std::string solver : {"cbc", "glpk"}) {
    SCOPED_TRACE(solver);
    SolverOptions so;
    so.timeLimitSeconds = 120;
    int calls = 0;
    so.onIncumbent = [&](const IncumbentEvent&) { return ++calls < 1; };
    const SolveResult r = makeSolver(solver, false)->solve(milp.model(), so, nullptr);
    EXPECT_EQ(calls, 1);
    EXPECT_TRUE(r.stoppedByCallback) << toString(r.status) << " " << r.message;
    EXPECT_EQ(r.status, SolveStatus::Feasible);
  }
}

#ifdef HEADSTART_TEST_LEARNED
// 50 x 500 end to end, as a user runs it where no full MILP can be built: generate (with the
// planner), the instance file written and read back, BC+RL's greedy schedule, repair of it,
// 5 s of LNS from the repaired schedule, each validated, and the schedule file read back.
TEST(Methods, FiftyByFiveHundredEndToEnd) {
  if (test::kUnderSanitizer) GTEST_SKIP() << "a scale test: minutes under the sanitizers";
  const auto dir = std::filesystem::temp_directory_path() /
                   ("headstart-methods-" + std::to_string(::getpid()) + "-500");
  std::filesystem::create_directories(dir);
  const GeneratedInstance g = generateWithWitness(test::paramsOfSize(50, 500), 950000);
  const std::string instancePath = (dir / "site.json").string();
  writeInstance(instancePath, g.instance, &g.witness);
  const InstanceFile file = readInstanceFile(instancePath);
  const Instance& inst = file.instance;
  EXPECT_EQ(inst.fingerprint(), g.instance.fingerprint());
  ASSERT_TRUE(file.witness);
  EXPECT_TRUE(validateSchedule(inst, *file.witness).feasible);
  // The full MILP is refused at this size, with its reason.
  EXPECT_THAT([&] { runMethod("milp", inst, context()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("sequencing columns")));
  MethodContext c;
  c.timeLimitSeconds = 60;
  const MethodResult learned = runMethod("bcrl", inst, c);
  ASSERT_TRUE(learned.schedule);
  // Every task given to an agent; the validator's count agrees with its verdicts.
  const ValidationReport lv = validateSchedule(inst, *learned.schedule);
  for (const ScheduledTask& t : learned.schedule->tasks) EXPECT_GE(t.agent, 0);
  EXPECT_EQ(lv.numFeasible,
            static_cast<int>(std::count_if(lv.tasks.begin(), lv.tasks.end(),
                                           [](const TaskVerdict& v) { return v.feasible; })));
  c.start = learned.schedule;
  c.startName = "bcrl";
  const MethodResult repaired = runMethod("repair", inst, c);
  ASSERT_TRUE(repaired.schedule) << repaired.message;
  ASSERT_TRUE(repaired.feasible) << repaired.message;
  EXPECT_TRUE(validateSchedule(inst, *repaired.schedule).feasible);
  MethodContext l;
  l.timeLimitSeconds = 5;
  l.start = repaired.schedule;
  l.startName = "repaired";
  const auto t0 = std::chrono::steady_clock::now();
  const MethodResult searched = runMethod("lns", inst, l);
  EXPECT_LE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            5 + budgetGraceSeconds(5));
  checkContract(inst, searched, "lns at 50 x 500");
  ASSERT_TRUE(searched.feasible);
  EXPECT_LE(searched.makespan, repaired.makespan + 1e-6);
  EXPECT_GE(searched.makespan, makespanLowerBound(inst) - 1e-6);
  const std::string schedulePath = (dir / "lns.json").string();
  writeSchedule(schedulePath, inst, *searched.schedule, "lns");
  EXPECT_TRUE(readSchedule(schedulePath, inst).schedule == *searched.schedule);
  std::filesystem::remove_all(dir);
}

TEST(Methods, PredictAndSearchBeforeTheProofKeepsItExact) {
  // The trust region (BC+RL's predictions) runs between the head start and the proof; the
  // pipeline still proves the MILP's own optimum, and says what the trust region did.
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(3, 1)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(5, 10), 800 + seed);
    const MethodResult cold = runMethod("milp", inst, context());
    ASSERT_EQ(cold.status, SolveStatus::Optimal);
    for (const std::string name : {"repair+milp", "lns+milp"}) {
      MethodContext c = context();
      c.trustRegion.policy = "bcrl";
      const MethodResult r = runMethod(name, inst, c);
      checkContract(inst, r, name);
      ASSERT_EQ(r.status, SolveStatus::Optimal) << name << " seed " << seed;
      EXPECT_NEAR(r.makespan, cold.makespan, 1e-6 * std::max(1.0, cold.makespan)) << name;
      if (r.stopReason == StopReason::Bound && !r.headStart.trustRegion) continue;
      ASSERT_TRUE(r.headStart.trustRegion) << name << " " << r.stopReason;
      // Through the schedule file's JSON, as a user reads it.
      nlohmann::json headStart = toJson(r.headStart);
      const nlohmann::json& tr = headStart["trust_region"];
      EXPECT_EQ(tr["policy"], "bcrl");
      EXPECT_EQ(tr["tasks"], 6);
      EXPECT_EQ(tr["delta"], 1);
      // On the model the proof uses: bounded by the polished start's makespan (the proof's
      // bound), with no more columns than the unbounded model of the same start has.
      ASSERT_TRUE(tr["makespan_bound"].is_number()) << name;
      if (tr["improved"].get<bool>()) {  // the proof is bounded by the better schedule
        EXPECT_LT(headStart["proof_bound"].get<double>(), tr["makespan_bound"].get<double>());
        EXPECT_LE(tr["objective"].get<double>(), tr["makespan_bound"].get<double>());
      } else {
        EXPECT_DOUBLE_EQ(tr["makespan_bound"].get<double>(),
                         headStart["proof_bound"].get<double>());
      }
      c.proof.bounds = false;
      const MethodResult off = runMethod(name, inst, c);
      ASSERT_EQ(off.status, SolveStatus::Optimal) << name;
      ASSERT_TRUE(off.headStart.trustRegion) << name;
      EXPECT_FALSE(std::isfinite(off.headStart.trustRegion->makespanBound));
      EXPECT_TRUE(toJson(off.headStart)["trust_region"]["makespan_bound"].is_null());
      EXPECT_LE(tr["columns"].get<int>(), off.headStart.trustRegion->columns);
    }
  }
  MethodContext bad = context();
  bad.trustRegion.policy = "cedf";
  EXPECT_THROW(runMethod("lns+milp", generateInstance(test::paramsOfSize(5, 10), 801), bad),
               InputError);
}
#endif

TEST(Methods, ProgressReportsComeWhileTheMilpAndLnsRun) {
  // On an instance whose cold proof takes seconds: the MILP (isolated CBC, its reports through
  // the pipe) and LNS report on the method's clock, forward in time, with figures consistent
  // with the result; the solvers in this process report too.
  const Instance hard = generateInstance(test::paramsOfSize(10, 20), 21005);
  for (const std::string method : {"milp", "lns"}) {
    SCOPED_TRACE(method);
    MethodContext c = context();
    c.timeLimitSeconds = 3;
    c.lns.iterations = 0;
    c.progressSeconds = 0.2;
    std::vector<MethodProgress> seen;
    c.onProgress = [&](const MethodProgress& p) { seen.push_back(p); };
    const MethodResult r = runMethod(method, hard, c);
    ASSERT_GE(seen.size(), 2u);
    for (std::size_t n = 0; n < seen.size(); ++n) {
      EXPECT_EQ(seen[n].stage, method);
      EXPECT_LE(seen[n].seconds, r.seconds + 1.0);
      if (n > 0) {
        EXPECT_GE(seen[n].seconds, seen[n - 1].seconds);
        EXPECT_GE(seen[n].work, seen[n - 1].work);
      }
      if (std::isfinite(seen[n].bound) && r.feasible) {
        EXPECT_LE(seen[n].bound, r.makespan + 1e-6);
      }
      if (std::isfinite(seen[n].objective) && r.feasible) {
        EXPECT_GE(seen[n].objective, r.makespan - 1e-6);
      }
    }
    if (method == "lns") {
      EXPECT_DOUBLE_EQ(seen.front().bound, makespanLowerBound(hard));
    }
  }
  const SchedulingMilp milp(hard, Formulation::Strong, MilpObjective::Makespan);
  for (const std::string solver : {"cbc", "glpk"}) {
    SCOPED_TRACE(solver);
    SolverOptions so;
    // CBC reports from its node events: the root (cuts, heuristics) is silent in this
    // process, so the test turns cuts and heuristics off to reach the tree at once, and a node
    // limit (not the clock) ends it, the same on a slow sanitizer build.
    so.timeLimitSeconds = solver == "cbc" ? 120 : 2;
    so.nodeLimit = solver == "cbc" ? 30 : 0;
    so.progressIntervalSeconds = 0.0;
    so.cbcArguments = {"-cuts", "off", "-heuristicsOnOff", "off"};
    std::vector<ProgressEvent> seen;
    so.onProgress = [&](const ProgressEvent& e) { seen.push_back(e); };
    const SolveResult r = makeSolver(solver, false)->solve(milp.model(), so, nullptr);
    ASSERT_GE(seen.size(), 1u) << toString(r.status);
    for (const ProgressEvent& e : seen) {
      EXPECT_LE(e.seconds, r.seconds + 0.5);
      EXPECT_GE(e.nodes, 0);
      if (std::isfinite(e.bound) && std::isfinite(r.objective)) {
        EXPECT_LE(e.bound, r.objective + 1e-6);
      }
    }
  }
}

namespace {

// A user's policy in a few lines: every task to the first agent able to do it, in order of
// deadline, timed by the engine through timeSequences.
class FirstAblePolicy : public Policy {
 public:
  explicit FirstAblePolicy(std::string name, int breakTask = -1)
      : name_(std::move(name)), breakTask_(breakTask) {}
  std::string name() const override { return name_; }
  Schedule schedule(const Instance& inst) const override {
    ++calls;
    std::vector<int> order(inst.numTasks());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return inst.task(a).deadlineSeconds < inst.task(b).deadlineSeconds;
    });
    std::vector<std::vector<int>> seqs(inst.numAgents());
    for (int k : order)
      for (int i = 0; i < inst.numAgents(); ++i)
        if (inst.canDo(i, k)) {
          seqs[i].push_back(k);
          break;
        }
    Schedule s = timeSequences(inst, seqs, OrderHandling::Ignore).schedule;
    if (breakTask_ >= 0) {
      // Hand the task to an agent that cannot do it (a user's bug).
      for (int i = 0; i < inst.numAgents(); ++i)
        if (!inst.canDo(i, breakTask_)) s.tasks[breakTask_].agent = i;
    }
    return s;
  }
  mutable int calls = 0;

 private:
  std::string name_;
  int breakTask_;
};

}  // namespace

TEST(Methods, AUsersRegisteredPolicyIsUsedWhereverABuiltInOneIs) {
  const Instance inst = generateInstance(test::paramsOfSize(3, 7), 17);
  auto mine = std::make_shared<FirstAblePolicy>("first-able");
  registerPolicy(mine, "first able agent, by deadline");
  ASSERT_TRUE(findMethod("first-able"));
  EXPECT_EQ(findMethod("first-able")->kind, MethodKind::Constructive);
  EXPECT_TRUE(findMethod("first-able")->user);
  EXPECT_THAT(methodNames(MethodKind::Constructive), ::testing::Contains("first-able"));
  // As the method: its own schedule, judged by the validator.
  const MethodResult alone = runMethod("first-able", inst, context());
  checkContract(inst, alone, "first-able");
  ASSERT_TRUE(alone.schedule);
  EXPECT_EQ(*alone.schedule, mine->schedule(inst));
  // As the start of repair and of a pipeline: made by it, named by it, and repaired.
  MethodContext c = context();
  c.startMethod = "first-able";
  for (const char* method : {"repair", "lns+milp"}) {
    const int before = mine->calls;
    const MethodResult r = runMethod(method, inst, c);
    checkContract(inst, r, std::string(method) + " from first-able");
    EXPECT_EQ(r.startSource, "first-able");
    EXPECT_EQ(mine->calls, before + 1);
    EXPECT_TRUE(r.feasible) << method << ": " << r.message;
  }
  // Names are checked: a built-in's, an empty one, one with a '+'.
  EXPECT_THAT([] { registerPolicy(std::make_shared<FirstAblePolicy>("cedf")); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("built-in")));
  EXPECT_THAT([] { registerPolicy(std::make_shared<FirstAblePolicy>("")); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("letters, digits")));
  EXPECT_THAT([] { registerPolicy(std::make_shared<FirstAblePolicy>("a+lns")); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("\"a+lns\"")));
  // A policy whose schedule is broken is refused with its name and the task, never used.
  int bad = -1;
  for (int k = 0; k < inst.numTasks() && bad < 0; ++k)
    for (int i = 0; i < inst.numAgents(); ++i)
      if (!inst.canDo(i, k)) bad = k;
  ASSERT_GE(bad, 0) << "the instance gives every agent every skill";
  registerPolicy(std::make_shared<FirstAblePolicy>("broken", bad));
  EXPECT_THAT([&] { runMethod("broken", inst, context()); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr("policy broken"), HasSubstr("task " + inst.task(bad).id),
                  HasSubstr("cannot do it"))));
  // Registered again under the same name: replaced. Unregistered: gone.
  registerPolicy(std::make_shared<FirstAblePolicy>("broken"));
  EXPECT_TRUE(runMethod("broken", inst, context()).schedule);
  EXPECT_TRUE(unregisterPolicy("broken"));
  EXPECT_TRUE(unregisterPolicy("first-able"));
  EXPECT_FALSE(unregisterPolicy("first-able"));
  EXPECT_FALSE(findMethod("first-able"));
  EXPECT_THAT([&] { runMethod("first-able", inst, context()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not registered")));
}

TEST(Methods, StoppingRulesBesideTheTimeLimitStopWhereTheySay) {
  // Sizes the MILP proves in seconds but not at its root.
  const Instance inst = generateInstance(test::paramsOfSize(6, 12), 3);
  const double bound = makespanLowerBound(inst);
  // --gap: the answer is within the gap of the bound the result reports (the MILP's, or the
  // makespan lower bound before the proof).
  for (const char* method : {"milp", "lns+milp", "lns"}) {
    MethodContext c = context();
    c.relativeGap = 0.05;
    c.timeLimitSeconds = 60;
    if (std::string(method) != "milp") c.startMethod = "cedf";
    const MethodResult r = runMethod(method, inst, c);
    checkContract(inst, r, std::string(method) + " with a gap");
    ASSERT_TRUE(r.feasible) << method << ": " << r.message;
    double proven = bound;
    if (r.milp && std::isfinite(r.milp->solve.bound))
      proven = std::max(proven, r.milp->solve.bound);
    if (r.stopReason == StopReason::Gap) {
      EXPECT_LE((r.makespan - proven) / r.makespan, 0.05 + 1e-9) << method;
      EXPECT_EQ(r.status, SolveStatus::Feasible) << method;
    } else if (std::string(method) == "lns") {
      // The search alone knows only the makespan lower bound: it may not get within 5%.
      EXPECT_GT((r.makespan - bound) / r.makespan, 0.05) << method << " " << r.stopReason;
    } else {
      EXPECT_THAT(r.stopReason, ::testing::AnyOf(StopReason::Optimal, StopReason::Bound)) << method;
      EXPECT_EQ(r.status, SolveStatus::Optimal) << method;
    }
  }
  // --first-feasible: one incumbent, then stop.
  for (const char* method : {"milp", "lns", "lns+milp"}) {
    MethodContext c = context();
    c.firstFeasible = true;
    c.lns.iterations = 0;
    if (std::string(method) != "milp") c.startMethod = "cedf";
    int events = 0;
    c.onIncumbent = [&](double, double) { return ++events > 0; };
    const MethodResult r = runMethod(method, inst, c);
    checkContract(inst, r, std::string(method) + " first feasible");
    ASSERT_TRUE(r.schedule) << method;
    EXPECT_EQ(events, 1) << method;
    if (r.status != SolveStatus::Optimal) {
      EXPECT_EQ(r.stopReason, StopReason::FirstFeasible) << method;
    }
  }
  // --node-limit: the MILP stops at it (or proves before).
  MethodContext c = context();
  c.milp.solverOptions.nodeLimit = 1;
  const MethodResult r = runMethod("milp", inst, c);
  checkContract(inst, r, "milp with a node limit");
  EXPECT_THAT(r.stopReason, ::testing::AnyOf(StopReason::NodeLimit, StopReason::Optimal));
  ASSERT_TRUE(r.milp);
  if (r.stopReason == StopReason::NodeLimit) {
    EXPECT_LE(r.milp->solve.nodes, 2);
  }
  // GLPK too: it counts explored nodes (not the children branching created) and reports
  // the root LP's bound when no node improved it, never -infinity.
  MethodContext g = context();
  g.milp.solver = "glpk";
  g.milp.solverOptions.nodeLimit = 1;
  const MethodResult rg = runMethod("milp", inst, g);
  checkContract(inst, rg, "glpk milp with a node limit");
  ASSERT_TRUE(rg.milp);
  EXPECT_THAT(rg.stopReason, ::testing::AnyOf(StopReason::NodeLimit, StopReason::Optimal));
  EXPECT_LE(rg.milp->solve.nodes, 1);
  EXPECT_TRUE(std::isfinite(rg.milp->solve.bound)) << rg.milp->solve.bound;
  if (rg.schedule && rg.feasible) {
    EXPECT_LE(rg.milp->solve.bound, rg.makespan + 1e-6);
  }
}

namespace {

// The most tasks on time over every assignment and every per-agent order (earliest starts by
// fixpoint over travel, releases and order constraints, all hard), then the least makespan.
std::pair<int, double> bruteForceOnTime(const Instance& inst) {
  const int A = inst.numAgents(), T = inst.numTasks();
  std::pair<int, double> best{-1, 0.0};
  std::vector<int> assign(T, 0);
  std::vector<std::vector<int>> seq(A);
  std::function<void(int)> orders = [&](int i) {
    if (i < A) {
      std::sort(seq[i].begin(), seq[i].end());
      do orders(i + 1);
      while (std::next_permutation(seq[i].begin(), seq[i].end()));
      return;
    }
    std::vector<double> finish(T, -1.0);
    for (int round = 0; round <= T + 1; ++round) {
      bool changed = false;
      for (int a = 0; a < A; ++a)
        for (std::size_t s = 0; s < seq[a].size(); ++s) {
          const int t = seq[a][s];
          double at = inst.travelFromStart(a, t);
          if (s > 0) {
            const int prev = seq[a][s - 1];
            if (finish[prev] < 0) continue;
            at = finish[prev] + inst.travelBetween(a, prev, t);
          }
          at = std::max(at, inst.task(t).releaseSeconds);
          bool known = true;
          for (int c : inst.incomingOrder(t)) {
            const OrderConstraint& oc = inst.order()[c];
            if (finish[oc.before] < 0) known = false;
            at = std::max(at, finish[oc.before] + oc.waitSeconds);
          }
          if (!known) continue;
          const double f = at + inst.duration(a, t);
          if (f != finish[t]) finish[t] = f, changed = true;
        }
      if (!changed) break;
    }
    int onTime = 0;
    double ms = 0.0;
    for (int t = 0; t < T; ++t) {
      if (finish[t] < 0) return;  // the orders wait on each other
      onTime += finish[t] <= inst.task(t).deadlineSeconds + 1e-9;
      ms = std::max(ms, finish[t]);
    }
    if (onTime > best.first || (onTime == best.first && ms < best.second)) best = {onTime, ms};
  };
  std::function<void(int)> assignments = [&](int k) {
    if (k == T) {
      for (auto& s : seq) s.clear();
      for (int t = 0; t < T; ++t) seq[assign[t]].push_back(t);
      orders(0);
      return;
    }
    for (int i = 0; i < A; ++i)
      if (inst.canDo(i, k)) {
        assign[k] = i;
        assignments(k + 1);
      }
  };
  assignments(0);
  return best;
}

}  // namespace

TEST(Methods, TheOnTimeObjectiveSchedulesTheMostTasksPossible) {
  int overConstrained = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    InstanceData d = generateInstance(test::paramsOfSize(3, 5), 9100 + seed).data();
    for (Task& t : d.tasks) {
      const double fastest = *std::min_element(t.durationSeconds.begin(), t.durationSeconds.end());
      t.deadlineSeconds = std::max(t.releaseSeconds + fastest + 0.5,
                                   t.releaseSeconds + 0.3 * (t.deadlineSeconds - t.releaseSeconds));
    }
    const Instance inst(d);
    const auto [most, makespan] = bruteForceOnTime(inst);
    ASSERT_GE(most, 0);
    overConstrained += most < inst.numTasks();
    for (const Formulation f : {Formulation::Strong, Formulation::Paper}) {
      MethodContext c = context();
      c.milp.objective = MilpObjective::OnTime;
      c.milp.formulation = f;
      const MethodResult r = runMethod("milp", inst, c);
      const std::string what = fmt::format("seed {} {}", seed, toString(f));
      checkContract(inst, r, what);
      ASSERT_TRUE(r.milp && r.schedule) << what;
      ASSERT_EQ(r.milp->solve.status, SolveStatus::Optimal) << what << ": " << r.message;
      // Statuses stay about meeting every deadline: proven impossible, or met.
      EXPECT_EQ(r.status, most < inst.numTasks() ? SolveStatus::Infeasible : SolveStatus::Optimal)
          << what;
      const ValidationReport v = validateSchedule(inst, *r.schedule);
      EXPECT_EQ(v.numFeasible, most) << what;
      EXPECT_NEAR(v.makespan, makespan, 1e-6) << what;
      // Only deadlines are missed: every violation is a late finish.
      for (const auto& t : v.tasks)
        for (const auto& reason : t.reasons) EXPECT_THAT(reason, HasSubstr("after its deadline"));
    }
  }
  EXPECT_GE(overConstrained, 2) << "the instances must be over-constrained to test anything";
  MethodContext lns = context();
  lns.milp.objective = MilpObjective::OnTime;
  EXPECT_THAT([&] { runMethod("lns", generateInstance(test::paramsOfSize(3, 5), 1), lns); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("objective on-time")));
}

TEST(Methods, LnsGuidedByALearnedPolicysPrediction) {
  const Instance inst = generateInstance(test::paramsOfSize(4, 9), 21);
  MethodContext c = context();
  c.startMethod = "cedf";
  c.lns.guidance = "cedf";
  EXPECT_THAT([&] { runMethod("lns", inst, c); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "method lns: lns_guidance must be one of \"\" (none), bc, bcrl, not \"cedf\"")));
#ifdef HEADSTART_TEST_LEARNED
  c.lns.guidance = "bcrl";
  c.prediction.samples = 4;
  const MethodResult r = runMethod("lns", inst, c);
  checkContract(inst, r, "lns guided by bcrl");
  EXPECT_TRUE(r.feasible);
  if (r.headStart.lns) {
    ASSERT_TRUE(r.headStart.guidance) << toJson(r.headStart).dump();
    EXPECT_EQ(r.headStart.guidance->samples, 4);
    EXPECT_EQ(r.headStart.guidance->prediction, PredictionMode::Rollouts);
    EXPECT_EQ(toJson(r.headStart)["guidance"]["prediction"], "rollouts");
    EXPECT_EQ(r.headStart.lns->neighbourhoods.back().name, "learned");
  }
  // From the greedy rollout's softmax: recorded, and the guidance's confidence is the mean
  // of the library's prediction.
  c.prediction.mode = PredictionMode::Softmax;
  const MethodResult soft = runMethod("lns", inst, c);
  checkContract(inst, soft, "lns guided by bcrl's softmax");
  if (soft.headStart.lns) {
    ASSERT_TRUE(soft.headStart.guidance) << toJson(soft.headStart).dump();
    EXPECT_EQ(toJson(soft.headStart)["guidance"]["prediction"], "softmax");
    EXPECT_EQ(soft.headStart.guidance->samples, 0);
    const AssignmentPrediction p = sharedModel(findShippedModel("bcrl"))->predictSoftmax(inst);
    double mean = 0.0;
    for (int k = 0; k < inst.numTasks(); ++k) mean += p.confidence(k) / inst.numTasks();
    EXPECT_NEAR(soft.headStart.guidance->meanConfidence, mean, 1e-12);
  }
  EXPECT_THAT(
      [&] {
        (void)parseOptionText(methodOptions().require("prediction", "test").spec, "sampled",
                              "--prediction");
      },
      ::testing::ThrowsMessage<InputError>(
          HasSubstr("--prediction must be one of rollouts, softmax")));
#endif
}

TEST(Methods, SearchEndsAtOnceOnAnInstanceBoundPropagationProvesInfeasible) {
  // t2 cannot start before 50 s and must precede t0 by 90 s of waiting, while t0 is due by
  // 100 s: each window alone is fine, together they are impossible.
  InstanceData d = test::smallSite();
  d.tasks[2].releaseSeconds = 50;
  d.order.push_back({2, 0, 90.0});
  const Instance inst = test::plannedSmall(d);
  const std::string why = boundPropagationInfeasibility(inst);
  ASSERT_THAT(why, HasSubstr("\"t"));
  MethodContext c = context();
  c.timeLimitSeconds = 30;
  c.lns.iterations = 0;  // were it not caught, lns would search the whole budget
  for (const std::string m : {"repair", "lns", "repair+milp", "lns+milp", "auto"}) {
    const MethodResult r = runMethod(m, inst, c);
    EXPECT_EQ(r.status, SolveStatus::Infeasible) << m << ": " << r.message;
    EXPECT_EQ(r.stopReason, StopReason::Infeasible) << m;
    EXPECT_THAT(r.message, HasSubstr(why)) << m;
    EXPECT_FALSE(r.schedule) << m;
    EXPECT_LT(r.seconds, 3.0) << m;
  }
  // The full MILP agrees (its own model's propagation, then CBC).
  EXPECT_EQ(runMethod("milp", inst, c).status, SolveStatus::Infeasible);
  // And an instance it does not prove infeasible is not called so.
  EXPECT_EQ(boundPropagationInfeasibility(test::plannedSmall()), "");
}

TEST(Methods, AutoChoosesItsPlanByTheSizeOfTheFullMilp) {
  // The plans where CP-SAT is not installed (AutoStartsFromCpSatWhereItsPrunedModelIsSmall
  // has the others).
  const test::ScopedEnv noCpSat("HEADSTART_CPSAT_WORKER", "/nonexistent/headstart-cpsat");
  const Instance small = generateInstance(test::paramsOfSize(10, 20), 11);
  const AutoPlan p = autoPlan(small, context());
  EXPECT_EQ(p.method, "lns+milp");
  EXPECT_EQ(p.startMethod, "cedf");
  EXPECT_EQ(p.policyRollouts, 1024);
  EXPECT_DOUBLE_EQ(p.sequencingColumns, 10.0 * 20 * 20);
  EXPECT_THAT(p.reason, HasSubstr("10 x 20"));
  // Just above the threshold (10 x 45: 20,250 columns) the search has the whole budget.
  GeneratorParams big = test::paramsOfSize(10, 45);
  const Instance large = generateInstance(big, 12);
  ASSERT_GT(10.0 * 45 * 45, kAutoProofColumns);
  const AutoPlan q = autoPlan(large, context());
  EXPECT_EQ(q.method, "lns");
  EXPECT_TRUE(q.startMethod == "bcrl" || q.startMethod == "cedf") << q.startMethod;
  EXPECT_THAT(q.reason, HasSubstr("whole budget"));
#ifdef HEADSTART_TEST_LEARNED
  // The learned start's model is the one trained at the largest size the instance reaches:
  // BC+RL's own (10 x 20) below 50 tasks, bcrl100 from 50, bcrl500 from 250.
  EXPECT_EQ(std::filesystem::path(q.model).filename(), "bcrl.pt");
  for (const auto& [agents, tasks, model] :
       {std::tuple{10, 60, "bcrl100.pt"}, std::tuple{4, 260, "bcrl500.pt"}}) {
    GeneratorParams sized = test::paramsOfSize(agents, tasks);
    sized.numObstacles = 0;
    const AutoPlan s = autoPlan(generateInstance(sized, 13), context());
    EXPECT_EQ(s.startMethod, "bcrl") << tasks;
    EXPECT_EQ(std::filesystem::path(s.model).filename(), model) << tasks;
  }
#endif
  // A start of the user's own is kept; another objective is the full MILP's.
  MethodContext own = context();
  own.startMethod = "edf";
  EXPECT_EQ(autoPlan(large, own).startMethod, "");
  MethodContext onTime = context();
  onTime.milp.objective = MilpObjective::OnTime;
  EXPECT_EQ(autoPlan(small, onTime).method, "milp");
  // Run, it records the plan and keeps the contract.
  MethodContext c = context();
  c.timeLimitSeconds = 20;
  const MethodResult r = runMethod("auto", small, c);
  checkContract(small, r, "auto 10 x 20");
  EXPECT_EQ(r.method, "auto");
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.plan->method, "lns+milp");
  EXPECT_EQ(r.plan->start, "cedf");
  EXPECT_EQ(toJson(*r.plan).at("policy_rollouts").get<int>(), 1024);
  EXPECT_EQ(r.status, SolveStatus::Optimal) << r.message;
  EXPECT_FALSE(r.bestStage.empty());
}

// Where CP-SAT is installed, auto decides on the size of CP-SAT's model after the windows
// prune it: a 10 x 20 site starts from CP-SAT's schedule and is proven (HiGHS where
// installed) to CBC's optimum; a tight 20 x 100 site starts from CP-SAT, repairs on CP-SAT,
// then LNS; a default 20 x 100 site (about 40,000 variables) keeps the LNS from the best
// start; another objective keeps the full MILP.
TEST(Methods, AutoStartsFromCpSatWhereItsPrunedModelIsSmall) {
  if (const std::string why = cpsatUnavailable(); !why.empty())
    GTEST_SKIP() << "CP-SAT is not installed here (" << why << ")";
  const Instance small = generateInstance(test::paramsOfSize(10, 20), 11);
  const AutoPlan p = autoPlan(small, context());
  EXPECT_EQ(p.method, "milp");
  EXPECT_EQ(p.startMethod, "cpsat");
  EXPECT_GT(p.cpsatVariables, 0.0);
  EXPECT_LE(p.cpsatVariables, kAutoCpSatVariables);
  EXPECT_THAT(p.reason, HasSubstr("CP-SAT's model has"));
  if (highsUnavailable().empty()) {
    EXPECT_EQ(p.solver, "highs");
  }
  MethodContext c = context();
  c.timeLimitSeconds = 60;
  const MethodResult r = runMethod("auto", small, c);
  checkContract(small, r, "auto 10 x 20 from CP-SAT");
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.plan->start, "cpsat");
  EXPECT_EQ(r.startSource, "cpsat");
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.message;
  // Differential: CBC alone proves the same optimum.
  MethodContext cold = context();
  cold.timeLimitSeconds = 120;
  const MethodResult cbc = runMethod("milp", small, cold);
  ASSERT_EQ(cbc.status, SolveStatus::Optimal);
  EXPECT_NEAR(r.makespan, cbc.makespan, 1e-6 * cbc.makespan);
  // The search from CP-SAT's start at its rounded optimum ends there (stop reason gap), its
  // bound never above the optimum, its schedule within what rounding adds of it.
  MethodContext viaLns = context();
  viaLns.startMethod = "cpsat";
  viaLns.timeLimitSeconds = 60;
  const MethodResult l = runMethod("lns", small, viaLns);
  checkContract(small, l, "lns from CP-SAT");
  EXPECT_EQ(l.startSource, "cpsat");
  ASSERT_TRUE(l.headStart.startBound);
  // (Or at the makespan lower bound, which proves it optimal outright.)
  EXPECT_TRUE(l.stopReason == StopReason::Gap || l.stopReason == StopReason::Bound) << l.stopReason;
  EXPECT_LE(*l.headStart.startBound, cbc.makespan + 1e-9);
  EXPECT_LE(l.makespan, cbc.makespan + (2.0 * small.numTasks() + 1.0) * 1e-4 + 1e-9);
  EXPECT_GE(l.makespan, cbc.makespan - 1e-6);

  GeneratorParams tight = test::paramsOfSize(20, 100);
  tight.deadlineSlack = 0.05;
  tight.releaseSlack = 0.05;
  tight.precedenceDensity = 0.4;
  tight.skillProbability = 0.5;
  const AutoPlan q = autoPlan(generateInstance(tight, 22), context());
  EXPECT_EQ(q.method, "lns");
  EXPECT_EQ(q.startMethod, "cpsat");
  EXPECT_EQ(q.repairEngine, "cpsat");
  // A tight 10 x 20 site: a MILP of a few hundred columns, proven cold.
  GeneratorParams tinyTight = test::paramsOfSize(10, 20);
  applySiteFamily(tinyTight, "tight");
  const Instance tiny = generateInstance(tinyTight, 24110);
  const AutoPlan t = autoPlan(tiny, context());
  EXPECT_EQ(t.method, "milp");
  EXPECT_EQ(t.startMethod, "") << t.reason;
  EXPECT_THAT(t.reason, HasSubstr("cold"));
  const MethodResult tinyRun = runMethod("auto", tiny, c);
  EXPECT_EQ(tinyRun.status, SolveStatus::Optimal) << tinyRun.message;
  const AutoPlan d = autoPlan(generateInstance(test::paramsOfSize(20, 100), 22), context());
  EXPECT_EQ(d.method, "lns");
  EXPECT_NE(d.startMethod, "cpsat");
  EXPECT_GT(d.cpsatVariables, kAutoCpSatVariables);
  MethodContext onTime = context();
  onTime.milp.objective = MilpObjective::OnTime;
  EXPECT_EQ(autoPlan(small, onTime).startMethod, "cedf");
}

TEST(Methods, ASearchWhoseStartRepairCannotFixTriesOthers) {
  // A start with every task on the first agent, all at once, and repair given 10 ms: the
  // sub-MILPs it needs cannot run in that time; the search goes on from other starts (each
  // with a quarter of what is left) and ends with a feasible schedule.
  GeneratorParams p = test::paramsOfSize(8, 30);
  p.deadlineSlack = 0.1;
  const Instance inst = generateInstance(p, 77);
  Schedule bad;
  for (int k = 0; k < inst.numTasks(); ++k) {
    int agent = 0;
    while (!inst.canDo(agent, k)) ++agent;
    bad.tasks.push_back({agent, 0.0, inst.duration(agent, k)});
  }
  ASSERT_FALSE(validateSchedule(inst, bad).feasible);
  MethodContext c = context();
  c.start = bad;
  c.repair.seconds = 0.01;
  c.timeLimitSeconds = 20;
  const MethodResult r = runMethod("repair", inst, c);
  checkContract(inst, r, "repair with restarts");
  ASSERT_TRUE(r.headStart.restarts) << r.message;
  EXPECT_TRUE(r.feasible) << toJson(r.headStart).dump();
  EXPECT_NE(r.startSource, "given");
  EXPECT_GE(r.headStart.restarts->size(), 1u);
  // Their order (docs/search.md, "Never giving up"): after a start that was not learned, the
  // learned policy's greedy rollout first, then cEDF's rollouts; where no model loads (a
  // build without libtorch) that try records its error and cEDF's rollouts come next.
  const auto& tries = *r.headStart.restarts;
  ASSERT_FALSE(tries.empty());
  if (tries.front().error.empty()) {
    EXPECT_EQ(tries.front().start.rfind("bcrl@1 (", 0), 0u) << tries.front().start;
  } else {
    EXPECT_EQ(tries.front().start, "bcrl");
    ASSERT_GE(tries.size(), 2u);
    EXPECT_EQ(tries[1].start.rfind("cedf@64 ", 0), 0u) << tries[1].start;
  }
  // With only the restarts no network makes (--repair-restarts heuristic): feasible too, and
  // no try is the learned policy's (a pipeline from cEDF is then non-learned throughout).
  c.repair.restarts = RestartMode::Heuristic;
  const MethodResult plain = runMethod("repair", inst, c);
  checkContract(inst, plain, "repair with heuristic restarts");
  ASSERT_TRUE(plain.headStart.restarts) << plain.message;
  EXPECT_TRUE(plain.feasible) << toJson(plain.headStart).dump();
  ASSERT_FALSE(plain.headStart.restarts->empty());
  for (const RestartReport& t : *plain.headStart.restarts) {
    EXPECT_EQ(t.start.find("bcrl"), std::string::npos) << t.start;
    EXPECT_TRUE(t.error.empty()) << t.error;
  }
  EXPECT_EQ(plain.headStart.restarts->front().start.rfind("cedf@64 ", 0), 0u)
      << plain.headStart.restarts->front().start;
  // Without restarts (--repair-restarts off) the same start ends without a feasible
  // schedule, and says so, within the budget.
  c.repair.restarts = RestartMode::Off;
  const MethodResult alone = runMethod("repair", inst, c);
  checkContract(inst, alone, "repair without restarts");
  EXPECT_FALSE(alone.headStart.restarts);
  EXPECT_FALSE(alone.feasible);
  EXPECT_EQ(alone.status, SolveStatus::NoSolution);
  EXPECT_EQ(alone.stopReason, StopReason::NoSolution);
  EXPECT_EQ(alone.startSource, "given");
}

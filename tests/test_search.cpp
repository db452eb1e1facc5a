// The search: sub-problems against the full MILP (every task freed, nothing freed), repair
// from every policy and from random sequences over seeds and sizes, an infeasible instance,
// and LNS (never worse than its start, repeatable for a seed under node caps).
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <stdexcept>

#include <set>

#include "fixtures.hpp"
#include "headstart/core/random.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/search/trust_region.hpp"

using namespace headstart;
using ::testing::HasSubstr;

namespace {

std::vector<std::vector<int>> sequencesOf(const Instance& inst, const Schedule& s) {
  return agentSequences(s, inst.numAgents());
}

// Random sequences: each task to a random able agent, in a random order.
Schedule randomSchedule(const Instance& inst, Rng& rng) {
  std::vector<std::vector<int>> seqs(inst.numAgents());
  std::vector<int> order(inst.numTasks());
  for (int k = 0; k < inst.numTasks(); ++k) order[k] = k;
  for (std::size_t n = order.size(); n > 1; --n) std::swap(order[n - 1], order[rng.below(n)]);
  for (int k : order) {
    std::vector<int> able;
    for (int i = 0; i < inst.numAgents(); ++i)
      if (inst.canDo(i, k)) able.push_back(i);
    seqs[able[rng.below(able.size())]].push_back(k);
  }
  // Timed ignoring order constraints, so that any order can be written down.
  const TimingResult t = timeSequences(inst, seqs, OrderHandling::Ignore);
  return t.schedule;
}

}  // namespace

TEST(Search, StateRemovesInsertsAndTimesThroughTheEngine) {
  const GeneratedInstance g = generateWithWitness(test::paramsOfSize(3, 8), 5);
  const Instance& inst = g.instance;
  SearchState state(inst, g.witness);
  EXPECT_TRUE(state.unscheduled().empty());
  const TimingResult whole = state.timed();
  ASSERT_TRUE(whole.complete) << whole.problem;
  EXPECT_EQ(whole.schedule,
            timeSequences(inst, state.sequences(), OrderHandling::Respect).schedule);
  const int k = 0, agent = state.agentOf(0);
  state.remove(k);
  EXPECT_EQ(state.agentOf(k), -1);
  EXPECT_EQ(state.unscheduled(), std::vector<int>{k});
  EXPECT_FALSE(state.timed().complete);
  EXPECT_EQ(state.timed().schedule.tasks[k].agent, -1);
  state.insert(agent, 0, k);
  EXPECT_TRUE(state.timed().complete);
  EXPECT_THROW(state.insert(agent, 0, k), std::invalid_argument);
}

namespace {

// insertCheapest without its lower-bound pruning: every candidate position (the same ones it
// considers) re-timed whole, the first least cost kept.
bool insertByRetimingEveryPosition(SearchState& state, int k) {
  const Instance& inst = state.instance();
  const Schedule current = state.timed().schedule;
  InsertionCost best;
  int bestAgent = -1;
  std::size_t bestPos = 0;
  for (int i = 0; i < inst.numAgents(); ++i) {
    if (!inst.canDo(i, k)) continue;
    const std::vector<int> seq = state.sequences()[i];
    for (std::size_t pos = 0; pos <= seq.size(); ++pos) {
      if (pos + 1 < seq.size() && current.tasks[seq[pos]].agent >= 0 &&
          current.tasks[seq[pos]].finish < inst.task(k).releaseSeconds)
        continue;
      const bool lastUseful = pos > 0 && current.tasks[seq[pos - 1]].agent >= 0 &&
                              current.tasks[seq[pos - 1]].finish > inst.task(k).deadlineSeconds;
      state.insert(i, pos, k);
      const TimingResult timed = state.timed();
      state.remove(k);
      if (timed.schedule.tasks[k].agent >= 0) {
        const InsertionCost c = insertionCost(inst, timed.schedule);
        if (bestAgent < 0 || c < best) best = c, bestAgent = i, bestPos = pos;
      }
      if (lastUseful) break;
    }
  }
  if (bestAgent < 0) return false;
  state.insert(bestAgent, bestPos, k);
  return true;
}

}  // namespace

// The pruned insertion (a position is timed only when a cheap lower bound of its cost can
// still beat the best) chooses what timing every position chooses, over many states.
TEST(Search, CheapestInsertionChoosesWhatRetimingEveryPositionChooses) {
  int insertions = 0;
  for (int seed = 1; seed <= test::seeds(24, 6); ++seed) {
    const Instance inst = generateInstance(
        seed % 2 ? test::paramsOfSize(6, 30) : test::paramsOfSize(8, 45), 4100 + seed);
    Rng rng(static_cast<std::uint64_t>(seed));
    SearchState a(inst, makeHeuristicPolicy(seed % 3 ? "cedf" : "edf")->schedule(inst));
    std::vector<int> freed;
    for (int n = 0; n < 6; ++n) {
      const int k = static_cast<int>(rng.below(static_cast<std::uint64_t>(inst.numTasks())));
      if (a.agentOf(k) >= 0) {
        a.remove(k);
        freed.push_back(k);
      }
    }
    for (int k : a.unscheduled())
      if (std::find(freed.begin(), freed.end(), k) == freed.end()) freed.push_back(k);
    SearchState b = a;
    for (int k : freed) {
      const bool placedA = insertCheapest(a, k, 0.0, rng);
      const bool placedB = insertByRetimingEveryPosition(b, k);
      ASSERT_EQ(placedA, placedB) << "seed " << seed << " task " << k;
      ASSERT_EQ(a.sequences(), b.sequences()) << "seed " << seed << " task " << k;
      ++insertions;
    }
  }
  EXPECT_GT(insertions, 30);
}

// The insertion evaluator against timing the whole state, at every position of every able
// agent: states with dense order constraints and many tasks out (so that many are blocked,
// waiting for the task or for others), the cost the same to rounding, "untimed" exactly where
// the whole timing leaves the task out, and "unknown" (the caller times the whole) rare.
TEST(Search, TheInsertionEvaluatorAgreesWithTimingTheWholeState) {
  int costs = 0, untimed = 0, unknown = 0, unblocked = 0;
  for (int seed = 1; seed <= test::seeds(30, 8); ++seed) {
    GeneratorParams params = test::paramsOfSize(5 + seed % 4, 24 + seed % 3 * 8);
    params.precedenceDensity = 0.3 + 0.1 * (seed % 5);
    const Instance inst = generateInstance(params, 7300 + seed);
    Rng rng(static_cast<std::uint64_t>(seed));
    SearchState state(inst, makeHeuristicPolicy(seed % 2 ? "cedf" : "edf")->schedule(inst));
    const int out = 1 + static_cast<int>(rng.below(8));
    for (int n = 0; n < out; ++n)
      state.remove(static_cast<int>(rng.below(static_cast<std::uint64_t>(inst.numTasks()))));
    for (int k : state.unscheduled()) {
      const Schedule current = state.timed().schedule;
      InsertionEvaluator evaluator(state, current, k);
      for (int i = 0; i < inst.numAgents(); ++i) {
        if (!inst.canDo(i, k)) continue;
        for (std::size_t pos = 0; pos <= state.sequences()[i].size(); ++pos) {
          InsertionCost got;
          const auto outcome = evaluator.evaluate(i, pos, got);
          SearchState whole = state;
          whole.insert(i, pos, k);
          const TimingResult timed = whole.timed();
          const bool kTimed = timed.schedule.tasks[k].agent >= 0;
          const std::string where =
              fmt::format("seed {} task {} agent {} position {}", seed, k, i, pos);
          if (outcome == InsertionEvaluator::Outcome::Unknown) {
            ++unknown;
            continue;
          }
          ASSERT_EQ(outcome == InsertionEvaluator::Outcome::Untimed, !kTimed) << where;
          if (!kTimed) {
            ++untimed;
            continue;
          }
          ++costs;
          const InsertionCost want = insertionCost(inst, timed.schedule);
          ASSERT_NEAR(got.late, want.late, 1e-6) << where;
          ASSERT_NEAR(got.span, want.span, 1e-9) << where;
          ASSERT_NEAR(got.total, want.total, 1e-6) << where;
          const InsertionCost before = insertionCost(inst, current);
          if (want.late < before.late - kUnplacedSeconds - 1.0) ++unblocked;
        }
      }
      // Put it back where it was cheapest, so that later tasks see a fuller state.
      insertCheapest(state, k, 0.0, rng);
    }
  }
  EXPECT_GT(costs, 500);
  EXPECT_GT(untimed, 0);
  EXPECT_GT(unblocked, 0) << "no insertion timed a task that waited for it";
  EXPECT_LT(unknown, costs / 10) << unknown << " unknown of " << costs + untimed + unknown;
}

TEST(Search, EveryTaskFreedGivesTheFullMilpsOptimum) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(3, 6), seed);
    MilpSolveOptions o;
    const MilpScheduleResult full = solveSchedulingMilp(inst, o);
    ASSERT_EQ(full.solve.status, SolveStatus::Optimal) << seed;
    const std::vector<std::vector<int>> none(inst.numAgents());
    const std::vector<char> all(inst.numTasks(), 1);
    SubproblemOptions so;
    so.nodeLimit = 0;
    so.changePenaltySeconds = 0.0;
    so.totalFinishWeight = 0.0;
    so.timeLimitSeconds = 30;
    const SubproblemResult sub = solveSubproblem(inst, none, all, so);
    ASSERT_EQ(sub.status, SolveStatus::Optimal) << seed;
    EXPECT_NEAR(sub.objective, full.solve.objective, 1e-6) << seed;
    ASSERT_TRUE(sub.schedule);
    EXPECT_TRUE(validateSchedule(inst, *sub.schedule).feasible);
    EXPECT_NEAR(makespan(*sub.schedule), full.solve.objective, 1e-6) << seed;
  }
}

TEST(Search, NothingFreedReturnsTheFixedSchedule) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const GeneratedInstance g = generateWithWitness(test::paramsOfSize(4, 10), seed);
    const Instance& inst = g.instance;
    const auto base = sequencesOf(inst, g.witness);
    const Schedule fixed = timeSequences(inst, base, OrderHandling::Respect).schedule;
    const SubproblemResult sub =
        solveSubproblem(inst, base, std::vector<char>(inst.numTasks(), 0), SubproblemOptions{});
    ASSERT_TRUE(sub.schedule) << sub.message;
    EXPECT_EQ(*sub.schedule, fixed);
    EXPECT_EQ(sub.numIntegers, 0);
    EXPECT_NEAR(sub.objective, makespan(fixed), 1e-6);
  }
}

TEST(Search, SubproblemStartFitsAndTheResultIsNoWorse) {
  const GeneratedInstance g = generateWithWitness(test::paramsOfSize(5, 12), 3);
  const Instance& inst = g.instance;
  const Schedule start = g.witness;
  const auto seqs = sequencesOf(inst, start);
  std::vector<char> freed(inst.numTasks(), 0);
  for (int k : {1, 4, 7, 9}) freed[k] = 1;
  auto base = seqs;
  for (auto& s : base) std::erase_if(s, [&](int k) { return freed[k] != 0; });
  const SubproblemMilp milp(inst, base, freed);
  const Schedule timed = timeSequences(inst, seqs, OrderHandling::Respect).schedule;
  EXPECT_FALSE(milp.valuesOf(timed).empty());
  const auto worst = milp.model().worstViolation(milp.valuesOf(timed));
  EXPECT_LT(worst.first, 1e-6) << worst.second;
  const SubproblemResult r = solveSubproblem(inst, base, freed, SubproblemOptions{}, &timed);
  ASSERT_TRUE(r.schedule);
  EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
  EXPECT_LE(makespan(*r.schedule), makespan(timed) + 1e-6);
}

TEST(Search, RepairMakesEveryPolicysScheduleFeasible) {
  std::vector<std::unique_ptr<Policy>> policies;
  std::vector<std::string> names = {"edf", "cedf"};
#ifdef HEADSTART_TEST_LEARNED
  names.insert(names.end(), {"bc", "bcrl"});
#endif
  for (const auto& name : names) policies.push_back(makePolicy(name));
  int repaired = 0, wereInfeasible = 0;
  const int few = test::seeds(4, 2);
  for (const auto& [agents, tasks, seeds] :
       {std::tuple{3, 6, few}, std::tuple{5, 10, few}, std::tuple{10, 20, 1}})
    for (std::uint64_t seed = 100; seed < 100u + seeds; ++seed) {
      const Instance inst = generateInstance(test::paramsOfSize(agents, tasks), seed);
      Rng rng(seed);
      std::vector<Schedule> starts;
      for (const auto& p : policies) starts.push_back(p->schedule(inst));
      starts.push_back(randomSchedule(inst, rng));
      for (const Schedule& s : starts) {
        // Node caps, not time caps, decide: the same answer on a slow (sanitizer) build.
        RepairOptions ro;
        ro.sub.timeLimitSeconds = 300;
        ro.timeLimitSeconds = 3000;
        const RepairResult r = repairSchedule(inst, s, ro);
        ASSERT_TRUE(r.schedule) << agents << "x" << tasks << " seed " << seed << ": " << r.message;
        const ValidationReport v = validateSchedule(inst, *r.schedule);
        EXPECT_TRUE(v.feasible);
        wereInfeasible += r.startFeasible ? 0 : 1;
        ++repaired;
        if (r.startFeasible) {
          EXPECT_EQ(*r.schedule, s);
        }
      }
    }
  EXPECT_EQ(repaired, (2 * few + 1) * static_cast<int>(names.size() + 1));
  EXPECT_GT(wereInfeasible,
            test::kUnderSanitizer ? 4 : 10);  // the test exercises repair, not only feasible starts
}

TEST(Search, ALargeEnoughTrustRegionHasTheFullMilpsOptimum) {
  // Predict-and-search's trust region, differential: with delta as large as the region the
  // row restricts nothing, so the optimum is the full MILP's; with delta 0 every task of the
  // region keeps its predicted agent and the optimum can only be worse. The "prediction" is
  // random here (the row does not care where it came from).
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(5, 2)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(3, 7), 40 + seed);
    const SchedulingMilp milp(inst, Formulation::Strong, MilpObjective::Makespan);
    const MilpScheduleResult full = solveSchedulingMilp(inst, MilpSolveOptions{});
    ASSERT_EQ(full.solve.status, SolveStatus::Optimal) << seed;
    Rng rng(seed);
    std::vector<double> p(static_cast<std::size_t>(inst.numAgents() * inst.numTasks()));
    for (double& v : p) v = rng.uniform();
    SolverOptions so;
    so.timeLimitSeconds = 60;
    for (const int delta : {5, 0}) {
      const TrustRegion region =
          trustRegionFrom(milp, p, inst.numAgents(), inst.numTasks(), 5, delta);
      ASSERT_EQ(region.tasks.size(), 5u);
      for (std::size_t n = 1; n < region.certainty.size(); ++n)
        EXPECT_GE(region.certainty[n - 1], region.certainty[n]);
      const MilpModel model = withTrustRegion(milp, region);
      EXPECT_EQ(model.rows.size(), milp.model().rows.size() + 1);
      const SolveResult r = makeSolver("cbc")->solve(model, so, nullptr);
      if (delta == 5) {
        ASSERT_EQ(r.status, SolveStatus::Optimal) << seed;
        EXPECT_NEAR(r.objective, full.solve.objective, 1e-6) << seed;
        continue;
      }
      if (r.status == SolveStatus::Infeasible) continue;  // nothing keeps all five
      ASSERT_EQ(r.status, SolveStatus::Optimal) << seed;
      EXPECT_GE(r.objective, full.solve.objective - 1e-6) << seed;
      const SchedulingMilp::ReadBack back = milp.scheduleFrom(r.solution);
      ASSERT_EQ(back.problem, "");
      EXPECT_TRUE(validateSchedule(inst, back.schedule).feasible);
      for (std::size_t n = 0; n < region.tasks.size(); ++n)
        EXPECT_EQ(back.schedule.tasks[region.tasks[n]].agent, region.agents[n]) << seed;
    }
  }
  const Instance inst = generateInstance(test::paramsOfSize(3, 7), 41);
  const SchedulingMilp milp(inst, Formulation::Strong, MilpObjective::Makespan);
  EXPECT_THROW(trustRegionFrom(milp, {0.5}, 3, 7, 5, 1), std::invalid_argument);
  // Delta is clamped to the region, the region to the tasks.
  const TrustRegion all = trustRegionFrom(milp, std::vector<double>(21, 1.0 / 3), inst.numAgents(),
                                          inst.numTasks(), 100, 500);
  EXPECT_LE(all.tasks.size(), 7u);
  EXPECT_EQ(all.delta, static_cast<int>(all.tasks.size()));
}

TEST(Search, AnInfeasibleInstanceGetsAClearAnswer) {
  // One agent, two tasks that must both run in [0, 12] and take 10 s each.
  InstanceData d = test::smallSite();
  d.obstacles.clear();
  d.agents.resize(1);
  d.tasks.resize(2);
  for (auto& t : d.tasks) t.durationSeconds.resize(1);
  d.tasks[0] = {"t0", {2, 3}, 0, 12, {10}};
  d.tasks[1] = {"t1", {2, 4}, 0, 12, {10}};
  const Instance inst = test::plannedSmall(d);
  const Schedule start = makeHeuristicPolicy("cedf")->schedule(inst);
  const RepairResult r = repairSchedule(inst, start);
  EXPECT_FALSE(r.schedule);
  EXPECT_TRUE(r.provenInfeasible);
  EXPECT_THAT(r.message, HasSubstr("infeasible"));
}

TEST(Search, LnsIsNeverWorseAndRepeatsForASeed) {
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(3, 1)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(6, 14), seed);
    const RepairResult rep = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst));
    ASSERT_TRUE(rep.schedule);
    LnsOptions o;
    o.seed = seed;
    o.maxIterations = 12;
    o.timeLimitSeconds = 1e6;  // the node caps and the iteration count decide
    o.sub.timeLimitSeconds = 1e6;
    o.sub.nodeLimit = 200;
    const LnsResult a = improveByLns(inst, *rep.schedule, o);
    const LnsResult b = improveByLns(inst, *rep.schedule, o);
    EXPECT_EQ(a.schedule, b.schedule) << seed;
    EXPECT_EQ(a.iterations, 12);
    EXPECT_TRUE(validateSchedule(inst, a.schedule).feasible);
    EXPECT_LE(a.makespan, makespan(*rep.schedule) + 1e-9);
    EXPECT_DOUBLE_EQ(a.makespan, makespan(a.schedule));
    for (std::size_t n = 1; n < a.trajectory.size(); ++n)
      EXPECT_LT(a.trajectory[n].objective, a.trajectory[n - 1].objective);
  }
  {
    // Above 40 tasks insertion steps run between the sub-MILPs: still never worse, still
    // the same schedule for a seed.
    const Instance inst = generateInstance(test::paramsOfSize(8, 45), 5);
    const RepairResult rep = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst));
    ASSERT_TRUE(rep.schedule) << rep.message;
    LnsOptions o;
    o.maxIterations = 3;
    o.timeLimitSeconds = 1e6;
    o.sub.timeLimitSeconds = 1e6;
    o.sub.nodeLimit = 100;
    const LnsResult a = improveByLns(inst, *rep.schedule, o);
    const LnsResult b = improveByLns(inst, *rep.schedule, o);
    EXPECT_EQ(a.schedule, b.schedule);
    EXPECT_EQ(a.insertionSteps, 3 * 50);
    EXPECT_TRUE(validateSchedule(inst, a.schedule).feasible);
    EXPECT_LE(a.makespan, makespan(*rep.schedule) + 1e-9);
    o.insertionsPerMilp = 0;
    EXPECT_EQ(improveByLns(inst, *rep.schedule, o).insertionSteps, 0);
  }
  const Instance inst = generateInstance(test::paramsOfSize(3, 6), 1);
  Schedule bad = makeHeuristicPolicy("edf")->schedule(inst);
  bad.tasks[0].start += 1000, bad.tasks[0].finish += 1000;
  EXPECT_THROW(improveByLns(inst, bad, LnsOptions{}), std::invalid_argument);
}

TEST(Search, SoftDeadlineRepairOnLargerInstances) {
  // Above 40 tasks repair goes through lateness-priced sub-MILPs (here with ruin and recreate
  // turned off, so that they alone must do it); cEDF's schedules of these two instances need
  // them (their late tasks do not fit back by insertion alone).
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(2, 1)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(6, 45), seed);
    const Schedule start = makeHeuristicPolicy("cedf")->schedule(inst);
    ASSERT_FALSE(validateSchedule(inst, start).feasible) << seed;
    RepairOptions ro;
    ro.sub.timeLimitSeconds = 300;  // node caps decide
    ro.timeLimitSeconds = 3000;
    ro.descentStall = 0;
    const RepairResult r = repairSchedule(inst, start, ro);
    ASSERT_TRUE(r.schedule) << seed << ": " << r.message;
    EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
    EXPECT_GE(r.rounds, 1);
    EXPECT_GT(r.violatedTasks, 0);
  }
}

// Soft deadlines with the lateness capped (repair above 200 tasks): no task finishes later
// than its deadline or than it does in the start, the start fits the smaller model, and
// lateness does not grow.
TEST(Search, CappedSoftSubproblemsKeepEveryTaskNoLaterThanItWas) {
  int solved = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(6, 45), seed);
    const Schedule start = makeHeuristicPolicy("cedf")->schedule(inst);
    std::vector<int> late;
    bool complete = true;
    for (int k = 0; k < inst.numTasks(); ++k) {
      complete = complete && start.tasks[k].agent >= 0;
      if (start.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6) late.push_back(k);
    }
    if (!complete || late.empty()) continue;
    std::vector<char> freed(inst.numTasks(), 0);
    Rng rng(seed);
    for (std::size_t n = 0; n < std::min<std::size_t>(late.size(), 2); ++n) freed[late[n]] = 1;
    for (int n = 0; n < 4; ++n) freed[rng.below(static_cast<std::uint64_t>(inst.numTasks()))] = 1;
    SearchState base(inst, start);
    for (int k = 0; k < inst.numTasks(); ++k)
      if (freed[k]) base.remove(k);
    SubproblemOptions o;
    o.lateWeight = 100.0;
    o.nodeLimit = 200;
    o.timeLimitSeconds = 300;  // the node cap decides
    const SubproblemResult open = solveSubproblem(inst, base.sequences(), freed, o, &start);
    o.capLateness = true;
    const SubproblemResult capped = solveSubproblem(inst, base.sequences(), freed, o, &start);
    EXPECT_LT(capped.numIntegers, open.numIntegers) << seed;
    ASSERT_TRUE(capped.schedule) << seed << ": " << capped.message;
    double before = 0.0, after = 0.0;
    for (int k = 0; k < inst.numTasks(); ++k) {
      const double d = inst.task(k).deadlineSeconds;
      EXPECT_LE(capped.schedule->tasks[k].finish, std::max(d, start.tasks[k].finish) + 1e-5)
          << seed << " task " << k;
      before += std::max(0.0, start.tasks[k].finish - d);
      after += std::max(0.0, capped.schedule->tasks[k].finish - d);
    }
    EXPECT_LE(after, before + 1e-5) << seed;
    ++solved;
  }
  EXPECT_GE(solved, 2);
}

TEST(Search, RuinAndRecreateRepairsLargeInstancesFromEveryStart) {
  // Above 40 tasks repair first re-inserts tasks where lateness grows least (no MILP). Over
  // seeds and sizes, from heuristic and random starts: the result validates, a start that
  // was feasible comes back unchanged, and the same inputs give the same schedule (the
  // descent stops on lateness 0 or on its stall count, not on time, with this budget).
  int descended = 0;
  for (const auto& [agents, tasks, seed] : {std::tuple{8, 45, 1}, std::tuple{12, 50, 2},
                                            std::tuple{12, 60, 3}, std::tuple{20, 100, 4}}) {
    const Instance inst = generateInstance(test::paramsOfSize(agents, tasks), seed);
    Rng rng(seed);
    std::vector<Schedule> starts = {makeHeuristicPolicy("edf")->schedule(inst),
                                    makeHeuristicPolicy("cedf")->schedule(inst),
                                    randomSchedule(inst, rng)};
    for (std::size_t n = 0; n < starts.size(); ++n) {
      RepairOptions ro;
      ro.sub.timeLimitSeconds = 300;
      ro.timeLimitSeconds = 3000;
      const RepairResult r = repairSchedule(inst, starts[n], ro);
      ASSERT_TRUE(r.schedule) << agents << "x" << tasks << " start " << n << ": " << r.message;
      EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
      if (r.startFeasible) {
        EXPECT_EQ(*r.schedule, starts[n]);
        continue;
      }
      descended += r.descentIterations > 0 ? 1 : 0;
      if (n == 2) {  // repeatable
        const RepairResult again = repairSchedule(inst, starts[n], ro);
        ASSERT_TRUE(again.schedule);
        EXPECT_EQ(*again.schedule, *r.schedule);
      }
    }
  }
  EXPECT_GE(descended, 6);
}

// The descent raced over two processes (--threads 2): a feasible schedule the validator
// accepts, from the same starts as above, and no racer process left behind.
TEST(Search, RacedDescentRepairsAndLeavesNoProcessBehind) {
  for (const auto& [agents, tasks, seed] : {std::tuple{8, 45, 1}, std::tuple{20, 100, 4}}) {
    const Instance inst = generateInstance(test::paramsOfSize(agents, tasks), seed);
    Rng rng(seed);
    for (const Schedule& start :
         {makeHeuristicPolicy("cedf")->schedule(inst), randomSchedule(inst, rng)}) {
      if (validateSchedule(inst, start).feasible) continue;
      RepairOptions ro;
      ro.workers = 2;
      ro.sub.timeLimitSeconds = 300;
      ro.timeLimitSeconds = 3000;
      const RepairResult r = repairSchedule(inst, start, ro);
      ASSERT_TRUE(r.schedule) << agents << "x" << tasks << ": " << r.message;
      EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
      EXPECT_GT(r.descentIterations, 0);
      // Every racer was waited for: this process has no child left.
      EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
      EXPECT_EQ(errno, ECHILD);
    }
  }
}

// RepairOptions::racerStart: racer 1 asks for its own start, in its own process (seen here
// through a file it writes, since a racer's memory is its own), and this process does not.
// A racer whose start cannot be made (an exception, a schedule of the wrong size) descends
// from the start, and the repair still ends feasible.
TEST(Search, ARacerDescendsFromItsOwnStartWhereOneIsGiven) {
  const Instance inst = generateInstance(test::paramsOfSize(8, 45), 1);
  Rng rng(1);
  const Schedule start = randomSchedule(inst, rng);
  ASSERT_FALSE(validateSchedule(inst, start).feasible);
  const std::string mark = ::testing::TempDir() + "racer-start-" + std::to_string(::getpid());
  for (int variant = 0; variant < 3; ++variant) {
    std::remove(mark.c_str());
    RepairOptions ro;
    ro.workers = 2;
    ro.sub.timeLimitSeconds = 300;
    ro.timeLimitSeconds = 3000;
    ro.racerStart = [&](int racer) {
      if (FILE* f = std::fopen(mark.c_str(), "w")) {
        std::fprintf(f, "%d %d\n", racer, static_cast<int>(::getpid()));
        std::fclose(f);
      }
      if (variant == 1) throw std::runtime_error("no start here");
      if (variant == 2) return Schedule{};
      return makeHeuristicPolicy("cedf")->schedule(inst);
    };
    const RepairResult r = repairSchedule(inst, start, ro);
    ASSERT_TRUE(r.schedule) << "variant " << variant << ": " << r.message;
    EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible) << variant;
    FILE* f = std::fopen(mark.c_str(), "r");
    ASSERT_NE(f, nullptr) << "racer 1 never asked for its start (variant " << variant << ")";
    int racer = -1, pid = -1;
    EXPECT_EQ(std::fscanf(f, "%d %d", &racer, &pid), 2);
    std::fclose(f);
    EXPECT_EQ(racer, 1);
    EXPECT_NE(pid, static_cast<int>(::getpid())) << "made in this process, not the racer's";
    EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
    EXPECT_EQ(errno, ECHILD);
  }
  // One process: no racer, no second start.
  std::remove(mark.c_str());
  RepairOptions one;
  one.racerStart = [&](int) -> Schedule {
    ADD_FAILURE() << "a racer start asked for with one worker";
    return {};
  };
  EXPECT_TRUE(repairSchedule(inst, start, one).schedule);
  std::remove(mark.c_str());
}

// Deterministic repair (`--deterministic`): its sub-solves end on their node caps, not on their
// own wall-clock caps, so a 1 ms cap (far below any CBC solve) gives the schedule that a 300 s
// cap gives, in as many rounds and descent steps (the descent cools by its steps, not the
// clock); and two racers are not raced (no racer asks for its start). On starts repaired by
// the hard widening's sub-MILPs (10 x 20: 5 and 2 rounds) and by the descent alone (8 x 45).
TEST(Search, DeterministicRepairEndsItsSubSolvesOnNodeCaps) {
  int repairedByMilp = 0;
  for (const auto& [agents, tasks, seed] :
       {std::tuple{10, 20, 101}, std::tuple{10, 20, 103}, std::tuple{8, 45, 5}}) {
    const Instance inst = generateInstance(test::paramsOfSize(agents, tasks), seed);
    const Schedule start = makeHeuristicPolicy("cedf")->schedule(inst);
    RepairOptions slow;
    slow.deterministic = true;
    slow.timeLimitSeconds = 3000;
    slow.sub.timeLimitSeconds = 300;
    RepairOptions fast = slow;
    fast.sub.timeLimitSeconds = 1e-3;
    fast.workers = 2;
    // A racer would ask for its start in its own process: seen through a file it writes.
    const std::string mark =
        ::testing::TempDir() + "deterministic-racer-" + std::to_string(::getpid());
    std::remove(mark.c_str());
    fast.racerStart = [&](int) -> Schedule {
      if (FILE* f = std::fopen(mark.c_str(), "w")) std::fclose(f);
      return {};
    };
    const RepairResult a = repairSchedule(inst, start, slow);
    const RepairResult b = repairSchedule(inst, start, fast);
    SCOPED_TRACE(::testing::Message() << agents << " x " << tasks << " seed " << seed);
    ASSERT_FALSE(a.startFeasible);
    ASSERT_TRUE(a.schedule) << a.message;
    ASSERT_TRUE(b.schedule) << b.message;
    EXPECT_EQ(*a.schedule, *b.schedule);
    EXPECT_EQ(a.rounds, b.rounds);
    EXPECT_EQ(a.descentIterations, b.descentIterations);
    EXPECT_TRUE(validateSchedule(inst, *b.schedule).feasible);
    EXPECT_FALSE(std::filesystem::exists(mark)) << "a racer start asked for in deterministic mode";
    std::remove(mark.c_str());
    repairedByMilp += a.rounds > 0;
  }
  EXPECT_GT(repairedByMilp, 0) << "no start needed a sub-MILP: the test shows nothing";
}

// Each neighbourhood is tried once before any is tried twice (sequential search and the
// parallel one's dispatch): as many sub-MILPs as neighbourhoods try each exactly once.
TEST(Search, EachNeighbourhoodIsTriedBeforeAnyIsTriedTwice) {
  const Instance inst = generateInstance(test::paramsOfSize(6, 14), 3);
  const RepairResult rep = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst));
  ASSERT_TRUE(rep.schedule);
  for (int workers : {1, 2})
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      LnsOptions o;
      o.seed = seed;
      o.workers = workers;
      o.maxIterations = static_cast<long long>(lnsNeighbourhoodNames().size());
      o.timeLimitSeconds = 1e6;
      o.sub.timeLimitSeconds = 1e6;
      o.sub.nodeLimit = 20;
      const LnsResult r = improveByLns(inst, *rep.schedule, o);
      ASSERT_EQ(r.neighbourhoods.size(), lnsNeighbourhoodNames().size());
      for (const auto& h : r.neighbourhoods)
        EXPECT_EQ(h.tries, 1) << h.name << " workers " << workers << " seed " << seed;
    }
}

TEST(Search, APredictedNeighbourhoodFreesDoubtedTasksAndKeepsLnsRepeatable) {
  const Instance inst = generateInstance(test::paramsOfSize(5, 12), 77);
  const int A = inst.numAgents(), T = inst.numTasks();
  const RepairResult rep = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst));
  ASSERT_TRUE(rep.schedule);
  // A prediction that agrees with the incumbent everywhere except on task 4.
  std::vector<double> p(static_cast<std::size_t>(A) * T, 0.0);
  for (int k = 0; k < T; ++k) p[rep.schedule->tasks[k].agent * T + k] = 1.0;
  p[rep.schedule->tasks[4].agent * T + 4] = 0.0;
  const NeighbourhoodChooser choose = predictedNeighbourhood(p, A, T);
  Rng rng(5);
  int seededAtFour = 0;
  for (int draw = 0; draw < 50; ++draw) {
    const std::vector<int> freed = choose(inst, *rep.schedule, 4, rng);
    ASSERT_EQ(freed.size(), 4u);
    EXPECT_EQ(std::set<int>(freed.begin(), freed.end()).size(), 4u);
    seededAtFour += freed.front() == 4;
  }
  // Weight 1.05 for the doubted task against 0.05 for each other: most draws start there.
  EXPECT_GT(seededAtFour, 25);
  EXPECT_THROW(predictedNeighbourhood(std::vector<double>(3, 0.0), A, T), std::invalid_argument);
  LnsOptions o;
  o.seed = 3;
  o.maxIterations = 10;
  o.timeLimitSeconds = 1e6;
  o.sub.timeLimitSeconds = 1e6;
  o.sub.nodeLimit = 200;
  o.learned = choose;
  const LnsResult a = improveByLns(inst, *rep.schedule, o);
  const LnsResult b = improveByLns(inst, *rep.schedule, o);
  EXPECT_EQ(a.schedule, b.schedule);
  EXPECT_TRUE(validateSchedule(inst, a.schedule).feasible);
  EXPECT_LE(a.makespan, makespan(*rep.schedule) + 1e-9);
  EXPECT_EQ(a.neighbourhoods.back().name, "learned");
}

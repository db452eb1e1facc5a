// The validator (one hand-made violation per constraint type), the timing engine checked by
// the validator over many random sequences, the quality score, and the heuristics.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include <set>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/random.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/schedule/itinerary.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;
using ::testing::HasSubstr;

namespace {

// Two agents, three tasks on an open 20 x 20 site; t2 must wait 2 s after t0.
Instance openSite() {
  InstanceData d = headstart::test::smallSite();
  d.obstacles.clear();
  d.order = {{0, 2, 2.0}};
  return headstart::test::plannedSmall(d);
}

Schedule timedByEngine(const Instance& inst, std::vector<std::vector<int>> seqs) {
  const TimingResult r = timeSequences(inst, seqs, OrderHandling::Respect);
  EXPECT_TRUE(r.complete) << r.problem;
  return r.schedule;
}

// The only infeasible task and its reasons.
std::pair<int, std::string> onlyViolation(const Instance& inst, const Schedule& s) {
  const ValidationReport r = validateSchedule(inst, s);
  int bad = -1, count = 0;
  std::string reasons;
  for (int k = 0; k < inst.numTasks(); ++k)
    if (!r.tasks[k].feasible) {
      bad = k, ++count;
      for (const auto& why : r.tasks[k].reasons) reasons += why + "; ";
    }
  EXPECT_EQ(count, 1) << reasons;
  EXPECT_FALSE(r.feasible);
  return {bad, reasons};
}

}  // namespace

TEST(Validator, EngineScheduleIsFeasible) {
  const Instance inst = openSite();
  const Schedule s = timedByEngine(inst, {{0, 2, 1}, {}});
  const ValidationReport r = validateSchedule(inst, s);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.numFeasible, 3);
  EXPECT_DOUBLE_EQ(r.makespan, makespan(s));
}

TEST(Validator, FlagsADeadlineMiss) {
  InstanceData d = openSite().data();
  d.tasks[1].deadlineSeconds = 30;
  const Instance inst(d);
  const auto [k, why] = onlyViolation(inst, timedByEngine(inst, {{0, 2, 1}, {}}));
  EXPECT_EQ(k, 1);
  EXPECT_THAT(why, HasSubstr("after its deadline 30"));
}

TEST(Validator, FlagsAnEarlyStartBeforeRelease) {
  const Instance inst = [] {
    InstanceData d = openSite().data();
    d.tasks[1].releaseSeconds = 60;
    return Instance(d);
  }();
  Schedule s = timedByEngine(inst, {{0, 2, 1}, {}});
  s.tasks[1].start = 50, s.tasks[1].finish = 54;
  const auto [k, why] = onlyViolation(inst, s);
  EXPECT_EQ(k, 1);
  EXPECT_THAT(why, HasSubstr("before its release 60"));
}

TEST(Validator, FlagsABrokenOrderWait) {
  const Instance inst = openSite();
  Schedule s = timedByEngine(inst, {{0, 1}, {2}});
  s.tasks[2].start = s.tasks[0].finish + 1.0;  // needs 2 s of wait
  s.tasks[2].finish = s.tasks[2].start + inst.duration(1, 2);
  const auto [k, why] = onlyViolation(inst, s);
  EXPECT_EQ(k, 2);
  EXPECT_THAT(why, HasSubstr("before \"t0\" finishes"));
}

TEST(Validator, FlagsMissingTravelAndOverlap) {
  const Instance inst = openSite();
  Schedule s = timedByEngine(inst, {{0, 1}, {2}});
  s.tasks[1].start -= 5, s.tasks[1].finish -= 5;  // leaves before t0 is done plus travel
  auto [k, why] = onlyViolation(inst, s);
  EXPECT_EQ(k, 1);
  EXPECT_THAT(why, HasSubstr("arrives from \"t0\""));
  s.tasks[1].start = s.tasks[0].start + 1,
  s.tasks[1].finish = s.tasks[1].start + inst.duration(0, 1);
  std::tie(k, why) = onlyViolation(inst, s);
  EXPECT_THAT(why, HasSubstr("overlaps \"t0\""));
}

TEST(Validator, FlagsTravelFromTheStart) {
  const Instance inst = openSite();
  Schedule s = timedByEngine(inst, {{0, 2, 1}, {}});
  s.tasks[0].start = 0, s.tasks[0].finish = inst.duration(0, 0);  // earlier: others unaffected
  const auto [k, why] = onlyViolation(inst, s);
  EXPECT_EQ(k, 0);
  EXPECT_THAT(why, HasSubstr("arrives from its start"));
}

TEST(Validator, FlagsWrongDurationAndIncapableAgentAndUnassigned) {
  const Instance inst = openSite();
  Schedule s = timedByEngine(inst, {{0, 2, 1}, {}});
  s.tasks[1].finish += 1;
  EXPECT_THAT(onlyViolation(inst, s).second, HasSubstr("!= start"));
  s = timedByEngine(inst, {{0, 2, 1}, {}});
  s.tasks[1].agent = 1;  // a1 cannot do t1
  EXPECT_THAT(onlyViolation(inst, s).second, HasSubstr("agent \"a1\" cannot do it"));
  s = timedByEngine(inst, {{0, 2, 1}, {}});
  s.tasks[1].agent = -1;
  EXPECT_THAT(onlyViolation(inst, s).second, HasSubstr("not assigned"));
}

TEST(QualityScore, FollowsEquationOne) {
  const Instance inst = openSite();
  const Schedule s = timedByEngine(inst, {{0, 2, 1}, {}});
  const ValidationReport r = validateSchedule(inst, s);
  const QualityScore q = qualityScore(inst, r);
  EXPECT_NEAR(q.raw, 3 + (1 - r.makespan / inst.latestDeadline()), 1e-12);
  EXPECT_NEAR(q.normalized, q.raw / 4, 1e-12);
}

// The engine's schedules satisfy every constraint except the windows, whatever the orders.
TEST(TimingEngine, RandomSequencesPassTheValidatorUpToWindows) {
  for (int seed = 0; seed < 30; ++seed) {
    const Instance inst = generateInstance(headstart::test::paramsOfSize(4, 9), seed);
    Rng rng(seed);
    // A random able agent per task, each sequence in topological order: no deadlock.
    std::vector<int> topo = inst.topologicalOrder();
    std::vector<std::vector<int>> seqs(inst.numAgents());
    for (int k : topo) {
      std::vector<int> able;
      for (int i = 0; i < inst.numAgents(); ++i)
        if (inst.canDo(i, k)) able.push_back(i);
      seqs[able[rng.below(able.size())]].push_back(k);
    }
    const TimingResult r = timeSequences(inst, seqs, OrderHandling::Respect);
    ASSERT_TRUE(r.complete) << r.problem;
    const ValidationReport v = validateSchedule(inst, r.schedule);
    for (int k = 0; k < inst.numTasks(); ++k)
      for (const auto& why : v.tasks[k].reasons) {
        EXPECT_THAT(why, HasSubstr("deadline")) << "seed " << seed << ": " << why;
      }
    EXPECT_EQ(agentSequences(r.schedule, inst.numAgents()), seqs);
  }
}

TEST(TimingEngine, ReportsADeadlockBetweenOrdersAndConstraints) {
  const Instance inst = openSite();  // t0 before t2
  const TimingResult r = timeSequences(inst, {{2, 0, 1}, {}}, OrderHandling::Respect);
  EXPECT_FALSE(r.complete);
  EXPECT_THAT(r.problem, HasSubstr("deadlock"));
}

TEST(TimingEngine, RefusesAnIncapableAgentAndMissingTasks) {
  const Instance inst = openSite();
  EXPECT_THAT(timeSequences(inst, {{0, 2}, {1}}, OrderHandling::Respect).problem,
              HasSubstr("cannot do task \"t1\""));
  EXPECT_THAT(timeSequences(inst, {{0, 2}, {}}, OrderHandling::Respect).problem,
              HasSubstr("assigned 0 times"));
}

// EDF ignores order constraints and the validator counts what that breaks: t1 has the
// earliest deadline but must wait for t0; EDF starts it at once, constraint-aware EDF waits.
TEST(Heuristics, EdfBreaksOrderConstraintsThatConstraintAwareEdfKeeps) {
  InstanceData d = headstart::test::smallSite();
  d.obstacles.clear();
  d.agents = {{"a0", {10, 10}, 1.0, 0.5}, {"a1", {10, 12}, 1.0, 0.5}};
  d.tasks = {{"t0", {12, 10}, 0, 100, {10, 10}}, {"t1", {10, 14}, 0, 40, {5, 5}}};
  d.order = {{0, 1, 3.0}};
  const Instance inst = headstart::test::plannedSmall(d);
  const ValidationReport edf = validateSchedule(inst, EdfPolicy().schedule(inst));
  EXPECT_EQ(edf.numFeasible, 1);
  EXPECT_FALSE(edf.tasks[1].feasible);
  EXPECT_THAT(edf.tasks[1].reasons.front(), HasSubstr("before \"t0\" finishes"));
  const ValidationReport cedf = validateSchedule(inst, ConstraintAwareEdfPolicy().schedule(inst));
  EXPECT_TRUE(cedf.feasible);
}

TEST(Heuristics, DeadlinesMissedByGreedinessAreCounted) {
  // One agent, two tasks: t0 (deadline 24) far away, t1 (deadline 25) close by. Either order
  // misses one deadline; both heuristics do t0 first and miss exactly t1's.
  InstanceData d = headstart::test::smallSite();
  d.obstacles.clear();
  d.agents = {{"a0", {2, 2}, 1.0, 0.5}};
  d.tasks = {{"t0", {18, 2}, 0, 24, {5}}, {"t1", {2, 4}, 0, 25, {3}}};
  const Instance inst = headstart::test::plannedSmall(d);
  for (const auto& policy : {std::unique_ptr<Policy>(new EdfPolicy),
                             std::unique_ptr<Policy>(new ConstraintAwareEdfPolicy)}) {
    const ValidationReport r = validateSchedule(inst, policy->schedule(inst));
    EXPECT_EQ(r.numFeasible, 1) << policy->name();
    EXPECT_FALSE(r.tasks[1].feasible) << policy->name();
    EXPECT_THAT(r.tasks[1].reasons.front(), HasSubstr("after its deadline 25"));
  }
}

TEST(Heuristics, SampledConstraintAwareEdfIsValidRepeatsAndCoolsToTheGreedyOne) {
  // Over seeds and sizes: each sampled schedule places every task once, by an able agent,
  // after its predecessors (only windows can break, as for the greedy one); the same seed
  // gives the same schedule; a tiny temperature gives cEDF's; a high one varies.
  const ConstraintAwareEdfPolicy cedf;
  int differs = 0;
  for (int seed = 0; seed < test::seeds(12, 4); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(3 + seed % 5, 8 + 2 * seed), seed);
    const Schedule greedy = cedf.schedule(inst);
    const Schedule s = cedf.sample(inst, 100 + seed, 1.0);
    ASSERT_EQ(s.tasks.size(), greedy.tasks.size());
    for (int k = 0; k < inst.numTasks(); ++k) {
      ASSERT_GE(s.tasks[k].agent, 0) << seed << " task " << k;
      EXPECT_TRUE(inst.canDo(s.tasks[k].agent, k));
    }
    for (const auto& t : validateSchedule(inst, s).tasks)
      for (const auto& v : t.violations) {
        EXPECT_TRUE(v.kind == "late" || v.kind == "early") << seed << ": " << v.kind;
      }
    EXPECT_TRUE(cedf.sample(inst, 100 + seed, 1.0) == s);
    EXPECT_TRUE(cedf.sample(inst, 7, 1e-6) == greedy) << seed;
    differs += !(s == greedy);
    // The best of the greedy schedule and samples is the best of them by the validator's
    // ranking, and never worse than the greedy one.
    std::vector<Schedule> all = {greedy, s, cedf.sample(inst, 200 + seed, 2.0)};
    const BestRollout best = bestOf(inst, all);
    EXPECT_EQ(best.rollouts, 3);
    const ValidationReport vb = validateSchedule(inst, best.schedule);
    for (const Schedule& x : all) {
      const ValidationReport v = validateSchedule(inst, x);
      EXPECT_LE(std::pair(violationShare(inst, vb), vb.makespan),
                std::pair(violationShare(inst, v), v.makespan));
    }
    EXPECT_TRUE(best.schedule == all[best.chosen]);
  }
  EXPECT_GT(differs, 0);
  EXPECT_THROW(cedf.sample(generateInstance(test::paramsOfSize(2, 3), 1), 1, 0.0), InputError);
  EXPECT_THROW(bestOf(generateInstance(test::paramsOfSize(2, 3), 1), {}), std::invalid_argument);
}

TEST(Heuristics, SchedulesAreStructurallyValidOnGeneratedInstances) {
  for (int seed = 0; seed < 20; ++seed) {
    const Instance inst = generateInstance(GeneratorParams{}, seed);
    for (const std::string& name : heuristicPolicyNames()) {
      const Schedule s = makeHeuristicPolicy(name)->schedule(inst);
      ASSERT_EQ(static_cast<int>(s.tasks.size()), inst.numTasks());
      for (int k = 0; k < inst.numTasks(); ++k) {
        ASSERT_GE(s.tasks[k].agent, 0);
        EXPECT_TRUE(inst.canDo(s.tasks[k].agent, k));
      }
      // Constraint-aware EDF never breaks an order constraint.
      if (name != "cedf") continue;
      for (const auto& t : validateSchedule(inst, s).tasks)
        for (const auto& why : t.reasons) EXPECT_THAT(why, ::testing::Not(HasSubstr("before \"")));
    }
  }
}

// The itinerary: each stop's arrival is the previous finish plus the travel the instance
// gives, its wait what is left before the start, its verdict the validator's; the schedule
// file's routes hold the same numbers; the CSV reads back to the same doubles.
TEST(Itinerary, AgreesWithTheInstanceTheValidatorAndTheFileRoutes) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(4, 9), seed);
    for (const std::string name : {"edf", "cedf"}) {
      const Schedule s =
          name == "edf" ? EdfPolicy().schedule(inst) : ConstraintAwareEdfPolicy().schedule(inst);
      const std::vector<ItineraryStop> stops = itinerary(inst, s);
      const ValidationReport v = validateSchedule(inst, s);
      ASSERT_EQ(static_cast<int>(stops.size()), inst.numTasks()) << name << " seed " << seed;
      std::set<std::string> seen;
      std::string agent;
      double freeAt = 0.0, lastStart = -1.0;
      int prev = -1, order = 0;
      for (const ItineraryStop& st : stops) {
        const int k = *inst.taskIndex(st.task);
        EXPECT_TRUE(seen.insert(st.task).second);
        EXPECT_EQ(st.start, s.tasks[k].start);
        EXPECT_EQ(st.finish, s.tasks[k].finish);
        EXPECT_EQ(st.deadline, inst.task(k).deadlineSeconds);
        EXPECT_EQ(st.late, std::max(0.0, st.finish - st.deadline));
        EXPECT_EQ(st.feasible, v.tasks[k].feasible) << st.task;
        if (st.agent.empty()) continue;  // unassigned: last, no travel
        const int i = *inst.agentIndex(st.agent);
        EXPECT_EQ(i, s.tasks[k].agent);
        if (st.agent != agent) agent = st.agent, freeAt = 0.0, prev = -1, order = 0, lastStart = -1;
        EXPECT_EQ(st.order, ++order);
        EXPECT_GE(st.start, lastStart);
        const double travel =
            prev < 0 ? inst.travelFromStart(i, k) : inst.travelBetween(i, prev, k);
        EXPECT_EQ(st.travel, travel);
        EXPECT_EQ(st.arrival, freeAt + travel);
        EXPECT_EQ(st.wait, std::max(0.0, st.start - st.arrival));
        freeAt = std::max(freeAt, st.finish);
        lastStart = st.start;
        prev = k;
      }
      // The file's routes: the same stops, agent by agent.
      const nlohmann::json routes = routesToJson(inst, s);
      std::size_t n = 0;
      for (const auto& route : routes)
        for (const auto& stop : route.at("stops")) {
          ASSERT_LT(n, stops.size());
          EXPECT_EQ(route.at("agent").get<std::string>(), stops[n].agent);
          EXPECT_EQ(stop.at("task").get<std::string>(), stops[n].task);
          EXPECT_EQ(stop.at("arrival").get<double>(), stops[n].arrival);
          EXPECT_EQ(stop.at("wait").get<double>(), stops[n].wait);
          ++n;
        }
      EXPECT_EQ(n, stops.size());
      // The CSV: a header and a line per stop whose numbers read back exactly.
      const std::string csv = itineraryCsv(stops);
      std::istringstream lines(csv);
      std::string line;
      std::getline(lines, line);
      EXPECT_EQ(line,
                "agent,order,task,travel,arrival,wait,start,finish,deadline,late,feasible,problem");
      for (const ItineraryStop& st : stops) {
        ASSERT_TRUE(std::getline(lines, line));
        std::vector<std::string> f;
        std::stringstream fields(line);
        for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
        ASSERT_GE(f.size(), 11u) << line;
        EXPECT_EQ(f[0], st.agent);
        EXPECT_EQ(f[2], st.task);
        EXPECT_EQ(std::stod(f[4]), st.arrival);
        EXPECT_EQ(std::stod(f[6]), st.start);
        EXPECT_EQ(std::stod(f[7]), st.finish);
        EXPECT_EQ(f[10], st.feasible ? "yes" : "no");
      }
      EXPECT_FALSE(std::getline(lines, line));
    }
  }
}

TEST(Itinerary, AnUnassignedTaskComesLastAndOddIdsAreQuoted) {
  InstanceData d = test::smallSite();
  d.tasks[0].id = "pour, \"slab\" 1";
  const Instance inst = test::plannedSmall(d);
  Schedule s = EdfPolicy().schedule(inst);
  s.tasks[1].agent = -1;
  const std::vector<ItineraryStop> stops = itinerary(inst, s);
  ASSERT_EQ(static_cast<int>(stops.size()), inst.numTasks());
  EXPECT_EQ(stops.back().task, inst.task(1).id);
  EXPECT_TRUE(stops.back().agent.empty());
  EXPECT_FALSE(stops.back().feasible);
  EXPECT_THAT(itineraryCsv(stops), HasSubstr("\"pour, \"\"slab\"\" 1\""));
  EXPECT_THAT(itineraryTable(stops), HasSubstr("(none)"));
}

// Ids a spreadsheet would run as formulas are written as text (a leading apostrophe); the
// others as they are.
TEST(Itinerary, CsvCellsThatLookLikeFormulasAreWrittenAsText) {
  InstanceData d = test::smallSite();
  const std::vector<std::string> ids = {"=HYPERLINK(\"x\")", "+1", "-2"};
  ASSERT_GE(d.tasks.size(), ids.size());
  ASSERT_GE(d.agents.size(), 2u);
  for (std::size_t k = 0; k < ids.size(); ++k) d.tasks[k].id = ids[k];
  d.agents[0].id = "@SUM(A1)";
  d.agents[1].id = "a-1";
  const Instance inst = test::plannedSmall(d);
  const std::string csv = itineraryCsv(itinerary(inst, EdfPolicy().schedule(inst)));
  EXPECT_THAT(csv, HasSubstr(",\"'=HYPERLINK(\"\"x\"\")\","));
  EXPECT_THAT(csv, HasSubstr(",'+1,"));
  EXPECT_THAT(csv, HasSubstr(",'-2,"));
  EXPECT_THAT(csv, HasSubstr("\n'@SUM(A1),"));
  EXPECT_THAT(csv, HasSubstr("\na-1,"));
  EXPECT_THAT(csv, ::testing::Not(HasSubstr(",=HYPERLINK")));
}

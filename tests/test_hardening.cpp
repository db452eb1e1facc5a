// Hostile inputs at the library level: impossible appends, unreachable pairs, magnitudes the
// MILP cannot represent, deep JSON, schedules with unscheduled tasks, overlaps inside longer
// tasks, and torn or damaged run records. Each of these once crashed or gave a wrong answer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fixtures.hpp"
#include "headstart/bench/bench.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("headstart-hard-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir / name;
}

Instance openSite() {
  InstanceData d = test::smallSite();
  d.obstacles.clear();
  return test::plannedSmall(d);
}

// The same instance with the travel from task `from` to task `to` (both ways) unreachable
// for every footprint.
Instance withUnreachablePair(const Instance& inst, int from, int to) {
  TravelData tr = inst.travel();
  const int T = inst.numTasks();
  for (auto& m : tr.taskDistanceMeters) m[from * T + to] = m[to * T + from] = kUnreachable;
  return inst.withTravel(tr);
}

}  // namespace

TEST(Hardening, TimingEngineRefusesImpossibleAppends) {
  const Instance inst = openSite();
  TimingEngine engine(inst, OrderHandling::Respect);
  EXPECT_THROW(engine.append(-1, 0), std::invalid_argument);
  EXPECT_THROW(engine.append(1, 1), std::invalid_argument);  // a1 cannot do t1
  engine.append(0, 0);
  EXPECT_THROW(engine.append(0, 0), std::invalid_argument);  // already scheduled
  const Instance cut = withUnreachablePair(inst, 0, 2);
  TimingEngine e2(cut, OrderHandling::Respect);
  e2.append(0, 0);
  EXPECT_FALSE(e2.canAppend(0, 2));
  EXPECT_THROW(e2.append(0, 2), std::invalid_argument);
  EXPECT_TRUE(e2.canAppend(1, 2));  // a1 starts elsewhere
}

TEST(Hardening, HeuristicsSkipUnreachableChoicesOnEverySeed) {
  // Random instances with unreachable task-to-task pairs: every policy output is structurally
  // valid (each task at most once, by an able agent that can reach it in the engine's order).
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Instance base = generateInstance(test::paramsOfSize(3, 8), seed);
    Rng rng(seed);
    Instance inst = base;
    for (int n = 0; n < 6; ++n) {
      const int a = static_cast<int>(rng.below(8)), b = static_cast<int>(rng.below(8));
      if (a != b) inst = withUnreachablePair(inst, a, b);
    }
    for (const auto& name : heuristicPolicyNames()) {
      const Schedule s = makeHeuristicPolicy(name)->schedule(inst);
      ASSERT_EQ(s.tasks.size(), 8u);
      const ValidationReport r = validateSchedule(inst, s);
      int unscheduled = 0;
      for (int k = 0; k < 8; ++k) {
        if (s.tasks[k].agent < 0) {
          ++unscheduled;
          EXPECT_FALSE(r.tasks[k].feasible);
          EXPECT_THAT(r.tasks[k].reasons.front(), HasSubstr("not assigned"));
          continue;
        }
        EXPECT_TRUE(inst.canDo(s.tasks[k].agent, k));
        EXPECT_TRUE(std::isfinite(s.tasks[k].finish)) << name << " seed " << seed;
      }
      EXPECT_EQ(r.feasible, unscheduled == 0 && r.numFeasible == 8);
    }
  }
}

TEST(Hardening, FullyBlockedTaskLeavesAPartialScheduleNotACrash) {
  // t2 is unreachable from every other task and from a1's start: after anything else, no
  // agent can get there. EDF and cEDF must leave it unscheduled, not write out of bounds.
  const Instance inst = openSite();
  TravelData tr = inst.travel();
  const int T = inst.numTasks();
  for (auto& m : tr.taskDistanceMeters)
    for (int k = 0; k < T; ++k)
      if (k != 2) m[k * T + 2] = m[2 * T + k] = kUnreachable;
  tr.startDistanceMeters[0 * T + 2] = kUnreachable;
  const Instance cut = inst.withTravel(tr);
  for (const auto& name : heuristicPolicyNames()) {
    const Schedule s = makeHeuristicPolicy(name)->schedule(cut);
    const ValidationReport r = validateSchedule(cut, s);
    EXPECT_LE(r.numFeasible, 3) << name;
    for (int k = 0; k < T; ++k)
      if (s.tasks[k].agent >= 0) {
        EXPECT_TRUE(std::isfinite(s.tasks[k].finish));
      }
  }
}

TEST(Hardening, InstanceRefusesMagnitudesTheMilpCannotRepresent) {
  auto refuses = [](auto change, const std::string& fragment) {
    InstanceData d = test::smallSite();
    change(d);
    EXPECT_THAT([&] { Instance{d}; }, ::testing::ThrowsMessage<InputError>(HasSubstr(fragment)));
  };
  refuses([](InstanceData& d) { d.agents[0].speedMps = 5e-324; }, "agents[0] (\"a0\").speed");
  refuses([](InstanceData& d) { d.agents[0].speedMps = 1e9; }, "m/s");
  refuses([](InstanceData& d) { d.tasks[0].durationSeconds[1] = 1e30; }, "durations[1]");
  refuses([](InstanceData& d) { d.tasks[0].deadlineSeconds = 1e308; }, "deadline");
  refuses([](InstanceData& d) { d.siteWidthMeters = 1e300; }, "site.width");
  refuses([](InstanceData& d) { d.order = {{0, 2, 1e20}}; }, "order[0].wait");
}

TEST(Hardening, MilpAnswersFeasibleInstancesWithUnreachablePairs) {
  // Unreachable pairs became infinite big-M coefficients; CBC then called the instance
  // infeasible. Capped travel keeps the answer right: CBC and GLPK agree on the optimum.
  const Instance inst = withUnreachablePair(openSite(), 0, 1);
  for (const auto f : {Formulation::Paper, Formulation::Strong}) {
    double objective[2];
    int n = 0;
    for (const char* solver : {"cbc", "glpk"}) {
      MilpSolveOptions o;
      o.solver = solver;
      o.formulation = f;
      const MilpScheduleResult r = solveSchedulingMilp(inst, o);
      ASSERT_EQ(r.solve.status, SolveStatus::Optimal) << solver << " " << toString(f);
      ASSERT_TRUE(r.schedule);
      EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
      objective[n++] = r.solve.objective;
    }
    EXPECT_NEAR(objective[0], objective[1], 1e-6);
  }
}

TEST(Hardening, DeepJsonIsRefusedNotAStackOverflow) {
  std::string deep(100000, '[');
  deep += std::string(100000, ']');
  EXPECT_THAT([&] { parseJson(deep, "deep.json"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("deep.json: invalid JSON: nested")));
  std::string ok(kMaxJsonDepth - 1, '[');
  ok += std::string(kMaxJsonDepth - 1, ']');
  EXPECT_NO_THROW(parseJson(ok, "ok.json"));
  // Messages describe containers instead of dumping them.
  EXPECT_EQ(describeJson(nlohmann::json::array({1, 2, 3})), "array of 3 elements");
}

// A long string is shortened for a message before a UTF-8 sequence, never inside one: for
// every place of a two-, three- and four-byte character around the cut, the message is valid
// UTF-8 and a file whose document is such a string is a clear InputError (fuzz_instance found
// a cut one thrown out of the JSON library instead).
TEST(Hardening, LongStringsInMessagesAreCutBetweenCharacters) {
  for (const std::string wide : {"\xdd\x80", "\xe2\x82\xac", "\xf0\x9f\x9a\x9c"})
    for (int before = 30; before <= 40; ++before) {
      const std::string text =
          std::string(static_cast<std::size_t>(before), 'S') + wide + "tail, over 40 bytes";
      const std::string message = describeJson(nlohmann::json(text));
      std::string dumped;  // the JSON library's dump throws on a string that is not UTF-8
      EXPECT_NO_THROW(dumped = nlohmann::json(message).dump()) << message;
      EXPECT_EQ(message.rfind("string \"SSS", 0), 0u) << message;
      EXPECT_NE(message.find("...\""), std::string::npos) << message;
      EXPECT_THAT(
          [&] { instanceFromJson(parseJson(nlohmann::json(text).dump(), "s.json"), "s.json"); },
          ::testing::ThrowsMessage<InputError>(HasSubstr("expected an object, got string")));
    }
}

TEST(Hardening, OverlapInsideALongerTaskIsCounted) {
  // a0 does t0 (long), then t2 starts inside t0 and ends before it, then t1 starts after t2
  // but still inside t0: both t2 and t1 overlap t0 and are infeasible.
  InstanceData d = test::smallSite();
  d.obstacles.clear();
  d.tasks[0].durationSeconds = {60, 60};
  d.tasks[0].deadlineSeconds = d.tasks[1].deadlineSeconds = d.tasks[2].deadlineSeconds = 500;
  const Instance inst = test::plannedSmall(d);
  Schedule s;
  s.tasks.resize(3);
  s.tasks[0] = {0, 20, 80};
  s.tasks[2] = {0, 30, 30 + inst.duration(0, 2)};
  s.tasks[1] = {0, 50, 50 + inst.duration(0, 1)};
  const ValidationReport r = validateSchedule(inst, s);
  EXPECT_FALSE(r.tasks[1].feasible);
  EXPECT_FALSE(r.tasks[2].feasible);
  EXPECT_THAT(r.tasks[1].reasons.front(), HasSubstr("overlaps \"t0\""));
  EXPECT_EQ(r.numFeasible, 1);
}

TEST(Hardening, ValidationNeedsTravelAndTheFingerprintCoversIt) {
  const InstanceData site = test::smallSite();
  const Instance bare(site);
  const Instance planned = test::plannedSmall(site);
  EXPECT_NE(bare.fingerprint(), planned.fingerprint());
  EXPECT_THAT([&] { validateSchedule(bare, Schedule{}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("run `headstart plan` first")));
  TravelData other = planned.travel();
  other.startDistanceMeters[0] += 1.0;
  EXPECT_NE(planned.withTravel(other).fingerprint(), planned.fingerprint());
}

TEST(Hardening, SchedulesWithUnscheduledTasksRoundTrip) {
  const Instance inst = openSite();
  Schedule s = timeSequences(inst, {{0, 1}, {2}}, OrderHandling::Respect).schedule;
  s.tasks[1] = ScheduledTask{};  // unscheduled
  const std::string path = scratch("partial.json").string();
  writeSchedule(path, inst, s, "test");
  EXPECT_THAT(readFile(path), HasSubstr("\"start\": null"));
  const ScheduleFile back = readSchedule(path, inst);
  EXPECT_EQ(back.schedule.tasks[1].agent, -1);
  EXPECT_EQ(back.schedule.tasks[0], s.tasks[0]);
  const ValidationReport r = validateSchedule(inst, back.schedule);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.numFeasible, 2);
}

TEST(Hardening, OutOfRangeIntegersAreRefused) {
  const Instance inst = openSite();
  nlohmann::json doc = instanceToJson(inst);
  doc["travel"]["agent_footprint"][0] = 4294967297ull;
  EXPECT_THAT([&] { instanceFromJson(doc, "x.json"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("agent_footprint[0]: 4294967297")));
  doc = instanceToJson(inst);
  doc["travel"]["planner_seed"] = -1;
  EXPECT_THROW(instanceFromJson(doc, "x.json"), InputError);
}

TEST(Hardening, RunRecordsNameTheFileAndLineAndDropOnlyATornLastLine) {
  const std::string path = scratch("runs.jsonl").string();
  const std::string good =
      R"({"instance":"i","fingerprint":"f","method":"m","formulation":"strong","solver":"cbc",)"
      R"("seed":1,"status":"optimal","time_limit":5,"seconds":0.5,"seconds_to_first":0.1,)"
      R"("seconds_to_proof":0.5,"nodes":3,"primal_integral":0.1,"start_accepted":null,)"
      R"("primal_gap_at":{"1":0.0}})";
  writeFileAtomic(path, good + "\n" + good.substr(0, 20));
  EXPECT_EQ(readRuns(path).size(), 1u);  // torn last line dropped
  writeFileAtomic(path, good + "\n{\"broken\n" + good + "\n");
  EXPECT_THAT([&] { readRuns(path); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("runs.jsonl:2")));
  writeFileAtomic(path, good + "\n[1, 2]\n");
  EXPECT_THAT([&] { readRuns(path); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("runs.jsonl:2: a run must be")));
  {
    nlohmann::json run = nlohmann::json::parse(good);
    run["method"] = 3;
    writeFileAtomic(path, run.dump() + "\n");
  }
  EXPECT_THAT([&] { readRuns(path); }, ::testing::ThrowsMessage<InputError>(HasSubstr("method")));
  // Valid JSON of the wrong shape in any field the summary reads is refused by name, so the
  // summary never meets it (the fuzz target fuzz_runs drives this further).
  auto with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json run = nlohmann::json::parse(good);
    if (value.is_discarded())
      run.erase(key);
    else
      run[key] = value;
    return run.dump() + "\n";
  };
  const std::pair<std::string, nlohmann::json> bad[] = {
      {"seed", "1"},
      {"seed", -4},
      {"seconds", "0.5"},
      {"nodes", nlohmann::json::value_t::discarded},
      {"start_accepted", 1},
      {"seconds_to_proof", "never"},
      {"primal_gap_at", {{"soon", 0.5}}},
      {"primal_gap_at", {{"1", "zero"}}},
      // Found by fuzz_runs: provenance of another kind, and a time out of a double's range
      // (std::stod threw on it where the summary sorted the times).
      {"commit", 5},
      {"cpu", nlohmann::json::array()},
      {"host", false},
      {"primal_gap_at", {{"1e-400", 0.5}, {"3", 0.2}}},
      {"primal_gap_at", {{"1e400", 0.5}}}};
  for (const auto& [key, value] : bad) {
    writeFileAtomic(path, good + "\n" + with(key, value));
    EXPECT_THAT([&] { readRuns(path); },
                ::testing::ThrowsMessage<InputError>(HasSubstr("runs.jsonl:2: field \"" + key)))
        << key << " = " << value.dump();
  }
  writeFileAtomic(path, good + "\n" + good + "\n");
  const nlohmann::json summary = summarizeRuns(readRuns(path));
  EXPECT_EQ(summary.at("runs").get<int>(), 2);
  // Gap times sort by value, not as text.
  {
    nlohmann::json run = nlohmann::json::parse(good);
    run["primal_gap_at"] = {{"10", 0.0}, {"2.5", 0.1}, {"1e-3", 0.9}};
    writeFileAtomic(path, run.dump() + "\n");
    EXPECT_EQ(primalGapTimes(summarizeRuns(readRuns(path))),
              (std::vector<std::string>{"1e-3", "2.5", "10"}));
  }
  // A bench's record of an instance without a reference, of the wrong shape.
  const std::string none = scratch("site.none.json").string();
  writeFileAtomic(none, R"({"status": "infeasible"})");
  EXPECT_EQ(readNoReferenceStatus(none), "infeasible");
  writeFileAtomic(none, R"({})");
  EXPECT_EQ(readNoReferenceStatus(none), "unknown");
  writeFileAtomic(none, R"({"status": 3})");
  EXPECT_THAT([&] { readNoReferenceStatus(none); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("site.none.json: field \"status\"")));
  writeFileAtomic(none, R"([1])");
  EXPECT_THAT([&] { readNoReferenceStatus(none); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("site.none.json")));
  // A run whose claimed proof the best known solution contradicts counts as unproven, at the
  // time limit, and the summary says so.
  nlohmann::json wrong = nlohmann::json::parse(good);
  wrong["seed"] = 2;
  wrong["proof_contradicted"] = true;
  writeFileAtomic(path, good + "\n" + wrong.dump() + "\n");
  const nlohmann::json marked = summarizeRuns(readRuns(path));
  ASSERT_EQ(marked.at("rows").size(), 1u);
  EXPECT_DOUBLE_EQ(marked["rows"][0]["proven_share"].get<double>(), 0.5);
  EXPECT_EQ(marked["rows"][0]["contradicted_proofs"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(marked["rows"][0]["mean_seconds"].get<double>(), (0.5 + 5.0) / 2);
  EXPECT_THAT(summaryMarkdown(marked), HasSubstr("1 run(s) claimed a proof of optimality"));
  wrong["proof_contradicted"] = "yes";
  writeFileAtomic(path, wrong.dump() + "\n");
  EXPECT_THAT([&] { readRuns(path); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("proof_contradicted")));
}

TEST(Hardening, WritesFollowSymlinksWriteFifosInPlaceAndReportErrors) {
  const fs::path real = scratch("real.json"), link = scratch("link.json");
  writeFileAtomic(real.string(), "old");
  fs::create_symlink(real, link);
  writeFileAtomic(link.string(), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(readFile(real.string()), "new");
  // /dev/full fails every write: the error names the path, the device stays a device.
  EXPECT_THAT([&] { writeFileAtomic("/dev/full", "x"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("cannot write /dev/full")));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  // A folder in the way.
  EXPECT_THAT([&] { writeFileAtomic((real / "x.json").string(), "x"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("cannot write")));
  EXPECT_THROW(requireOutputNotInput(real.string(), {link.string()}), InputError);
  EXPECT_NO_THROW(requireOutputNotInput(scratch("fresh.json").string(), {real.string()}));
}

// The trained neighbourhood selector: its features, its data, its training, its model files
// and its place in the LNS.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/random.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/learn/features.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/learn/hood_selector.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"

namespace fs = std::filesystem;
using namespace headstart;
using ::testing::HasSubstr;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("headstart-hoods-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir / name;
}

// The repaired cEDF schedule, node caps deciding (the same under a sanitizer's slowdown).
Schedule repairedStart(const Instance& inst) {
  RepairOptions ro;
  ro.sub.timeLimitSeconds = 300;
  ro.timeLimitSeconds = 3000;
  const RepairResult r = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst), ro);
  if (!r.schedule) throw std::runtime_error("no feasible start");
  return *r.schedule;
}

// A tiny data set with a ranking to learn: two instances, rounds of random sets on their
// repaired starts, each set's gain the share of its tasks on the makespan agent (a property
// of the incumbent the features show). Returns the folder of instances; samples in `samples`.
fs::path syntheticSamples(const fs::path& samples) {
  const fs::path instances = samples.parent_path() / "instances";
  fs::create_directories(instances);
  fs::create_directories(samples);
  Rng rng(5);
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(5, 24), 40 + seed);
    const std::string name = "site-" + std::to_string(seed) + ".json";
    writeInstance((instances / name).string(), inst);
    const Schedule s = repairedStart(inst);
    const std::vector<float> x = incumbentFeatures(inst, s);
    std::string lines;
    for (int round = 0; round < 12; ++round) {
      nlohmann::json j;
      j["instance"] = name;
      j["round"] = round;
      j["makespan"] = makespan(s);
      std::vector<int> agent;
      std::vector<double> start, finish;
      for (const auto& t : s.tasks) {
        agent.push_back(t.agent);
        start.push_back(t.start);
        finish.push_back(t.finish);
      }
      j["agent"] = agent;
      j["start"] = start;
      j["finish"] = finish;
      nlohmann::json sets = nlohmann::json::array(), gains = nlohmann::json::array();
      for (int c = 0; c < 5; ++c) {
        std::vector<int> all(inst.numTasks());
        std::iota(all.begin(), all.end(), 0);
        for (std::size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[rng.below(i)]);
        all.resize(6);
        double on = 0;
        for (int k : all) on += x[static_cast<std::size_t>(k) * kIncumbentFeatures + 8];
        sets.push_back(all);
        gains.push_back(on / 6.0);
      }
      j["sets"] = sets;
      j["gains"] = gains;
      lines += j.dump() + "\n";
    }
    writeFileAtomic((samples / ("site-" + std::to_string(seed) + ".jsonl")).string(), lines);
  }
  return instances;
}

// Training options over the synthetic samples of this test's scratch folder.
HoodTrainOptions tinyTraining(int hidden, int epochs) {
  const fs::path samples = scratch("samples");
  const fs::path instances = syntheticSamples(samples);
  HoodTrainOptions o;
  o.samples = samples.string();
  o.instances = instances.string();
  o.out = scratch("hoods.pt").string();
  o.hidden = hidden;
  o.epochs = epochs;
  return o;
}

}  // namespace

TEST(Hoods, IncumbentFeaturesDescribeTheSchedule) {
  const Instance inst = generateInstance(test::paramsOfSize(5, 24), 3);
  const Schedule s = repairedStart(inst);
  const std::vector<float> x = incumbentFeatures(inst, s);
  ASSERT_EQ(x.size(), static_cast<std::size_t>(inst.numTasks()) * kIncumbentFeatures);
  ASSERT_EQ(incumbentFeatureNames().size(), static_cast<std::size_t>(kIncumbentFeatures));
  const double tau = inst.latestDeadline(), ms = makespan(s);
  int onMakespanAgent = 0;
  for (int k = 0; k < inst.numTasks(); ++k) {
    const float* r = &x[static_cast<std::size_t>(k) * kIncumbentFeatures];
    EXPECT_NEAR(r[0], s.tasks[k].start / tau, 1e-5);
    EXPECT_NEAR(r[1], s.tasks[k].finish / tau, 1e-5);
    EXPECT_NEAR(r[2], (ms - s.tasks[k].finish) / tau, 1e-5);
    EXPECT_GE(r[3], -1e-6);  // feasible: no task ends after its deadline
    EXPECT_GE(r[4], 0.0f);
    EXPECT_GT(r[5], 0.0f);
    EXPECT_LE(r[5], 1.0f + 1e-6f);
    EXPECT_GE(r[6], 0.0f);
    EXPECT_LE(r[6], 1.0f);
    EXPECT_GE(r[7], 0.0f);
    onMakespanAgent += r[8] > 0.5f;
    // The makespan's task is on the makespan agent.
    if (s.tasks[k].finish >= ms - 1e-9) {
      EXPECT_EQ(r[8], 1.0f) << k;
    }
  }
  EXPECT_GT(onMakespanAgent, 0);
  EXPECT_THROW(incumbentFeatures(inst, Schedule{}), std::invalid_argument);
}

TEST(Hoods, TopScoredTasksIsTheBruteForceRanking) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    Rng rng(seed);
    const int n = 1 + static_cast<int>(rng.below(40));
    std::vector<float> scores(n);
    // Few distinct values, so that ties are common.
    for (float& s : scores) s = static_cast<float>(rng.below(6)) - 2.5f;
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    std::stable_sort(all.begin(), all.end(), [&](int a, int b) { return scores[a] > scores[b]; });
    for (int k : {0, 1, n / 2, n, n + 3}) {
      std::vector<int> expected(all.begin(), all.begin() + std::min(k, n));
      EXPECT_EQ(topScoredTasks(scores, k), expected) << seed << " " << k;
    }
  }
}

TEST(Hoods, TrainingLossFallsOnATinyDataSetAndTheModelRanksItsOwnScores) {
  HoodTrainOptions o = tinyTraining(16, 30);
  o.patience = 0;
  o.batch = 4;
  o.learningRate = 5e-3;
  o.validationFraction = 0.5;
  const HoodTrainResult r = trainHoodSelector(o);
  ASSERT_EQ(r.history.size(), 30u);
  EXPECT_EQ(r.trainRounds, 12);
  EXPECT_EQ(r.validationRounds, 12);
  EXPECT_LT(r.history.back().trainLoss, 0.9 * r.history.front().trainLoss);
  EXPECT_LT(r.history[static_cast<std::size_t>(r.bestEpoch - 1)].validationLoss,
            r.history.front().validationLoss);
  EXPECT_GT(r.chanceTop1, 0.0);
  ASSERT_TRUE(fs::exists(o.out));
  EXPECT_TRUE(fs::exists(fs::path(o.out).replace_extension(".json")));

  // The chooser at temperature 0 frees the top-k of the model's own scores (computed by
  // torch; the chooser scores in plain C++), and sampled it frees k distinct tasks.
  const auto selector = HoodSelector::load(o.out);
  EXPECT_EQ(selector->name(), "hoods");
  for (std::uint64_t seed = 3; seed <= 5; ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(6, 30), seed);
    const Schedule s = repairedStart(inst);
    const std::vector<float> scores = selector->scores(inst, s);
    ASSERT_EQ(scores.size(), static_cast<std::size_t>(inst.numTasks()));
    const NeighbourhoodChooser top = selector->chooser(inst, 0.0);
    Rng rng(seed);
    std::vector<int> all(inst.numTasks());
    std::iota(all.begin(), all.end(), 0);
    std::stable_sort(all.begin(), all.end(), [&](int a, int b) { return scores[a] > scores[b]; });
    for (int k : {1, 5, 12}) {
      const std::vector<int> chosen = top(inst, s, k, rng);
      ASSERT_EQ(chosen.size(), static_cast<std::size_t>(k));
      // Float rounding between torch and the plain scorer may swap near-equal scores: the
      // chosen set has the top-k's scores.
      for (int i = 0; i < k; ++i)
        EXPECT_NEAR(scores[chosen[i]], scores[all[i]], 1e-4) << seed << " " << k << " " << i;
    }
    const NeighbourhoodChooser sampled = selector->chooser(inst, 1.0);
    std::vector<int> chosen = sampled(inst, s, 10, rng);
    std::sort(chosen.begin(), chosen.end());
    EXPECT_EQ(std::unique(chosen.begin(), chosen.end()), chosen.end());
    EXPECT_EQ(chosen.size(), 10u);
    EXPECT_THROW(top(generateInstance(test::paramsOfSize(6, 31), seed), s, 3, rng),
                 std::invalid_argument);
  }
}

TEST(Hoods, ModelsOfTheOtherKindAreRefusedByName) {
  const HoodTrainOptions o = tinyTraining(8, 1);
  trainHoodSelector(o);
  EXPECT_THAT([&] { GnnPolicy::load(o.out); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "hoods.pt: predicts: \"neighbourhood-scores\" (this build's policies use "
                  "models that predict \"assignment-scores\")")));
  const std::string policy = findShippedModel("bc");
  EXPECT_THAT([&] { HoodSelector::load(policy); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("predicts: \"assignment-scores\" (neighbourhood selectors use models "
                            "that predict \"neighbourhood-scores\")")));
  // The shipped selector loads and scores every task of an instance of another size.
  const auto shipped = HoodSelector::load(findShippedModel("hoods100"));
  const Instance inst = generateInstance(test::paramsOfSize(6, 30), 2);
  const std::vector<float> scores = shipped->scores(inst, repairedStart(inst));
  EXPECT_EQ(scores.size(), 30u);
  for (float v : scores) EXPECT_TRUE(std::isfinite(v));
  EXPECT_THAT([&] { HoodSelector::load(scratch("missing.pt").string()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("model file not found")));
}

TEST(Hoods, BadSampleFilesAreClearErrors) {
  const HoodTrainOptions o = tinyTraining(32, 1);
  const std::string file = (fs::path(o.samples) / "site-1.jsonl").string();
  std::string text = readFile(file);
  const auto firstLine = text.substr(0, text.find('\n') + 1);
  auto j = nlohmann::json::parse(firstLine);
  j["sets"][0][0] = 999;
  writeFileAtomic(file, j.dump() + "\n");
  EXPECT_THAT([&] { trainHoodSelector(o); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("site-1.jsonl: line 1: sets: task 999 out of range")));
  j = nlohmann::json::parse(firstLine);
  j["instance"] = "elsewhere.json";
  writeFileAtomic(file, j.dump() + "\n");
  EXPECT_THAT([&] { trainHoodSelector(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("instance: \"elsewhere.json\"")));
  writeFileAtomic(file, "{not json\n");
  EXPECT_THAT([&] { trainHoodSelector(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("site-1.jsonl: line 1: not JSON")));
}

// hood-samples on real sub-MILPs: each round's incumbent is feasible, every set is within
// the instance, gains are never negative, and a second run over the folder skips what is done.
TEST(Hoods, SamplesAreRoundsOnFeasibleIncumbentsAndResume) {
  const fs::path in = scratch("in");
  fs::create_directories(in);
  const Instance inst = generateInstance(test::paramsOfSize(6, 30), 9);
  writeInstance((in / "a.json").string(), inst);
  HoodSampleOptions o;
  o.instanceDir = in.string();
  o.out = scratch("out").string();
  o.rounds = 3;
  o.candidates = 3;
  o.advance = 1;
  o.minFreed = 3;
  o.maxFreed = 8;
  o.nodeLimit = 100;
  const HoodSampleResult r = collectHoodSamples(o);
  EXPECT_EQ(r.instances, 1);
  EXPECT_GE(r.rounds, 1);
  std::ifstream f(fs::path(o.out) / "a.jsonl");
  std::string line;
  int rounds = 0;
  double previous = kInf;
  while (std::getline(f, line)) {
    const auto j = nlohmann::json::parse(line);
    Schedule s;
    for (std::size_t k = 0; k < j.at("agent").size(); ++k)
      s.tasks.push_back(
          {j["agent"][k].get<int>(), j["start"][k].get<double>(), j["finish"][k].get<double>()});
    EXPECT_TRUE(validateSchedule(inst, s).feasible) << rounds;
    EXPECT_LE(makespan(s), previous + 1e-9);  // the incumbent only improves
    previous = makespan(s);
    ASSERT_EQ(j.at("sets").size(), 3u);
    ASSERT_EQ(j.at("gains").size(), 3u);
    for (std::size_t c = 0; c < 3; ++c) {
      const auto set = j["sets"][c].get<std::vector<int>>();
      EXPECT_GE(set.size(), 1u);
      EXPECT_LE(set.size(), 8u);
      for (int k : set) {
        EXPECT_GE(k, 0);
        EXPECT_LT(k, inst.numTasks());
      }
      EXPECT_GE(j["gains"][c].get<double>(), 0.0);
    }
    ++rounds;
  }
  EXPECT_EQ(rounds, r.rounds);
  const HoodSampleResult again = collectHoodSamples(o);
  EXPECT_EQ(again.instances, 0);
  EXPECT_EQ(again.skipped, 1);
}

// The selector as one more LNS neighbourhood: the search keeps its contract, and the
// selector's neighbourhood is tried and recorded under its name.
TEST(Hoods, TheLnsWithASelectorKeepsItsContract) {
  const HoodTrainOptions t = tinyTraining(8, 2);
  trainHoodSelector(t);
  const auto selector = HoodSelector::load(t.out);
  const Instance inst = generateInstance(test::paramsOfSize(6, 30), 11);
  const Schedule start = repairedStart(inst);
  for (int workers : {1, 2}) {
    LnsOptions o;
    o.workers = workers;
    o.maxIterations = test::kUnderSanitizer ? 6 : 12;  // the selector is one of six
    o.timeLimitSeconds = 1e6;
    o.sub.timeLimitSeconds = 1e6;
    o.sub.nodeLimit = 50;
    o.selector = selector->chooser(inst);
    const LnsResult r = improveByLns(inst, start, o);
    EXPECT_TRUE(validateSchedule(inst, r.schedule).feasible);
    EXPECT_LE(r.makespan, makespan(start) + 1e-9);
    const auto it = std::find_if(r.neighbourhoods.begin(), r.neighbourhoods.end(),
                                 [](const NeighbourhoodStats& h) { return h.name == "selector"; });
    ASSERT_NE(it, r.neighbourhoods.end()) << workers;
    EXPECT_GT(it->tries, 0) << workers;
  }
  // The method's option (solve --lns-selector FILE): recorded in the LNS's report.
  MethodContext c;
  c.timeLimitSeconds = 60;
  c.lns.iterations = test::kUnderSanitizer ? 4 : 8;
  c.lns.selector = t.out;
  const MethodResult m = runMethod("lns", inst, c);
  ASSERT_TRUE(m.schedule);
  EXPECT_TRUE(validateSchedule(inst, *m.schedule).feasible);
  ASSERT_TRUE(m.headStart.lns);
  EXPECT_EQ(m.headStart.lns->selector, "hoods.pt");
  EXPECT_EQ(m.headStart.lns->neighbourhoods.back().name, "selector");
  c.lns.selector = findShippedModel("bc");
  EXPECT_THAT([&] { runMethod("lns", inst, c); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("neighbourhood selectors use")));
}

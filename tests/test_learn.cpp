// The learned policies: features, expert decisions, the network, training, model files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/random.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/expert.hpp"
#include "headstart/learn/features.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/learn/train.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "learn/network.hpp"

namespace fs = std::filesystem;
using namespace headstart;
using ::testing::HasSubstr;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("headstart-learn-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir / name;
}

Instance generated(int agents, int tasks, std::uint64_t seed) {
  return generateInstance(test::paramsOfSize(agents, tasks), seed);
}

// A random partial schedule: `steps` random candidates appended.
void randomSteps(const Instance& inst, TimingEngine& engine, Rng& rng, int steps) {
  DecisionStep step;
  for (int s = 0; s < steps && engine.numScheduled() < inst.numTasks(); ++s) {
    decisionStep(inst, engine, step);
    const auto c = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(step.size())));
    engine.append(step.agent[c], step.task[c]);
  }
}

// A small expert folder (CBC optima of 4 x 8 instances), made once for the suite.
const std::string& tinyExpert() {
  static const std::string dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("headstart-learn-expert-" + std::to_string(::getpid()));
    fs::create_directories(d / "in");
    ExpertOptions o;
    for (int n = 0; n < 20; ++n) {
      const std::string p = (d / "in" / ("site-" + std::to_string(500 + n) + ".json")).string();
      writeInstance(p, generated(4, 8, 500 + static_cast<std::uint64_t>(n)));
      o.instancePaths.push_back(p);
    }
    o.outDir = (d / "expert").string();
    o.milp.solverOptions.timeLimitSeconds = 20;
    o.jobs = 2;
    runExpert(o);
    return o.outDir;
  }();
  return dir;
}

}  // namespace

TEST(Features, CandidatesAreExactlyTheAbleReadyUnscheduledPairs) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Instance inst =
        generated(2 + static_cast<int>(seed % 4), 6 + static_cast<int>(seed), seed);
    Rng rng(seed);
    TimingEngine engine(inst, OrderHandling::Respect);
    randomSteps(inst, engine, rng,
                static_cast<int>(rng.below(static_cast<std::uint64_t>(inst.numTasks()))));
    DecisionStep step;
    decisionStep(inst, engine, step);
    std::set<std::pair<int, int>> expected, got;
    for (int k = 0; k < inst.numTasks(); ++k) {
      if (engine.scheduled(k)) continue;
      bool predsDone = true;
      for (const OrderConstraint& oc : inst.order())
        if (oc.after == k && !engine.scheduled(oc.before)) predsDone = false;
      for (int i = 0; i < inst.numAgents(); ++i)
        if (predsDone && inst.canDo(i, k)) expected.insert({i, k});
    }
    for (int c = 0; c < step.size(); ++c) got.insert({step.agent[c], step.task[c]});
    EXPECT_EQ(got, expected) << "seed " << seed;
    EXPECT_EQ(static_cast<int>(got.size()), step.size()) << "a candidate listed twice";
    ASSERT_EQ(step.features.size(), static_cast<std::size_t>(step.size()) * kCandidateFeatures);
    for (float f : step.features) EXPECT_TRUE(std::isfinite(f));
  }
}

TEST(Features, GraphHasOneEdgePerAbilityAndOrderConstraint) {
  const Instance inst = generated(5, 12, 3);
  const InstanceGraph g = instanceGraph(inst);
  int able = 0;
  for (int i = 0; i < inst.numAgents(); ++i)
    for (int k = 0; k < inst.numTasks(); ++k) able += inst.canDo(i, k);
  EXPECT_EQ(g.agentToTask.size(), able);
  EXPECT_EQ(g.taskToAgent.size(), able);
  EXPECT_EQ(g.orderForward.size(), static_cast<int>(inst.order().size()));
  EXPECT_EQ(g.nearTravel.size(), inst.numTasks() * kNearNeighbours);
  for (int e = 0; e < g.agentToTask.size(); ++e)
    EXPECT_TRUE(
        inst.canDo(static_cast<int>(g.agentToTask.src[e]), static_cast<int>(g.agentToTask.dst[e])));
  EXPECT_EQ(g.agentFeatures.size(), static_cast<std::size_t>(inst.numAgents() * kAgentFeatures));
  EXPECT_EQ(g.taskFeatures.size(), static_cast<std::size_t>(inst.numTasks() * kTaskFeatures));
}

TEST(Features, ExpertDecisionsRebuildTheScheduleNoLater) {
  for (const ExpertPair& p : readExpertFolder(tinyExpert())) {
    const Instance inst = readInstance(p.instancePath);
    const Schedule expert = readSchedule(p.solutionPath, inst).schedule;
    const auto decisions = dispatchDecisions(inst, expert);
    ASSERT_EQ(static_cast<int>(decisions.size()), inst.numTasks());
    TimingEngine engine(inst, OrderHandling::Respect);
    DecisionStep step;
    for (const auto& [agent, task] : decisions) {
      decisionStep(inst, engine, step);
      bool found = false;
      for (int c = 0; c < step.size(); ++c) found |= step.agent[c] == agent && step.task[c] == task;
      ASSERT_TRUE(found) << p.name << ": the expert's decision is not a candidate";
      engine.append(agent, task);
    }
    const Schedule& rebuilt = engine.schedule();
    for (int k = 0; k < inst.numTasks(); ++k) {
      EXPECT_EQ(rebuilt.tasks[k].agent, expert.tasks[k].agent);
      EXPECT_LE(rebuilt.tasks[k].start, expert.tasks[k].start + 1e-6);
    }
    EXPECT_TRUE(validateSchedule(inst, rebuilt).feasible) << p.name;
  }
}

TEST(Features, AChooserOfOnesOwnDispatchesThroughTheEngine) {
  EXPECT_EQ(static_cast<int>(agentFeatureNames().size()), kAgentFeatures);
  EXPECT_EQ(static_cast<int>(taskFeatureNames().size()), kTaskFeatures);
  EXPECT_EQ(static_cast<int>(candidateFeatureNames().size()), kCandidateFeatures);
  std::set<std::string> unique(candidateFeatureNames().begin(), candidateFeatureNames().end());
  EXPECT_EQ(static_cast<int>(unique.size()), kCandidateFeatures);
  for (const ExpertPair& p : readExpertFolder(tinyExpert())) {
    const Instance inst = readInstance(p.instancePath);
    const Schedule expert = readSchedule(p.solutionPath, inst).schedule;
    const auto decisions = dispatchDecisions(inst, expert);
    // Choosing the expert's decision at every step rebuilds the engine's replay of them.
    std::size_t at = 0;
    const Schedule chosen = dispatchSchedule(inst, [&](const DecisionStep& step, const Schedule&) {
      EXPECT_EQ(static_cast<int>(step.features.size()), step.size() * kCandidateFeatures);
      const auto [agent, task] = decisions.at(at++);
      for (int c = 0; c < step.size(); ++c)
        if (step.agent[c] == agent && step.task[c] == task) return c;
      ADD_FAILURE() << p.name << ": the expert's decision is not a candidate";
      return 0;
    });
    EXPECT_EQ(at, decisions.size());
    TimingEngine engine(inst, OrderHandling::Respect);
    for (const auto& [agent, task] : decisions) engine.append(agent, task);
    EXPECT_EQ(chosen, engine.schedule()) << p.name;
    // The partial schedule handed to the chooser grows by one task a step.
    int seen = 0;
    const Schedule first = dispatchSchedule(inst, [&](const DecisionStep&, const Schedule& s) {
      int placed = 0;
      for (const ScheduledTask& t : s.tasks) placed += t.agent >= 0;
      EXPECT_EQ(placed, seen++);
      return 0;
    });
    EXPECT_EQ(seen, inst.numTasks());
    for (int k = 0; k < inst.numTasks(); ++k)
      EXPECT_TRUE(inst.canDo(first.tasks[k].agent, k)) << p.name << " task " << k;
    EXPECT_THAT(
        [&] {
          dispatchSchedule(inst, [](const DecisionStep& s, const Schedule&) { return s.size(); });
        },
        ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("is not one of the")));
  }
}

TEST(Expert, WritesSolutionsAndSkipsThemWhenRunAgain) {
  const fs::path in = scratch("in");
  ExpertOptions o;
  for (int n = 0; n < 3; ++n) {
    const std::string p = (in / ("s" + std::to_string(n) + ".json")).string();
    writeInstance(p, generated(3, 5, 40 + static_cast<std::uint64_t>(n)));
    o.instancePaths.push_back(p);
  }
  o.outDir = scratch("out").string();
  o.milp.solverOptions.timeLimitSeconds = 20;
  o.jobs = 2;
  const ExpertSummary first = runExpert(o);
  EXPECT_EQ(first.solvedNow, 3);
  EXPECT_EQ(first.proven, 3);
  const ExpertSummary again = runExpert(o);
  EXPECT_EQ(again.solvedNow, 0);
  EXPECT_EQ(again.skipped, 3);
  const auto pairs = readExpertFolder(o.outDir);
  ASSERT_EQ(pairs.size(), 3u);
  for (const auto& p : pairs) {
    const Instance inst = readInstance(p.instancePath);
    const ScheduleFile f = readSchedule(p.solutionPath, inst);
    EXPECT_TRUE(validateSchedule(inst, f.schedule).feasible);
    EXPECT_EQ(f.document["solve"]["status"], "optimal");
  }
  const nlohmann::json summary = nlohmann::json::parse(readFile(o.outDir + "/expert.json"));
  EXPECT_EQ(summary["entries"].size(), 3u);
  EXPECT_EQ(summary["proven_optimal"], 3);
}

TEST(Expert, SearchMethodsGiveFeasibleExpertSchedules) {
  // Where the full MILP finds nothing (20 x 100 and up), LNS runs are the experts. Here on
  // small instances: every solution validates, its recorded objective is the validator's
  // makespan, and no LNS expert is better than the MILP's proven optimum.
  const fs::path in = scratch("in");
  ExpertOptions o;
  for (int n = 0; n < 3; ++n) {
    const std::string p = (in / ("s" + std::to_string(n) + ".json")).string();
    writeInstance(p, generated(4, 9, 60 + static_cast<std::uint64_t>(n)));
    o.instancePaths.push_back(p);
  }
  ExpertOptions milp = o;
  milp.outDir = scratch("milp").string();
  milp.milp.solverOptions.timeLimitSeconds = 30;
  milp.jobs = 2;
  ASSERT_EQ(runExpert(milp).proven, 3);
  o.outDir = scratch("lns").string();
  o.method = "lns";
  o.startMethod = "edf";
  o.seed = 3;
  o.milp.solverOptions.timeLimitSeconds = 1;
  o.jobs = 2;
  EXPECT_EQ(runExpert(o).withSchedule, 3);
  const auto pairs = readExpertFolder(o.outDir);
  const auto exact = readExpertFolder(milp.outDir);
  ASSERT_EQ(pairs.size(), 3u);
  for (std::size_t n = 0; n < pairs.size(); ++n) {
    const Instance inst = readInstance(pairs[n].instancePath);
    const ScheduleFile f = readSchedule(pairs[n].solutionPath, inst);
    const ValidationReport v = validateSchedule(inst, f.schedule);
    EXPECT_TRUE(v.feasible);
    const nlohmann::json& solve = f.document["solve"];
    EXPECT_EQ(solve["method"], "lns");
    EXPECT_EQ(solve["start"], "edf");
    EXPECT_EQ(solve["lns_seed"], 3);
    EXPECT_NEAR(solve["objective"].get<double>(), v.makespan, 1e-6);
    EXPECT_LE(solve["bound"].get<double>(), v.makespan + 1e-6);
    const double optimum =
        readSchedule(exact[n].solutionPath, inst).document["solve"]["objective"].get<double>();
    EXPECT_GE(v.makespan, optimum - 1e-4) << pairs[n].name;
  }
  const nlohmann::json summary = nlohmann::json::parse(readFile(o.outDir + "/expert.json"));
  EXPECT_EQ(summary["method"], "lns");
  EXPECT_EQ(summary["start"], "edf");
  // What cannot be an expert: a constructive method, a start for the MILP.
  ExpertOptions bad = o;
  bad.method = "cedf";
  EXPECT_THAT([&] { runExpert(bad); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--method: \"cedf\"")));
  bad = o;
  bad.method = "milp";
  EXPECT_THAT([&] { runExpert(bad); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--warm-start")));
  bad = o;
  bad.startMethod = "lns";
  EXPECT_THAT([&] { runExpert(bad); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--warm-start: \"lns\"")));
}

TEST(Network, SavedAndLoadedModelsGiveIdenticalOutputs) {
  torch::manual_seed(3);
  learn::PolicyNet net(learn::NetConfig{16, 2});
  const std::string path = scratch("m.pt").string();
  learn::saveModel(path, net, {"bc", "{}"});
  learn::ModelMeta meta;
  learn::PolicyNet loaded = learn::loadModel(path, &meta);
  EXPECT_EQ(meta.name, "bc");
  EXPECT_EQ(meta.predicts, learn::kModelPredicts);
  EXPECT_EQ(meta.formatVersion, learn::kModelFormatVersion);
  // The shipped models are of format version 1 (before `predicts`): still read, as what they
  // are.
  learn::ModelMeta shipped;
  learn::loadModel(findShippedModel("bcrl"), &shipped);
  EXPECT_EQ(shipped.formatVersion, 1);
  EXPECT_EQ(shipped.predicts, learn::kModelPredicts);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Instance inst = generated(4, 10, seed);
    Rng rng(seed);
    const auto decisions = learn::rollout(net, inst, &rng);
    const learn::Episode ep = learn::buildEpisode(inst, decisions);
    torch::NoGradGuard noGrad;
    net->eval();
    EXPECT_TRUE(torch::equal(learn::episodeLogProbs(net, ep).logProb,
                             learn::episodeLogProbs(loaded, ep).logProb));
  }
  // Through the public interface too: the same schedules, greedy and sampled.
  const auto a = GnnPolicy::load(path), b = GnnPolicy::load(path);
  const Instance inst = generated(6, 15, 9);
  EXPECT_EQ(a->schedule(inst), b->schedule(inst));
  EXPECT_EQ(a->sample(inst, 4), b->sample(inst, 4));
  EXPECT_EQ(a->name(), "bc");
}

TEST(Network, EveryScheduleIsStructurallyValidAndOnlyWindowsCanBreak) {
  torch::manual_seed(1);
  learn::PolicyNet net(learn::NetConfig{16, 2});
  const std::string path = scratch("m.pt").string();
  learn::saveModel(path, net, {"bc", "{}"});
  const auto policy = GnnPolicy::load(path);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Instance inst =
        generated(1 + static_cast<int>(seed % 7), 3 + 2 * static_cast<int>(seed), seed);
    for (const Schedule& s : {policy->schedule(inst), policy->sample(inst, seed, 2.0)}) {
      ASSERT_EQ(static_cast<int>(s.tasks.size()), inst.numTasks());
      for (int k = 0; k < inst.numTasks(); ++k) {
        ASSERT_GE(s.tasks[k].agent, 0);
        EXPECT_TRUE(inst.canDo(s.tasks[k].agent, k));
      }
      const ValidationReport v = validateSchedule(inst, s);
      for (const TaskVerdict& t : v.tasks)
        for (const std::string& why : t.reasons)
          EXPECT_THAT(why, HasSubstr("deadline")) << "seed " << seed;
    }
  }
}

TEST(Network, TrainingLossFallsAndValidationAccuracyRises) {
  BcOptions o;
  o.expertDir = tinyExpert();
  o.out = scratch("bc.pt").string();
  o.epochs = 25;
  o.patience = 100;
  o.hidden = 16;
  o.batch = 4;
  o.validationFraction = 0.25;
  o.seed = 2;
  std::vector<BcEpoch> epochs;
  const BcResult r = trainBc(o, [&](const BcEpoch& e, bool) { epochs.push_back(e); });
  ASSERT_EQ(epochs.size(), 25u);
  EXPECT_EQ(r.trainInstances, 15);
  EXPECT_EQ(r.validationInstances, 5);
  EXPECT_LT(epochs.back().trainLoss, 0.8 * epochs.front().trainLoss);
  double bestLateAccuracy = 0;
  for (std::size_t e = 10; e < epochs.size(); ++e)
    bestLateAccuracy = std::max(bestLateAccuracy, epochs[e].validationAccuracy);
  EXPECT_GT(bestLateAccuracy, epochs.front().validationAccuracy);
  EXPECT_TRUE(fs::exists(o.out));
  EXPECT_FALSE(fs::exists(o.out + ".ckpt")) << "the checkpoint outlives a finished run";
}

namespace {

// A short behaviour-cloning run on the tiny expert set, the one the resume tests interrupt.
BcOptions fourEpochs(const std::string& model) {
  BcOptions o;
  o.expertDir = tinyExpert();
  o.epochs = 4;
  o.patience = 100;
  o.hidden = 8;
  o.batch = 4;
  o.out = scratch(model).string();
  return o;
}

}  // namespace

TEST(Network, InterruptedTrainingResumesToTheSameModel) {
  BcOptions o = fourEpochs("whole.pt");
  trainBc(o);
  BcOptions cut = o;
  cut.out = scratch("cut.pt").string();
  trainBc(cut, [](const BcEpoch& e, bool) {
    if (e.epoch == 2) setInterruptRequested(true);
  });
  setInterruptRequested(false);
  ASSERT_TRUE(fs::exists(cut.out + ".ckpt"));
  const BcResult resumed = trainBc(cut);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(resumed.history.size(), 4u);
  learn::PolicyNet a = learn::loadModel(o.out), b = learn::loadModel(cut.out);
  const auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i)
    EXPECT_TRUE(torch::allclose(pa[i], pb[i], 1e-6, 1e-7));
}

namespace {

// RL options from a small BC model trained on the tiny expert folder (batch 2, validation
// every iteration), for the RL tests to set their rewards on.
RlOptions rlFromTinyBc(int bcEpochs, int iterations, int samples) {
  BcOptions bc;
  bc.expertDir = tinyExpert();
  bc.out = scratch("bc.pt").string();
  bc.epochs = bcEpochs;
  bc.hidden = 8;
  trainBc(bc);
  RlOptions o;
  o.init = bc.out;
  o.expertDir = tinyExpert();
  o.out = scratch("rl.pt").string();
  o.iterations = iterations;
  o.batch = 2;
  o.samples = samples;
  o.evalEvery = 1;
  return o;
}

}  // namespace

TEST(Network, ReinforceRunsWithTheSolverRewardAndKeepsTheBest) {
  RlOptions o = rlFromTinyBc(3, 3, 2);
  o.solverWeight = 0.5;
  o.nodeCap = 50;
  o.solverTimeLimit = 10;
  const RlResult r = trainRl(o);
  ASSERT_EQ(r.history.size(), 3u);
  // The reported best is the best of what was evaluated, the initial model included (a
  // bookkeeping error in either direction fails here; best >= initial alone cannot).
  double best = r.initialValidationScore;
  for (const RlIteration& it : r.history) best = std::max(best, it.validationScore);
  EXPECT_DOUBLE_EQ(r.bestValidationScore, best);
  for (const RlIteration& it : r.history) {
    EXPECT_GE(it.meanEffort, 0.0);
    EXPECT_LE(it.meanEffort, 1.0);
    EXPECT_NEAR(it.meanReward, it.meanScore - 0.5 * it.meanEffort, 1e-9);
  }
  const auto policy = GnnPolicy::load(o.out);
  EXPECT_EQ(policy->name(), "bcrl");
}

TEST(Network, PipelineRewardsEnterTheRewardAsDocumented) {
  RlOptions o = rlFromTinyBc(2, 2, 3);
  o.solverWeight = 0;
  o.feasibleWeight = 0.3;
  o.violationWeight = 2.0;
  o.pipelineWeight = 0.5;
  o.pipelineIterations = 2;
  const RlResult r = trainRl(o);
  ASSERT_EQ(r.history.size(), 2u);
  for (const RlIteration& it : r.history) {
    EXPECT_GE(it.meanFeasible, 0.0);
    EXPECT_LE(it.meanFeasible, 1.0);
    EXPECT_GE(it.meanPipelineGap, 0.0);
    EXPECT_LE(it.meanPipelineGap, 1.0);
    EXPECT_GE(it.meanViolation, 0.0);
    EXPECT_LE(it.meanViolation, 1.0);
    // A sample is feasible exactly when it has no violation: the shares cannot both be 1 or 0.
    if (it.meanFeasible == 1.0) {
      EXPECT_EQ(it.meanViolation, 0.0);
    }
    if (it.meanViolation == 0.0) {
      EXPECT_EQ(it.meanFeasible, 1.0);
    }
    EXPECT_NEAR(
        it.meanReward,
        it.meanScore + 0.3 * it.meanFeasible - 2.0 * it.meanViolation - 0.5 * it.meanPipelineGap,
        1e-9);
  }
  const nlohmann::json side =
      nlohmann::json::parse(readFile(fs::path(o.out).replace_extension(".json").string()));
  EXPECT_EQ(side["options"]["feasible_weight"], 0.3);
  EXPECT_EQ(side["options"]["violation_weight"], 2.0);
  EXPECT_TRUE(side["history"][0].contains("mean_violation"));
  EXPECT_TRUE(side["history"][0].contains("mean_pipeline_gap"));
}

TEST(Network, PipelineGapIsRepeatableAndNoWorseThanTheRepairedStart) {
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(4, 2)); ++seed) {
    const Instance inst = generated(5, 12, 900 + seed);
    const double lb = makespanLowerBound(inst);
    for (const char* name : {"edf", "cedf"}) {
      const Schedule start = makeHeuristicPolicy(name)->schedule(inst);
      const double gap = pipelineGap(inst, start, 4);
      EXPECT_DOUBLE_EQ(gap, pipelineGap(inst, start, 4)) << seed << " " << name;
      EXPECT_GE(gap, 0.0);
      EXPECT_LE(gap, 1.0);
      // LNS never makes the repaired start worse: its gap bounds the pipeline's.
      RepairOptions ro;
      ro.sub.timeLimitSeconds = 30;
      ro.timeLimitSeconds = 300;
      const RepairResult rep = repairSchedule(inst, start, ro);
      if (!rep.schedule) {
        EXPECT_EQ(gap, 1.0);
        continue;
      }
      const double repaired =
          std::clamp((validateSchedule(inst, *rep.schedule).makespan - lb) / lb, 0.0, 1.0);
      EXPECT_LE(gap, repaired + 1e-9) << seed << " " << name;
      EXPECT_DOUBLE_EQ(pipelineGap(inst, start, 0), repaired) << seed << " " << name;
    }
  }
  // The optimum's gap is its own distance to the bound: nothing improves on it.
  const Instance inst = generated(3, 6, 77);
  const MilpScheduleResult opt = solveSchedulingMilp(inst, {});
  ASSERT_EQ(opt.solve.status, SolveStatus::Optimal);
  const double lb = makespanLowerBound(inst);
  EXPECT_NEAR(pipelineGap(inst, *opt.schedule, 3),
              std::clamp((validateSchedule(inst, *opt.schedule).makespan - lb) / lb, 0.0, 1.0),
              1e-6);
}

TEST(Network, BadModelFilesAreClearErrors) {
  const std::string notTorch = scratch("x.pt").string();
  writeFileAtomic(notTorch, "{\"format\": \"headstart-instance\"}");
  EXPECT_THAT([&] { GnnPolicy::load(notTorch); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("x.pt: not a headstart model")));
  EXPECT_THAT([&] { GnnPolicy::load(scratch("missing.pt").string()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("model file not found")));
  // A torch archive of something else.
  const std::string other = scratch("other.pt").string();
  {
    torch::serialize::OutputArchive a;
    a.write("weights", torch::ones({3}));
    a.save_to(other);
  }
  EXPECT_THAT([&] { GnnPolicy::load(other); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("headstart_format missing")));
  // Another feature layout.
  const std::string layout = scratch("layout.pt").string();
  {
    torch::serialize::OutputArchive a;
    a.write("headstart_format", c10::IValue(std::string(learn::kModelFormat)));
    a.write("format_version", c10::IValue(static_cast<std::int64_t>(learn::kModelFormatVersion)));
    a.write("feature_layout", c10::IValue(static_cast<std::int64_t>(kFeatureLayoutVersion + 7)));
    a.save_to(layout);
  }
  EXPECT_THAT([&] { GnnPolicy::load(layout); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("feature_layout")));
  // A model of another kind (what it predicts), and a format from the future.
  const std::string kind = scratch("kind.pt").string();
  {
    torch::serialize::OutputArchive a;
    a.write("headstart_format", c10::IValue(std::string(learn::kModelFormat)));
    a.write("format_version", c10::IValue(static_cast<std::int64_t>(learn::kModelFormatVersion)));
    a.write("feature_layout", c10::IValue(static_cast<std::int64_t>(kFeatureLayoutVersion)));
    a.write("predicts", c10::IValue(std::string("task-durations")));
    a.save_to(kind);
  }
  EXPECT_THAT([&] { GnnPolicy::load(kind); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "kind.pt: predicts: \"task-durations\" (this build's policies use models that "
                  "predict \"assignment-scores\")")));
  const std::string future = scratch("future.pt").string();
  {
    torch::serialize::OutputArchive a;
    a.write("headstart_format", c10::IValue(std::string(learn::kModelFormat)));
    a.write("format_version",
            c10::IValue(static_cast<std::int64_t>(learn::kModelFormatVersion + 1)));
    a.save_to(future);
  }
  EXPECT_THAT([&] { GnnPolicy::load(future); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("format_version: 3")));
  // Truncated.
  torch::manual_seed(1);
  learn::PolicyNet net(learn::NetConfig{8, 1});
  const std::string good = scratch("good.pt").string(), cut = scratch("cut.pt").string();
  learn::saveModel(good, net, {"bc", "{}"});
  const std::string bytes = readFile(good);
  writeFileAtomic(cut, bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(GnnPolicy::load(cut), InputError);
}

TEST(Network, DamagedWeightsAndHugeHeadersAreRefusedBeforeUse) {
  torch::manual_seed(2);
  learn::PolicyNet net(learn::NetConfig{8, 1});
  // A NaN weight.
  {
    torch::NoGradGuard noGrad;
    const auto params = net->parameters();
    params.front().view(-1)[0] = std::numeric_limits<float>::quiet_NaN();
  }
  const std::string nan = scratch("nan.pt").string();
  learn::saveModel(nan, net, {"bc", "{}"});
  EXPECT_THAT([&] { GnnPolicy::load(nan); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("NaN or infinite weights")));
  // A weight record of another shape (cut short): torch's loader alone would take it.
  learn::PolicyNet small(learn::NetConfig{8, 1});
  {
    torch::NoGradGuard noGrad;
    auto params = small->parameters();
    torch::Tensor p = params.front();
    p.set_(p.view(-1).narrow(0, 0, p.numel() / 2).clone());
  }
  const std::string cut = scratch("short.pt").string();
  learn::saveModel(cut, small, {"bc", "{}"});
  EXPECT_THAT([&] { GnnPolicy::load(cut); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("does not fit the network")));
  // A header asking for a huge network is refused before anything is allocated.
  const std::string huge = scratch("huge.pt").string();
  {
    torch::serialize::OutputArchive a;
    a.write("headstart_format", c10::IValue(std::string(learn::kModelFormat)));
    a.write("format_version", c10::IValue(static_cast<std::int64_t>(learn::kModelFormatVersion)));
    a.write("feature_layout", c10::IValue(static_cast<std::int64_t>(kFeatureLayoutVersion)));
    a.write("predicts", c10::IValue(std::string(learn::kModelPredicts)));
    a.write("hidden", c10::IValue(static_cast<std::int64_t>(1 << 20)));
    a.write("layers", c10::IValue(static_cast<std::int64_t>(64)));
    a.save_to(huge);
  }
  EXPECT_THAT([&] { GnnPolicy::load(huge); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("hidden must be an integer in [4, 512], not 1048576")));
}

// A run resumed after its model file (the best weights so far) was removed is refused, and
// the checkpoint, the only other copy of the trained weights, is kept.
TEST(Network, ResumeWithoutTheModelFileIsRefusedAndKeepsTheCheckpoint) {
  BcOptions o = fourEpochs("gone.pt");
  trainBc(o, [](const BcEpoch& e, bool) {
    if (e.epoch == 2) setInterruptRequested(true);
  });
  setInterruptRequested(false);
  ASSERT_TRUE(fs::exists(o.out + ".ckpt"));
  ASSERT_TRUE(fs::exists(o.out));
  fs::remove(o.out);
  try {
    trainBc(o);
    FAIL() << "resumed without its model file";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing"));
    EXPECT_THAT(e.what(), HasSubstr(o.out));
  }
  EXPECT_TRUE(fs::exists(o.out + ".ckpt"));
}

// The model reader against damaged files (libFuzzer cannot build torch's headers with clang
// 14, so this seeded mutation test stands in for a fuzz target; `make sanitize` runs it under
// ASan/UBSan): byte flips, zeroed and duplicated ranges and truncations of a real model file
// are refused with an InputError or load into a policy that schedules every task; nothing
// else is thrown and nothing crashes.
TEST(Network, DamagedModelFilesAreRefusedOrWork) {
  torch::manual_seed(3);
  learn::PolicyNet net(learn::NetConfig{8, 1});
  const std::string good = scratch("good.pt").string();
  learn::saveModel(good, net, {"bc", "{}"});
  const std::string bytes = readFile(good);
  ASSERT_GT(bytes.size(), 100u);
  const Instance inst = generated(3, 6, 11);
  const std::string path = scratch("damaged.pt").string();
  Rng rng(20261215);
  int refused = 0, loaded = 0, checksums = 0;
  for (int trial = 0; trial < 160; ++trial) {
    std::string b = bytes;
    const std::size_t at = rng.below(b.size());
    switch (trial % 4) {
      case 0:  // a few flipped bytes
        for (int k = 0; k < 1 + static_cast<int>(rng.below(8)); ++k)
          b[rng.below(b.size())] ^= static_cast<char>(1 + rng.below(255));
        break;
      case 1:  // truncated
        b.resize(at);
        break;
      case 2:  // a zeroed range
        for (std::size_t k = at; k < std::min(b.size(), at + 1 + rng.below(64)); ++k) b[k] = 0;
        break;
      default:  // a duplicated range
        b.insert(at, b.substr(at, 1 + rng.below(64)));
        break;
    }
    writeFileAtomic(path, b);
    try {
      const auto policy = GnnPolicy::load(path);
      const Schedule s = policy->schedule(inst);
      EXPECT_EQ(static_cast<int>(s.tasks.size()), inst.numTasks()) << "trial " << trial;
      ++loaded;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path)) << "trial " << trial;
      ++refused;
      checksums += std::string(e.what()).find("checksum") != std::string::npos;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "trial " << trial << ": not an InputError: " << e.what();
    }
  }
  EXPECT_GT(refused, 50) << "the mutations must reach the reader's checks";
  EXPECT_EQ(refused + loaded, 160);
  // Damage inside an entry is caught by its CRC-32 before torch reads the archive (torch's
  // reader crashed, sometimes only, on some of these files).
  EXPECT_GT(checksums, 10);
}

TEST(Network, PredictedAssignmentsAreDistributionsOverAbleAgentsAndRepeat) {
  const auto policy = GnnPolicy::load(findShippedModel("bcrl"));
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(5, 10), 600 + seed);
    const AssignmentPrediction p = policy->predictAssignments(inst, 8, seed);
    ASSERT_EQ(p.probability.size(), static_cast<std::size_t>(inst.numAgents() * inst.numTasks()));
    for (int k = 0; k < inst.numTasks(); ++k) {
      double sum = 0.0;
      for (int i = 0; i < inst.numAgents(); ++i) {
        if (!inst.canDo(i, k)) {
          EXPECT_EQ(p(i, k), 0.0) << "task " << k << " agent " << i;
        }
        sum += p(i, k);
      }
      EXPECT_NEAR(sum, 1.0, 1e-9) << "task " << k;
      EXPECT_GE(p.confidence(k), 1.0 / inst.numAgents() - 1e-9);
    }
    const AssignmentPrediction again = policy->predictAssignments(inst, 8, seed);
    EXPECT_EQ(p.probability, again.probability);
    // One sample is one rollout: every share is 0 or 1.
    for (double v : policy->predictAssignments(inst, 1, seed).probability)
      EXPECT_TRUE(v == 0.0 || v == 1.0);
  }
  EXPECT_THROW(policy->predictAssignments(generateInstance(test::paramsOfSize(3, 5), 1), 0, 1),
               InputError);
}

TEST(Network, SoftmaxPredictionsAreDistributionsThatTheGreedyRolloutFollows) {
  // predictSoftmax: for each task, the network's softmax over the agents it could go to at the
  // step the greedy rollout dispatched it. Over a task's able agents it sums to 1, it repeats,
  // and the greedy schedule gives each task the agent the prediction is surest of (the
  // greedy choice is the highest score of its step, so the highest among that task's).
  // Against the softmax of torch's scores, replayed step by step here.
  const auto policy = GnnPolicy::load(findShippedModel("bcrl"));
  learn::PolicyNet net = learn::loadModel(findShippedModel("bcrl"));
  torch::NoGradGuard noGrad;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(5, 2)); ++seed) {
    const Instance inst =
        generated(4 + static_cast<int>(seed), 8 + 4 * static_cast<int>(seed), 640 + seed);
    const AssignmentPrediction p = policy->predictSoftmax(inst);
    EXPECT_EQ(p.samples, 0);
    ASSERT_EQ(p.probability.size(), static_cast<std::size_t>(inst.numAgents() * inst.numTasks()));
    const Schedule greedy = policy->schedule(inst);
    for (int k = 0; k < inst.numTasks(); ++k) {
      double sum = 0.0;
      for (int i = 0; i < inst.numAgents(); ++i) {
        if (!inst.canDo(i, k)) {
          EXPECT_EQ(p(i, k), 0.0) << "task " << k << " agent " << i;
        }
        EXPECT_GE(p(i, k), 0.0);
        sum += p(i, k);
      }
      EXPECT_NEAR(sum, 1.0, 1e-9) << "task " << k << " seed " << seed;
      EXPECT_EQ(p.likeliestAgent(k), greedy.tasks[static_cast<std::size_t>(k)].agent)
          << "task " << k << " seed " << seed;
    }
    EXPECT_EQ(policy->predictSoftmax(inst).probability, p.probability);
    // The reference: torch's scores of the greedy rollout's steps, softmax over the
    // dispatched task's candidates.
    const learn::Encoded enc = net->encode(learn::toTensors(instanceGraph(inst)));
    TimingEngine engine(inst, OrderHandling::Respect);
    DecisionStep step;
    while (engine.numScheduled() < inst.numTasks()) {
      decisionStep(inst, engine, step);
      std::vector<std::int64_t> a(step.agent.begin(), step.agent.end()),
          t(step.task.begin(), step.task.end());
      const torch::Tensor sc =
          net->score(enc, torch::tensor(a), torch::tensor(t),
                     torch::tensor(step.features).view({step.size(), kCandidateFeatures}));
      const auto c = static_cast<std::size_t>(sc.argmax().item<std::int64_t>());
      const int task = step.task[c];
      const torch::Tensor mine = torch::tensor(t).eq(task);
      const torch::Tensor soft = torch::softmax(sc.masked_select(mine).to(torch::kFloat64), 0);
      int at = 0;
      for (int j = 0; j < step.size(); ++j) {
        if (step.task[static_cast<std::size_t>(j)] != task) continue;
        EXPECT_NEAR(p(step.agent[static_cast<std::size_t>(j)], task), soft[at++].item<double>(),
                    1e-4);
      }
      engine.append(step.agent[c], task);
    }
  }
}

TEST(Network, TheScorerOfRolloutsAgreesWithTheNetworksScore) {
  // The rollouts' scorer (plain C++, CandidateScorer) against the network's torch score() on
  // the candidates of random partial schedules: the shipped model and fresh networks of the
  // widths it has code for (16, 32, 64) and of one it does not (24), with the AVX2 code (where
  // the CPU has it) and the baseline code. Then the greedy rollout against one scored by
  // torch step by step: the same decisions.
  std::vector<learn::PolicyNet> nets = {learn::loadModel(findShippedModel("bcrl"))};
  for (int width : {16, 24, 32, 64}) {
    torch::manual_seed(static_cast<std::uint64_t>(width));
    learn::NetConfig config;
    config.hidden = width;
    nets.emplace_back(config);
    nets.back()->eval();
  }
  torch::NoGradGuard noGrad;
  double worst = 0.0;
  int scored = 0;
  for (std::size_t m = 0; m < nets.size(); ++m) {
    learn::PolicyNet& net = nets[m];
    for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(4, 2)); ++seed) {
      const Instance inst = generated(5 + static_cast<int>(seed), 12 + 3 * static_cast<int>(seed),
                                      800 + seed + 10 * m);
      const learn::Encoded enc = net->encode(learn::toTensors(instanceGraph(inst)));
      const learn::CandidateScorer scorer(net, enc), baseline(net, enc, false);
      Rng rng(seed);
      TimingEngine engine(inst, OrderHandling::Respect);
      DecisionStep step;
      while (engine.numScheduled() < inst.numTasks()) {
        decisionStep(inst, engine, step);
        ASSERT_GT(step.size(), 0);
        std::vector<std::int64_t> a(step.agent.begin(), step.agent.end()),
            t(step.task.begin(), step.task.end());
        const torch::Tensor reference =
            net->score(enc, torch::tensor(a), torch::tensor(t),
                       torch::tensor(step.features).view({step.size(), kCandidateFeatures}))
                .contiguous();
        for (const learn::CandidateScorer* sc : {&scorer, &baseline}) {
          std::vector<float> mine(static_cast<std::size_t>(step.size()));
          sc->score(step.agent.data(), step.task.data(), step.features.data(), step.size(),
                    mine.data());
          for (int c = 0; c < step.size(); ++c) {
            const double r = reference[c].item<float>();
            worst = std::max(worst, std::abs(mine[static_cast<std::size_t>(c)] - r) /
                                        std::max(1.0, std::abs(r)));
            ++scored;
          }
        }
        const auto c = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(step.size())));
        engine.append(step.agent[c], step.task[c]);
      }
      // Greedy, scored by torch at every step.
      TimingEngine greedy(inst, OrderHandling::Respect);
      std::vector<std::pair<int, int>> byTorch;
      while (greedy.numScheduled() < inst.numTasks()) {
        decisionStep(inst, greedy, step);
        std::vector<std::int64_t> a(step.agent.begin(), step.agent.end()),
            t(step.task.begin(), step.task.end());
        const auto c =
            net->score(enc, torch::tensor(a), torch::tensor(t),
                       torch::tensor(step.features).view({step.size(), kCandidateFeatures}))
                .argmax()
                .item<std::int64_t>();
        byTorch.emplace_back(step.agent[static_cast<std::size_t>(c)],
                             step.task[static_cast<std::size_t>(c)]);
        greedy.append(byTorch.back().first, byTorch.back().second);
      }
      EXPECT_EQ(learn::rollout(net, inst, nullptr), byTorch) << "model " << m << " seed " << seed;
    }
  }
  EXPECT_GT(scored, 100);
  EXPECT_LT(worst, 1e-4);
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

// The budget reaches inside a rollout (at 500 x 2000 one greedy rollout takes over a minute):
// every 16 decisions the rest of it is asked of `stop`. A budget that always says no gives the
// greedy schedule itself; one that always says stop gives the greedy rollout up
// (RolloutAbandoned), and then the start stage takes cEDF's schedule and says why, while the
// policy as a method has no schedule within its limit. At 10 x 200 the rest after 16 decisions
// (184 more, each scoring hundreds of candidates) is far over the 0.01 s limit on any machine.
TEST(Network, ABudgetGivesUpALearnedRolloutThatWouldOutlastIt) {
  const auto policy = GnnPolicy::load(findShippedModel("bcrl"));
  const Instance inst = generateInstance(test::paramsOfSize(10, 200), 91);
  EXPECT_EQ(policy->bestRollout(inst, 1, 1, 0.5, {}, 1, [](double) { return false; }).schedule,
            policy->schedule(inst));
  std::vector<double> asked;
  EXPECT_THROW(policy->bestRollout(inst, 1, 1, 0.5, {}, 1,
                                   [&asked](double rest) {
                                     asked.push_back(rest);
                                     return true;
                                   }),
               RolloutAbandoned);
  // The stop rule alone (asked before sampled rollouts) leaves the greedy rollout whole.
  EXPECT_EQ(policy->bestRollout(inst, 3, 1, 0.5, [](double) { return true; }).schedule,
            policy->schedule(inst));
  ASSERT_EQ(asked.size(), 1u);  // at the 16th decision, with the rest at that pace
  EXPECT_GE(asked[0], 0.0);
  MethodContext ctx;
  ctx.timeLimitSeconds = 0.01;
  ctx.model = findShippedModel("bcrl");
  const MethodResult alone = runMethod("bcrl", inst, ctx);
  EXPECT_FALSE(alone.schedule);
  EXPECT_EQ(alone.status, SolveStatus::NoSolution);
  EXPECT_THAT(alone.message, ::testing::HasSubstr("would end past its share of the budget"));
  ctx.startMethod = "bcrl";
  const MethodResult started = runMethod("lns", inst, ctx);
  EXPECT_EQ(started.startSource, "cedf");
  EXPECT_THAT(started.clockDecided,
              ::testing::Contains(::testing::HasSubstr("bcrl's rollout given up by the clock")));
}

TEST(Network, TheBestOfRolloutsIsTheBestOfItsRolloutsMadeOneByOne) {
  // bestRollout against the rollouts made one at a time (schedule() and sample(), each
  // encoding the graph itself) and ranked here: feasible and shortest first, else least
  // violated; ties to the earlier. One rollout is the greedy schedule; a seed repeats.
  const auto policy = GnnPolicy::load(findShippedModel("bcrl"));
  int improved = 0;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(6, 2)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(6, 14), 700 + seed);
    const int K = 6;
    const double temperature = 0.7;
    const BestRollout best = policy->bestRollout(inst, K, seed, temperature);
    std::vector<Schedule> all = {policy->schedule(inst)};
    for (int s = 1; s < K; ++s) all.push_back(policy->sample(inst, seed + s - 1, temperature));
    int expected = 0, feasible = 0;
    std::vector<std::pair<double, double>> keys;
    for (const Schedule& s : all) {
      const ValidationReport v = validateSchedule(inst, s);
      feasible += v.feasible;
      keys.emplace_back(violationShare(inst, v), v.makespan);
      EXPECT_EQ(v.feasible, keys.back().first == 0.0);
    }
    for (int s = 1; s < K; ++s)
      if (keys[s] < keys[expected]) expected = s;
    EXPECT_EQ(best.rollouts, K);
    EXPECT_EQ(best.chosen, expected) << seed;
    EXPECT_EQ(best.feasible, feasible) << seed;
    EXPECT_DOUBLE_EQ(best.violation, keys[expected].first);
    EXPECT_TRUE(best.schedule == all[expected]) << seed;
    improved += keys[expected] < keys[0];
    EXPECT_TRUE(policy->bestRollout(inst, K, seed, temperature).schedule == best.schedule);
    const BestRollout one = policy->bestRollout(inst, 1, seed, temperature);
    EXPECT_EQ(one.chosen, 0);
    EXPECT_TRUE(one.schedule == all[0]);
  }
  RecordProperty("improved_on_greedy", improved);
  const Instance small = generateInstance(test::paramsOfSize(3, 5), 1);
  EXPECT_THROW(policy->bestRollout(small, 0, 1), InputError);
  EXPECT_THROW(policy->bestRollout(small, 4, 1, 0.0), InputError);
  EXPECT_THROW(policy->bestRollout(small, 4, 1, std::nan("")), InputError);
}

// Generator contract (as in Ecole): same seed, same instance; successive instances differ;
// the witness proves feasibility; windows and order constraints bind.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;

TEST(Generator, SameSeedGivesByteIdenticalFiles) {
  const GeneratorParams p;
  EXPECT_EQ(instanceToText(generateInstance(p, 7)), instanceToText(generateInstance(p, 7)));
}

TEST(Generator, DifferentSeedsGiveDifferentInstances) {
  const GeneratorParams p = headstart::test::paramsOfSize(5, 10);
  EXPECT_NE(generateInstance(p, 1).fingerprint(), generateInstance(p, 2).fingerprint());
}

TEST(Generator, SeedIsRecorded) {
  EXPECT_EQ(generateInstance(GeneratorParams{}, 9).data().provenance.seed, 9u);
}

TEST(Generator, ObstaclesDoNotOverlap) {
  for (int seed = 0; seed < 10; ++seed) {
    const Instance inst = generateInstance(GeneratorParams{}, seed);
    const auto& obs = inst.obstacles();
    EXPECT_EQ(obs.size(), 8u);
    for (std::size_t a = 0; a < obs.size(); ++a)
      for (std::size_t b = a + 1; b < obs.size(); ++b)
        EXPECT_GT(polygonDistance(obs[a].polygon, obs[b].polygon), 0.0);
  }
}

class GeneratorSeeds : public ::testing::TestWithParam<int> {};

TEST_P(GeneratorSeeds, WitnessIsFeasibleUnderTheValidator) {
  const GeneratedInstance g = generateWithWitness(GeneratorParams{}, GetParam());
  const Instance& inst = g.instance;
  const ValidationReport report = validateSchedule(inst, g.witness);
  EXPECT_TRUE(report.feasible);
  // And the timing engine, given the witness's sequences, reproduces it no later.
  const TimingResult timed =
      timeSequences(inst, agentSequences(g.witness, inst.numAgents()), OrderHandling::Respect);
  ASSERT_TRUE(timed.complete) << timed.problem;
  EXPECT_TRUE(validateSchedule(inst, timed.schedule).feasible);
  EXPECT_LE(makespan(timed.schedule), makespan(g.witness) + 1e-9);
  // The witness is not the instance's: the instance generated without it is the same one.
  EXPECT_EQ(generateInstance(GeneratorParams{}, GetParam()).fingerprint(), inst.fingerprint());
}

TEST_P(GeneratorSeeds, WindowsBind) {
  const Instance inst = generateInstance(GeneratorParams{}, GetParam());
  // Some release is later than any agent could arrive, and some deadline is shorter than
  // the loosest possible (latest deadline): windows are real constraints.
  int bindingReleases = 0, tightDeadlines = 0;
  for (int k = 0; k < inst.numTasks(); ++k) {
    double earliestArrival = INFINITY;
    for (int i = 0; i < inst.numAgents(); ++i)
      if (inst.canDo(i, k)) earliestArrival = std::min(earliestArrival, inst.travelFromStart(i, k));
    bindingReleases += inst.task(k).releaseSeconds > earliestArrival;
    tightDeadlines += inst.task(k).deadlineSeconds < 0.75 * inst.latestDeadline();
  }
  EXPECT_GT(bindingReleases, 0);
  EXPECT_GT(tightDeadlines, 0);
  EXPECT_GT(inst.order().size(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, GeneratorSeeds, ::testing::Range(0, 12));

TEST(Generator, ScalesTo20x100) {
  const GeneratedInstance g = generateWithWitness(headstart::test::paramsOfSize(20, 100), 3);
  const Instance& inst = g.instance;
  EXPECT_EQ(inst.numTasks(), 100);
  EXPECT_FALSE(inst.travel().pathsStored);  // large instances leave the paths out of the file
  EXPECT_TRUE(validateSchedule(inst, g.witness).feasible);
  EXPECT_LT(instanceToText(inst).size(), 2'000'000u);
}

TEST(Generator, BadParametersAreNamed) {
  GeneratorParams p;
  p.deadlineSlack = -1;
  try {
    generateInstance(p, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("deadline_slack"), std::string::npos);
  }
}

// Each family of sites sets its knobs, records its name, and every instance of it keeps a
// witness the validator accepts (so a benchmark on the family knows a schedule exists); the
// tight family's windows are narrower than the default's. An unknown family names the others.
TEST(Generator, EachFamilyKeepsItsWitnessAndItsKnobs) {
  double defaultWindow = 0.0, tightWindow = 0.0;
  for (const SiteFamily& f : siteFamilies()) {
    GeneratorParams p = headstart::test::paramsOfSize(6, 15);
    applySiteFamily(p, f.name);
    EXPECT_EQ(p.family, f.name);
    EXPECT_DOUBLE_EQ(p.deadlineSlack, f.deadlineSlack);
    EXPECT_DOUBLE_EQ(p.skillProbability, f.skillProbability);
    EXPECT_FALSE(f.models.empty());
    for (int seed = 0; seed < 3; ++seed) {
      const GeneratedInstance g = generateWithWitness(p, static_cast<std::uint64_t>(seed));
      EXPECT_TRUE(validateSchedule(g.instance, g.witness).feasible) << f.name << " " << seed;
      EXPECT_NE(g.instance.data().provenance.generator.find("\"family\":\"" + f.name + "\""),
                std::string::npos);
      double window = 0.0;
      for (int k = 0; k < g.instance.numTasks(); ++k)
        window += g.instance.task(k).deadlineSeconds - g.instance.task(k).releaseSeconds;
      if (f.name == "default") defaultWindow += window;
      if (f.name == "tight") tightWindow += window;
    }
  }
  EXPECT_LT(tightWindow, defaultWindow);
  GeneratorParams p;
  try {
    applySiteFamily(p, "generous");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tight"), std::string::npos) << e.what();
  }
}

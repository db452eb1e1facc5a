// The problem model rejects every inconsistency at construction, naming field and value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"

using namespace headstart;
using headstart::test::smallSite;
using ::testing::HasSubstr;

namespace {
std::string errorOf(InstanceData d) {
  try {
    Instance instance(std::move(d));
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(Instance, SmallSiteIsValid) {
  EXPECT_EQ(errorOf(smallSite()), "no error");
}

TEST(Instance, NegativeDurationIsRejected) {
  auto d = smallSite();
  d.tasks[1].durationSeconds[0] = -2;
  EXPECT_THAT(errorOf(d), HasSubstr("tasks[1] (\"t1\").durations[0]: -2 must be greater than 0"));
}

TEST(Instance, ZeroDurationIsRejected) {
  auto d = smallSite();
  d.tasks[0].durationSeconds[1] = 0;
  EXPECT_THAT(errorOf(d), HasSubstr("durations[1]: 0 must be greater than 0"));
}

TEST(Instance, ZeroSpeedIsRejected) {
  auto d = smallSite();
  d.agents[1].speedMps = 0;
  EXPECT_THAT(errorOf(d), HasSubstr("agents[1] (\"a1\").speed: 0 must be greater than 0"));
}

TEST(Instance, NaNAndInfinityAreRejected) {
  auto d = smallSite();
  d.tasks[2].releaseSeconds = std::nan("");
  EXPECT_THAT(errorOf(d), HasSubstr("tasks[2] (\"t2\").release: NaN is not a finite number"));
  d = smallSite();
  d.agents[0].start.x = INFINITY;
  EXPECT_THAT(errorOf(d), HasSubstr("agents[0] (\"a0\").start.x: infinity"));
}

TEST(Instance, DeadlineBeforeReleasePlusFastestDurationIsRejected) {
  auto d = smallSite();
  d.tasks[0].releaseSeconds = 50;
  d.tasks[0].deadlineSeconds = 54;  // fastest duration is 5
  EXPECT_THAT(errorOf(d), HasSubstr("tasks[0] (\"t0\").deadline: 54 is earlier than release 50 "
                                    "plus the fastest duration 5"));
}

TEST(Instance, BestEffortAcceptsTasksThatCanNeverBeOnTime) {
  // For the on-time objective: the same data is accepted, the task named, nothing else changes.
  auto d = smallSite();
  d.tasks[0].releaseSeconds = 50;
  d.tasks[0].deadlineSeconds = 54;
  d.tasks[2].deadlineSeconds = d.tasks[2].releaseSeconds + 0.5;
  d.bestEffort = true;
  const Instance inst(d);
  EXPECT_EQ(inst.neverOnTime(), (std::vector<int>{0, 2}));
  auto plain = smallSite();
  plain.bestEffort = true;
  EXPECT_TRUE(Instance(plain).neverOnTime().empty());
  // Every other check still holds under best effort.
  d.agents[1].speedMps = 0;
  EXPECT_THAT(errorOf(d), HasSubstr("agents[1] (\"a1\").speed: 0 must be greater than 0"));
}

TEST(Instance, CyclicOrderConstraintsAreRejectedWithTheCycle) {
  auto d = smallSite();
  d.order = {{0, 1, 0}, {1, 2, 1}, {2, 0, 0}};
  const std::string e = errorOf(d);
  EXPECT_THAT(e, HasSubstr("order: the order constraints form a cycle: "));
  // Each task once, in edge order, back to the first (any rotation of t0 -> t1 -> t2).
  const std::string cycle = e.substr(e.find("cycle: ") + 7);
  EXPECT_TRUE(cycle == "\"t0\" -> \"t1\" -> \"t2\" -> \"t0\"" ||
              cycle == "\"t1\" -> \"t2\" -> \"t0\" -> \"t1\"" ||
              cycle == "\"t2\" -> \"t0\" -> \"t1\" -> \"t2\"")
      << cycle;
}

TEST(Instance, SelfAndDuplicateOrderConstraintsAreRejected) {
  auto d = smallSite();
  d.order = {{1, 1, 0}};
  EXPECT_THAT(errorOf(d), HasSubstr("order[0]: task \"t1\" cannot be ordered before itself"));
  d.order = {{0, 1, 0}, {0, 1, 2}};
  EXPECT_THAT(errorOf(d), HasSubstr("order[1]: duplicate constraint"));
}

TEST(Instance, TaskInsideAnObstacleIsRejected) {
  auto d = smallSite();
  d.tasks[2].location = {10, 10};
  EXPECT_THAT(errorOf(d),
              HasSubstr("tasks[2] (\"t2\").location: (10, 10) lies inside obstacle \"B0\""));
}

TEST(Instance, StartOverlappingAnObstacleIsRejected) {
  auto d = smallSite();
  d.agents[1].start = {12.5, 10};  // radius 1 reaches into the obstacle
  EXPECT_THAT(errorOf(d), HasSubstr("agents[1] (\"a1\").start"));
  EXPECT_THAT(errorOf(d), HasSubstr("overlaps obstacle \"B0\""));
}

TEST(Instance, SizeMismatchIsRejected) {
  auto d = smallSite();
  d.tasks[1].durationSeconds.push_back(3);
  EXPECT_THAT(errorOf(d),
              HasSubstr("tasks[1] (\"t1\").durations: has 3 entries but there are 2 agents"));
}

TEST(Instance, DuplicateIdsAreRejected) {
  auto d = smallSite();
  d.tasks[2].id = "t0";
  EXPECT_THAT(errorOf(d), HasSubstr("duplicate task id \"t0\""));
  d = smallSite();
  d.agents[1].id = "a0";
  EXPECT_THAT(errorOf(d), HasSubstr("duplicate agent id \"a0\""));
}

TEST(Instance, TaskNobodyCanDoIsRejected) {
  auto d = smallSite();
  d.tasks[1].durationSeconds = {kCannotDo, kCannotDo};
  EXPECT_THAT(errorOf(d), HasSubstr("no agent can do this task"));
}

TEST(Instance, LocationOutsideTheSiteIsRejected) {
  auto d = smallSite();
  d.tasks[0].location = {25, 3};
  EXPECT_THAT(errorOf(d), HasSubstr("lies outside the site"));
}

TEST(Instance, SelfIntersectingObstacleIsRejected) {
  auto d = smallSite();
  d.obstacles[0].polygon = {{8, 8}, {12, 12}, {12, 8}, {8, 12}};
  EXPECT_THAT(errorOf(d), HasSubstr("obstacles[0] (\"B0\").polygon: is not a simple polygon"));
}

TEST(Instance, ClockwiseObstacleIsNormalised) {
  auto d = smallSite();
  d.obstacles[0].polygon = {{8, 8}, {8, 12}, {12, 12}, {12, 8}};
  Instance instance(d);
  EXPECT_GT(signedArea(instance.obstacles()[0].polygon), 0);
}

TEST(Instance, UnreachableTaskIsRejectedOnceTravelIsKnown) {
  // Wall the task t1 in: only the capable agent a0 may do it, and nobody reaches it.
  auto d = smallSite();
  d.tasks[1].location = {18.5, 18.5};
  d.obstacles.push_back({"W0", ObstacleKind::Other, {{16, 16}, {20, 16}, {20, 17}, {16, 17}}});
  d.obstacles.push_back({"W1", ObstacleKind::Other, {{16, 17}, {17, 17}, {17, 20}, {16, 20}}});
  const Instance site(d);
  std::vector<Unreachable> unreachable;
  try {
    planInstance(site, PlannerOptions{}, &unreachable);
    FAIL() << "expected an unreachable task";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tasks[1] (\"t1\"): is unreachable"));
  }
}

TEST(Instance, TravelTimesAreDistancesOverSpeed) {
  const Instance inst = headstart::test::plannedSmall();
  for (int i = 0; i < inst.numAgents(); ++i)
    for (int j = 0; j < inst.numTasks(); ++j)
      for (int k = 0; k < inst.numTasks(); ++k)
        EXPECT_DOUBLE_EQ(inst.travelBetween(i, j, k),
                         inst.travelDistanceBetween(i, j, k) / inst.agent(i).speedMps);
  EXPECT_FALSE(inst.canDo(1, 1));
  EXPECT_TRUE(inst.canDo(0, 1));
}

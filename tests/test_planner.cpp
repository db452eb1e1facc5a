// Both planners: paths are collision-free under an exact check, never shorter than the exact
// planner's, travel satisfies the triangle inequality, and unreachable places are reported.
#include <gtest/gtest.h>

#include <algorithm>

#include "fixtures.hpp"
#include "headstart/motion/free_space.hpp"
#include "headstart/motion/planner.hpp"
#include "motion/graph_search.hpp"

using namespace headstart;

namespace {

Instance bareSite(std::uint64_t seed, int agents = 6, int tasks = 12) {
  InstanceData d = generateInstance(headstart::test::paramsOfSize(agents, tasks), seed).data();
  d.travel.reset();
  return Instance(d);
}

// Exact check against the original polygons: every segment keeps the footprint's distance.
void expectCollisionFree(const Instance& inst, const std::vector<Point>& path, double radius) {
  ASSERT_GE(path.size(), 2u);
  for (std::size_t s = 1; s < path.size(); ++s) {
    for (const Obstacle& ob : inst.obstacles())
      ASSERT_GE(segmentPolygonDistance(path[s - 1], path[s], ob.polygon), radius - 1e-6)
          << "segment " << s << " hits " << ob.id;
    ASSERT_GE(path[s].x, radius - 1e-6);
    ASSERT_LE(path[s].x, inst.data().siteWidthMeters - radius + 1e-6);
    ASSERT_GE(path[s].y, radius - 1e-6);
    ASSERT_LE(path[s].y, inst.data().siteHeightMeters - radius + 1e-6);
  }
}

PlannerOptions roadmap() {
  PlannerOptions o;
  o.kind = PlannerKind::Roadmap;
  o.seed = 11;
  return o;
}

}  // namespace

class Planners : public ::testing::TestWithParam<std::tuple<PlannerKind, int>> {};

TEST_P(Planners, PathsAreCollisionFreeAndMatchTheirLength) {
  const auto [kind, seed] = GetParam();
  PlannerOptions options = kind == PlannerKind::Roadmap ? roadmap() : PlannerOptions{};
  const Instance inst = planInstance(bareSite(seed), options);
  for (int i = 0; i < inst.numAgents(); ++i) {
    const double r = inst.agent(i).radiusMeters;
    for (int k = 0; k < inst.numTasks(); ++k) {
      const auto start = startPath(inst, i, k);
      expectCollisionFree(inst, start, r);
      EXPECT_NEAR(pathLength(start), inst.travelFromStart(i, k) * inst.agent(i).speedMps, 1e-5);
      for (int j = 0; j < inst.numTasks(); ++j) {
        if (j == k) continue;
        const auto path = travelPath(inst, i, j, k);
        expectCollisionFree(inst, path, r);
        EXPECT_NEAR(pathLength(path), inst.travelDistanceBetween(i, j, k), 1e-5);
      }
    }
  }
}

TEST_P(Planners, TravelSatisfiesTheTriangleInequality) {
  const auto [kind, seed] = GetParam();
  PlannerOptions options = kind == PlannerKind::Roadmap ? roadmap() : PlannerOptions{};
  const Instance inst = planInstance(bareSite(seed), options);
  for (int i = 0; i < inst.numAgents(); ++i)
    for (int j = 0; j < inst.numTasks(); ++j)
      for (int k = 0; k < inst.numTasks(); ++k) {
        EXPECT_LE(inst.travelFromStart(i, k),
                  inst.travelFromStart(i, j) + inst.travelBetween(i, j, k) + 1e-5);
        for (int m = 0; m < inst.numTasks(); ++m)
          ASSERT_LE(inst.travelBetween(i, j, k),
                    inst.travelBetween(i, j, m) + inst.travelBetween(i, m, k) + 1e-5);
      }
}

INSTANTIATE_TEST_SUITE_P(Seeds, Planners,
                         ::testing::Combine(::testing::Values(PlannerKind::Visibility,
                                                              PlannerKind::Roadmap),
                                            ::testing::Values(1, 2, 3)));

TEST(Planner, RoadmapIsNeverShorterThanExactAndCloseOnMedian) {
  std::vector<double> ratios;
  for (int seed = 1; seed <= 4; ++seed) {
    const Instance site = bareSite(seed);
    const Instance exact = planInstance(site, PlannerOptions{});
    const Instance sampled = planInstance(site, roadmap());
    for (int i = 0; i < site.numAgents(); ++i)
      for (int j = 0; j < site.numTasks(); ++j)
        for (int k = j + 1; k < site.numTasks(); ++k) {
          const double e = exact.travelDistanceBetween(i, j, k),
                       s = sampled.travelDistanceBetween(i, j, k);
          ASSERT_GE(s, e - 1e-6) << "roadmap shorter than the exact shortest path";
          ratios.push_back(s / e);
        }
  }
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  EXPECT_LT(ratios[ratios.size() / 2], 1.02);
}

// The reference: Dijkstra from every query point over the whole visibility graph (queries and
// corners, every pair that sees each other), the planner's method before it searched the
// corners alone.
AllPairsPaths wholeVisibilityGraph(const FreeSpace& space, const std::vector<Point>& queries) {
  detail::GeometricGraph graph;
  graph.points = queries;
  graph.numQueries = static_cast<int>(queries.size());
  const std::vector<Point> corners = space.bendCandidates();
  graph.points.insert(graph.points.end(), corners.begin(), corners.end());
  const int n = static_cast<int>(graph.points.size());
  for (int u = 0; u < n; ++u)
    for (int v = u + 1; v < n; ++v)
      if (space.segmentFree(graph.points[u], graph.points[v])) graph.edges.emplace_back(u, v);
  return detail::queryShortestPaths(graph);
}

TEST(Planner, TheCornerSearchAgreesWithTheWholeVisibilityGraph) {
  // Sites with many obstacles (long detours, pairs with no path for the wide footprint, query
  // points in no free space), every footprint, every pair of query points.
  int detours = 0, unreachable = 0;
  for (int seed = 1; seed <= headstart::test::seeds(6, 2); ++seed) {
    GeneratorParams params = headstart::test::paramsOfSize(5, 30);
    params.numObstacles = 6 + 2 * seed;
    InstanceData d = generateInstance(params, seed).data();
    d.travel.reset();
    const Instance site(d);
    for (double radius : {0.3, 0.8, 2.5}) {
      const FreeSpace space(site, radius, 16);
      std::vector<Point> queries;
      for (int k = 0; k < site.numTasks(); ++k) queries.push_back(site.task(k).location);
      for (int i = 0; i < site.numAgents(); ++i) queries.push_back(site.agent(i).start);
      PlannerOptions keep;
      keep.storePaths = PlannerOptions::StorePaths::Always;
      const AllPairsPaths got = planAllPairs(space, queries, keep);
      const AllPairsPaths want = wholeVisibilityGraph(space, queries);
      ASSERT_EQ(got.size, want.size);
      for (int s = 0; s < want.size; ++s)
        for (int t = 0; t < want.size; ++t) {
          const double w = want.length(s, t), g = got.length(s, t);
          if (w == kUnreachable) {
            ++unreachable;
            ASSERT_EQ(g, kUnreachable)
                << "seed " << seed << " radius " << radius << " " << s << " -> " << t;
            continue;
          }
          ASSERT_NEAR(g, w, 1e-9 * (1.0 + w))
              << "seed " << seed << " radius " << radius << " " << s << " -> " << t;
          const auto path = got.path(queries, s, t);
          EXPECT_NEAR(pathLength(path), g, 1e-9 * (1.0 + w));
          if (path.size() > 2) ++detours;
        }
    }
  }
  // The sites exercise what they are for.
  EXPECT_GT(detours, 100);
  EXPECT_GT(unreachable, 0);
}

TEST(Planner, RoadmapIsAPureFunctionOfItsSeed) {
  const Instance site = bareSite(5);
  const Instance a = planInstance(site, roadmap());
  const Instance b = planInstance(site, roadmap());
  EXPECT_EQ(a.travel().taskDistanceMeters, b.travel().taskDistanceMeters);
  EXPECT_EQ(a.travel().startDistanceMeters, b.travel().startDistanceMeters);
}

TEST(Planner, ExactPlannerFindsTheDetourAroundAnObstacle) {
  // From (2, 10) to (18, 10) around the square [8, 12]^2 grown by 0.5: the straight line is
  // blocked; the detour passes the grown corners.
  auto d = headstart::test::smallSite();
  d.tasks[0].location = {2, 10};
  d.tasks[1].location = {18, 10};
  const Instance inst = headstart::test::plannedSmall(d);
  const double got = inst.travelDistanceBetween(0, 0, 1);
  // Lower bound: at x = 10 the centre must clear the grown square (y >= 12 + r, or below).
  // Upper bound: the corners of the square grown by R = r / cos(pi/16) lie outside the
  // polygonal growth, so the path through them is free.
  const double r = 0.5, R = 0.5 / std::cos(M_PI / 16);
  auto around = [](double off) { return 2 * std::hypot(6.0 - off, 2.0 + off) + 4.0 + 2 * off; };
  EXPECT_GE(got, 2 * std::hypot(8.0, 2.0 + r) - 1e-6);
  EXPECT_LE(got, around(R) + 1e-6);
}

TEST(Planner, UnreachablePairsAreReportedNotHidden) {
  // A wall across the site with a gap that fits the small agent (radius 0.5) but not the big
  // one (radius 1): the big agent cannot reach the tasks behind it.
  InstanceData d = headstart::test::smallSite();
  d.obstacles = {{"W0", ObstacleKind::Other, {{0, 14}, {9.2, 14}, {9.2, 15}, {0, 15}}},
                 {"W1", ObstacleKind::Other, {{10.8, 14}, {20, 14}, {20, 15}, {10.8, 15}}}};
  d.tasks[1].durationSeconds = {4, 4};
  std::vector<Unreachable> unreachable;
  const Instance inst = planInstance(Instance(d), PlannerOptions{}, &unreachable);
  ASSERT_EQ(unreachable.size(), 2u);  // a1 cannot reach t0 (2, 18) nor t1 (18, 18)
  for (const auto& u : unreachable) {
    EXPECT_EQ(u.agent, 1);
    EXPECT_FALSE(inst.canDo(u.agent, u.task));
    EXPECT_EQ(inst.travelFromStart(u.agent, u.task), kUnreachable);
  }
  EXPECT_TRUE(inst.canDo(0, 0));
  EXPECT_LT(inst.travelFromStart(0, 0), kUnreachable);
}

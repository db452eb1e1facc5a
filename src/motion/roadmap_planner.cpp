// Sampling-based planner of the rapidly-exploring random graph family: OMPL's PRM* builds one
// multi-query roadmap (seeded sampler, linear nearest neighbours, so the roadmap is a pure
// function of the seed), the query points join it as milestones, Dijkstra answers all pairs,
// and each path is shortcut against the exact free space.
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/util/Console.h>

#include <functional>

#include "graph_search.hpp"
#include "headstart/core/random.hpp"
#include "headstart/motion/free_space.hpp"

namespace headstart::detail {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

Point toPoint(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1]};
}

class ExactMotionValidator : public ob::MotionValidator {
 public:
  ExactMotionValidator(ob::SpaceInformation* si, const FreeSpace& space)
      : ob::MotionValidator(si), space_(space) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return space_.segmentFree(toPoint(s1), toPoint(s2));
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& lastValid) const override {
    // Only the yes/no answer is used by PRM*; report the start as the last valid state.
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (lastValid.first) si_->copyState(lastValid.first, s1);
      lastValid.second = 0.0;
    }
    return ok;
  }

 private:
  const FreeSpace& space_;
};

class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed, Box bounds)
      : ob::StateSampler(space), rng_(seed), bounds_(bounds) {}
  void sampleUniform(ob::State* state) override {
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    v->values[0] = rng_.uniform(bounds_.minX, bounds_.maxX);
    v->values[1] = rng_.uniform(bounds_.minY, bounds_.maxY);
  }
  void sampleUniformNear(ob::State* state, const ob::State*, double) override {
    sampleUniform(state);
  }
  void sampleGaussian(ob::State* state, const ob::State*, double) override { sampleUniform(state); }

 private:
  Rng rng_;
  Box bounds_;
};

// PRM* with its milestone insertion opened up, so the query points join the roadmap.
class MultiQueryPrmStar : public og::PRMstar {
 public:
  using og::PRMstar::PRMstar;
  Vertex addQueryPoint(ob::State* state) { return addMilestone(state); }
  // Linear nearest-neighbour search has no randomness (GNAT's pivots come from a global
  // RNG), so the roadmap depends on the seed alone.
  void useLinearNeighbours() {
    nn_ = std::make_shared<ompl::NearestNeighborsLinear<Vertex>>();
    nn_->setDistanceFunction(
        [this](const Vertex a, const Vertex b) { return distanceFunction(a, b); });
  }
};

// Greedy shortcut: from each corner jump to the farthest later corner in plain sight.
std::vector<Point> shortcut(const FreeSpace& space, const std::vector<Point>& path) {
  if (path.size() <= 2) return path;
  std::vector<Point> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !space.segmentFree(path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

// Metric closure (Floyd-Warshall over the query points): a roadmap path may be longer than
// going through another query point; then the concatenation, which is just as collision-free,
// replaces it. Afterwards the distances satisfy the triangle inequality exactly.
void enforceTriangleInequality(AllPairsPaths& out, const std::vector<Point>& queries) {
  const int q = out.size;
  std::vector<int> mid(static_cast<std::size_t>(q) * q, -1);
  auto& d = out.lengthMeters;
  for (int m = 0; m < q; ++m)
    for (int s = 0; s < q; ++s) {
      if (d[s * q + m] == kUnreachable || s == m) continue;
      for (int t = 0; t < q; ++t)
        if (t != s && t != m && d[s * q + m] + d[m * q + t] < d[s * q + t] - 1e-9) {
          d[s * q + t] = d[s * q + m] + d[m * q + t];
          mid[s * q + t] = m;
        }
    }
  const std::vector<std::vector<Point>> original = out.via;
  // Corners of the final path s -> t, endpoints excluded.
  std::function<void(int, int, std::vector<Point>&)> corners = [&](int s, int t,
                                                                   std::vector<Point>& acc) {
    const int m = mid[s * q + t];
    if (m < 0) {
      const auto& v = original[s * q + t];
      acc.insert(acc.end(), v.begin(), v.end());
      return;
    }
    corners(s, m, acc);
    acc.push_back(queries[m]);
    corners(m, t, acc);
  };
  for (int s = 0; s < q; ++s)
    for (int t = 0; t < q; ++t)
      if (mid[s * q + t] >= 0) {
        std::vector<Point> acc;
        corners(s, t, acc);
        out.via[s * q + t] = std::move(acc);
      }
}

}  // namespace

AllPairsPaths planRoadmap(const FreeSpace& space, const std::vector<Point>& queries,
                          std::uint64_t seed, int milestones) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const Box b = space.bounds();
  auto stateSpace = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, b.minX);
  bounds.setHigh(0, std::max(b.maxX, b.minX + 1e-9));
  bounds.setLow(1, b.minY);
  bounds.setHigh(1, std::max(b.maxY, b.minY + 1e-9));
  stateSpace->setBounds(bounds);
  stateSpace->setStateSamplerAllocator(
      [seed, b](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed, b); });
  auto si = std::make_shared<ob::SpaceInformation>(stateSpace);
  si->setStateValidityChecker([&space](const ob::State* s) { return space.pointFree(toPoint(s)); });
  si->setMotionValidator(std::make_shared<ExactMotionValidator>(si.get(), space));
  si->setup();

  MultiQueryPrmStar prm(si);
  // PRM completes its setup (the path-length objective) only once it has a problem definition.
  prm.setProblemDefinition(std::make_shared<ob::ProblemDefinition>(si));
  prm.useLinearNeighbours();
  prm.setup();

  // Grow the roadmap, then connect the query points to it as milestones.
  std::vector<char> free(queries.size());
  std::vector<MultiQueryPrmStar::Vertex> queryVertex;
  for (std::size_t i = 0; i < queries.size(); ++i) free[i] = space.pointFree(queries[i]);
  const auto& g = prm.getRoadmap();
  const std::size_t target = static_cast<std::size_t>(milestones);
  prm.growRoadmap(
      ob::PlannerTerminationCondition([&prm, target] { return prm.milestoneCount() >= target; }));
  for (std::size_t i = 0; i < queries.size(); ++i) {
    if (!free[i]) {
      queryVertex.push_back(static_cast<MultiQueryPrmStar::Vertex>(-1));
      continue;
    }
    ob::State* s = si->allocState();
    auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    v->values[0] = queries[i].x;
    v->values[1] = queries[i].y;
    queryVertex.push_back(prm.addQueryPoint(s));
  }

  // Copy the roadmap into a geometric graph whose first vertices are the queries.
  const std::size_t nv = boost::num_vertices(g);
  const int q = static_cast<int>(queries.size());
  std::vector<int> index(nv, -1);
  GeometricGraph graph;
  graph.numQueries = q;
  graph.points = queries;
  for (int i = 0; i < q; ++i)
    if (free[i]) index[queryVertex[i]] = i;
  auto stateMap = boost::get(og::PRM::vertex_state_t(), g);
  for (std::size_t v = 0; v < nv; ++v) {
    if (index[v] >= 0) continue;
    index[v] = static_cast<int>(graph.points.size());
    graph.points.push_back(toPoint(stateMap[v]));
  }
  for (auto [e, end] = boost::edges(g); e != end; ++e)
    graph.edges.emplace_back(index[boost::source(*e, g)], index[boost::target(*e, g)]);

  AllPairsPaths out = queryShortestPaths(graph);
  // Shortcut both directions and keep the shorter, so the travel data stays symmetric.
  for (int s = 0; s < q; ++s)
    for (int t = s + 1; t < q; ++t) {
      if (out.length(s, t) == kUnreachable) continue;
      std::vector<Point> forward = shortcut(space, out.path(queries, s, t));
      std::vector<Point> backward = shortcut(space, out.path(queries, t, s));
      std::reverse(backward.begin(), backward.end());
      const std::vector<Point>& best =
          pathLength(backward) < pathLength(forward) ? backward : forward;
      out.lengthMeters[s * q + t] = out.lengthMeters[t * q + s] = pathLength(best);
      out.via[s * q + t].assign(best.begin() + 1, best.end() - 1);
      out.via[t * q + s].assign(best.rbegin() + 1, best.rend() - 1);
    }
  enforceTriangleInequality(out, queries);
  return out;
}

}  // namespace headstart::detail

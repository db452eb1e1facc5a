// Shared by both planners: all-pairs shortest paths among the query vertices of a geometric
// graph, with Boost.Graph's Dijkstra.
#pragma once

#include <vector>

#include "headstart/motion/planner.hpp"

namespace headstart::detail {

struct GeometricGraph {
  std::vector<Point> points;  ///< the first `numQueries` are the query points
  int numQueries = 0;
  std::vector<std::pair<int, int>> edges;  ///< weight = euclidean length
};

/// Dijkstra from every query vertex; `via` holds the corners between the endpoints.
AllPairsPaths queryShortestPaths(const GeometricGraph& graph);

}  // namespace headstart::detail

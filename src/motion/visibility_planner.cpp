// Exact planner: shortest paths in the plane among the grown obstacles bend only at their
// convex corners, so Dijkstra on the visibility graph of those corners is optimal.
#include "graph_search.hpp"
#include "headstart/motion/free_space.hpp"

namespace headstart::detail {

AllPairsPaths planVisibility(const FreeSpace& space, const std::vector<Point>& queries) {
  GeometricGraph graph;
  graph.points = queries;
  graph.numQueries = static_cast<int>(queries.size());
  std::vector<char> free(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) free[i] = space.pointFree(queries[i]);
  const std::vector<Point> corners = space.bendCandidates();
  graph.points.insert(graph.points.end(), corners.begin(), corners.end());
  free.resize(graph.points.size(), 1);
  const int n = static_cast<int>(graph.points.size());
  for (int u = 0; u < n; ++u) {
    if (!free[u]) continue;
    for (int v = u + 1; v < n; ++v)
      if (free[v] && space.segmentFree(graph.points[u], graph.points[v]))
        graph.edges.emplace_back(u, v);
  }
  return queryShortestPaths(graph);
}

}  // namespace headstart::detail

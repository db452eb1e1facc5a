// Exact planner: shortest paths in the plane among the grown obstacles bend only at their
// convex corners. Two query points that see each other are joined by the straight segment;
// any other shortest path leaves its source for a corner it sees, runs corner to corner, and
// reaches its target from a corner the target sees. So the search runs on the corners alone
// (Dijkstra from each of V corners over at most V^2 / 2 edges), and every query pair is then
// a minimum over the corners that the endpoints see: O(n^2 x seen) for n query points instead
// of n Dijkstras over the n^2 / 2 edges of the whole visibility graph (minutes at 2,500 points).
#include <algorithm>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>

#include "graph_search.hpp"
#include "headstart/motion/free_space.hpp"

namespace headstart::detail {

namespace {

// All pairs among the corners: distance and the predecessor on a shortest path from each root.
struct CornerPaths {
  int size = 0;
  std::vector<double> dist;  ///< row-major size x size
  std::vector<int> pred;     ///< pred[root * size + x]: the corner before x from root

  // Corners strictly between `from` and `to` on the stored path, in order, appended to `out`.
  void appendBetween(int from, int to, std::vector<int>& out) const {
    const std::size_t at = out.size();
    for (int x = pred[from * size + to]; x != from; x = pred[from * size + x]) out.push_back(x);
    std::reverse(out.begin() + static_cast<std::ptrdiff_t>(at), out.end());
  }
};

CornerPaths cornerPaths(const FreeSpace& space, const std::vector<Point>& corners) {
  using G = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                  boost::property<boost::edge_weight_t, double>>;
  const int V = static_cast<int>(corners.size());
  G g(V);
  for (int u = 0; u < V; ++u)
    for (int v = u + 1; v < V; ++v)
      if (space.segmentFree(corners[u], corners[v]))
        boost::add_edge(u, v, distance(corners[u], corners[v]), g);
  CornerPaths out;
  out.size = V;
  out.dist.assign(static_cast<std::size_t>(V) * V, kUnreachable);
  out.pred.assign(static_cast<std::size_t>(V) * V, -1);
  std::vector<G::vertex_descriptor> pred(V);
  for (int s = 0; s < V; ++s) {
    boost::dijkstra_shortest_paths(g, static_cast<G::vertex_descriptor>(s),
                                   boost::predecessor_map(pred.data())
                                       .distance_map(&out.dist[static_cast<std::size_t>(s) * V])
                                       .distance_inf(kUnreachable));
    for (int x = 0; x < V; ++x) out.pred[s * V + x] = static_cast<int>(pred[x]);
  }
  return out;
}

}  // namespace

AllPairsPaths planVisibility(const FreeSpace& space, const std::vector<Point>& queries,
                             bool keepVia) {
  const int n = static_cast<int>(queries.size());
  const std::vector<Point> corners = space.bendCandidates();
  const int V = static_cast<int>(corners.size());
  const CornerPaths cc = cornerPaths(space, corners);

  std::vector<char> free(n);
  for (int i = 0; i < n; ++i) free[i] = space.pointFree(queries[i]);
  // Which query pairs see each other (symmetric), and the corners each query point sees.
  std::vector<char> sees(static_cast<std::size_t>(n) * n, 0);
  for (int u = 0; u < n; ++u) {
    if (!free[u]) continue;
    for (int v = u + 1; v < n; ++v)
      if (free[v] && space.segmentFree(queries[u], queries[v]))
        sees[u * n + v] = sees[v * n + u] = 1;
  }
  std::vector<std::vector<int>> seen(n);
  for (int u = 0; u < n; ++u)
    if (free[u])
      for (int c = 0; c < V; ++c)
        if (space.segmentFree(queries[u], corners[c])) seen[u].push_back(c);

  AllPairsPaths out;
  out.size = n;
  out.lengthMeters.assign(static_cast<std::size_t>(n) * n, kUnreachable);
  if (keepVia) out.via.assign(static_cast<std::size_t>(n) * n, {});
  std::vector<double> toCorner(V);  // from the source to each corner, through a corner it sees
  std::vector<int> firstCorner(V);  // the corner it leaves for on that path
  std::vector<int> chain;
  for (int s = 0; s < n; ++s) {
    out.lengthMeters[static_cast<std::size_t>(s) * n + s] = 0.0;
    if (!free[s]) continue;
    std::fill(toCorner.begin(), toCorner.end(), kUnreachable);
    for (int u : seen[s]) {
      const double leg = distance(queries[s], corners[u]);
      for (int c = 0; c < V; ++c) {
        const double d = cc.dist[u * V + c];
        if (d != kUnreachable && leg + d < toCorner[c]) {
          toCorner[c] = leg + d;
          firstCorner[c] = u;
        }
      }
    }
    for (int t = 0; t < n; ++t) {
      if (t == s || !free[t]) continue;
      const std::size_t st = static_cast<std::size_t>(s) * n + t;
      if (sees[st]) {
        out.lengthMeters[st] = distance(queries[s], queries[t]);
        continue;
      }
      double best = kUnreachable;
      int last = -1;
      for (int v : seen[t]) {
        if (toCorner[v] == kUnreachable) continue;
        const double d = toCorner[v] + distance(corners[v], queries[t]);
        if (d < best) {
          best = d;
          last = v;
        }
      }
      if (last < 0) continue;
      // The corners in order, and the length summed along them from the source (as a search
      // from the source adds it up).
      chain.assign(1, firstCorner[last]);
      if (firstCorner[last] != last) {
        cc.appendBetween(firstCorner[last], last, chain);
        chain.push_back(last);
      }
      double length = distance(queries[s], corners[chain.front()]);
      for (std::size_t k = 1; k < chain.size(); ++k)
        length += distance(corners[chain[k - 1]], corners[chain[k]]);
      out.lengthMeters[st] = length + distance(corners[chain.back()], queries[t]);
      if (keepVia)
        for (int c : chain) out.via[st].push_back(corners[c]);
    }
  }
  return out;
}

}  // namespace headstart::detail

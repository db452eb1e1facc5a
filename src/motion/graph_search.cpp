#include "graph_search.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>

namespace headstart::detail {

AllPairsPaths queryShortestPaths(const GeometricGraph& graph) {
  using G = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                  boost::property<boost::edge_weight_t, double>>;
  const int n = static_cast<int>(graph.points.size());
  G g(n);
  for (auto [u, v] : graph.edges)
    boost::add_edge(u, v, distance(graph.points[u], graph.points[v]), g);

  const int q = graph.numQueries;
  AllPairsPaths out;
  out.size = q;
  out.lengthMeters.assign(static_cast<std::size_t>(q) * q, kUnreachable);
  out.via.assign(static_cast<std::size_t>(q) * q, {});
  std::vector<double> dist(n);
  std::vector<G::vertex_descriptor> pred(n);
  for (int s = 0; s < q; ++s) {
    boost::dijkstra_shortest_paths(
        g, static_cast<G::vertex_descriptor>(s),
        boost::predecessor_map(pred.data()).distance_map(dist.data()).distance_inf(kUnreachable));
    for (int t = 0; t < q; ++t) {
      if (dist[t] == kUnreachable) continue;
      out.lengthMeters[s * q + t] = s == t ? 0.0 : dist[t];
      std::vector<Point>& via = out.via[s * q + t];
      for (auto v = pred[t]; static_cast<int>(v) != s && v != pred[v]; v = pred[v])
        via.push_back(graph.points[v]);
      std::reverse(via.begin(), via.end());
    }
  }
  return out;
}

}  // namespace headstart::detail

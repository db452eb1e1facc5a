#include "headstart/search/trust_region.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace headstart {

TrustRegion trustRegionFrom(const SchedulingMilp& milp, const std::vector<double>& probability,
                            int numAgents, int numTasks, int count, int delta) {
  if (static_cast<int>(probability.size()) != numAgents * numTasks)
    throw std::invalid_argument("trustRegionFrom: the prediction has the wrong size");
  const MilpModel& m = milp.model();
  auto open = [&](int i, int k) {
    const int c = milp.assignmentColumn(i, k);
    return c >= 0 && m.columns[c].upper > 0.5;
  };
  std::vector<int> best(numTasks, -1);
  std::vector<double> p(numTasks, -1.0);
  for (int k = 0; k < numTasks; ++k)
    for (int i = 0; i < numAgents; ++i)
      if (open(i, k) && probability[i * numTasks + k] > p[k])
        p[k] = probability[i * numTasks + k], best[k] = i;
  std::vector<int> order(numTasks);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p[a] > p[b]; });
  TrustRegion r;
  for (const int k : order) {
    if (static_cast<int>(r.tasks.size()) >= count) break;
    if (best[k] < 0) continue;
    r.tasks.push_back(k);
    r.agents.push_back(best[k]);
    r.certainty.push_back(p[k]);
  }
  r.delta = std::clamp(delta, 0, static_cast<int>(r.tasks.size()));
  return r;
}

MilpModel withTrustRegion(const SchedulingMilp& milp, const TrustRegion& region) {
  MilpModel m = milp.model();
  if (region.tasks.empty()) return m;
  std::vector<std::pair<int, double>> terms;
  for (std::size_t n = 0; n < region.tasks.size(); ++n)
    terms.emplace_back(milp.assignmentColumn(region.agents[n], region.tasks[n]), 1.0);
  m.addRow("trust_region", std::move(terms),
           static_cast<double>(region.tasks.size()) - region.delta, kInf);
  return m;
}

}  // namespace headstart

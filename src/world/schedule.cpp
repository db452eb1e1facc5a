#include "headstart/world/schedule.hpp"

#include <algorithm>

namespace headstart {

std::vector<std::vector<int>> agentSequences(const Schedule& schedule, int numAgents) {
  std::vector<std::vector<int>> seq(numAgents);
  for (int k = 0; k < static_cast<int>(schedule.tasks.size()); ++k) {
    const int a = schedule.tasks[k].agent;
    if (a >= 0 && a < numAgents) seq[a].push_back(k);
  }
  for (auto& s : seq)
    std::stable_sort(s.begin(), s.end(), [&](int x, int y) {
      return schedule.tasks[x].start < schedule.tasks[y].start;
    });
  return seq;
}

double makespan(const Schedule& schedule) {
  double m = 0.0;
  for (const auto& t : schedule.tasks) m = std::max(m, t.finish);
  return m;
}

double totalFinish(const Schedule& schedule) {
  double sum = 0.0;
  for (const auto& t : schedule.tasks) sum += t.finish;
  return sum;
}

}  // namespace headstart

// Exhaustive search for tiny instances: every assignment and every per-agent order, each
// timed by the timing engine (earliest starts are optimal for a fixed order), checked by the
// validator. An independent reference for the MILP.
#pragma once

#include <algorithm>
#include <limits>

#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart::test {

inline double bruteForceMakespan(const Instance& inst) {
  const int A = inst.numAgents(), T = inst.numTasks();
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> assign(T, 0);
  std::function<void(int, std::vector<std::vector<int>>&)> orders;
  // Enumerate permutations of each agent's task set, agent by agent.
  orders = [&](int agent, std::vector<std::vector<int>>& seqs) {
    if (agent == A) {
      const TimingResult r = timeSequences(inst, seqs, OrderHandling::Respect);
      if (r.complete && validateSchedule(inst, r.schedule).feasible)
        best = std::min(best, makespan(r.schedule));
      return;
    }
    std::sort(seqs[agent].begin(), seqs[agent].end());
    do {
      orders(agent + 1, seqs);
    } while (std::next_permutation(seqs[agent].begin(), seqs[agent].end()));
  };
  while (true) {
    bool able = true;
    for (int k = 0; k < T && able; ++k) able = inst.canDo(assign[k], k);
    if (able) {
      std::vector<std::vector<int>> seqs(A);
      for (int k = 0; k < T; ++k) seqs[assign[k]].push_back(k);
      orders(0, seqs);
    }
    int k = 0;
    while (k < T && ++assign[k] == A) assign[k++] = 0;
    if (k == T) break;
  }
  return best;
}

}  // namespace headstart::test

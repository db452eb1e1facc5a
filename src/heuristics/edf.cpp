#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "headstart/heuristics/policy.hpp"

#include "headstart/core/error.hpp"
#include "headstart/core/random.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

bool earlierDeadline(const Instance& inst, int a, int b) {
  const double da = inst.task(a).deadlineSeconds, db = inst.task(b).deadlineSeconds;
  return da != db ? da < db : a < b;
}

}  // namespace

int fastestFinisher(const TimingEngine& engine, const Instance& instance, int task) {
  int best = -1;
  double bestFinish = kUnreachable;
  for (int i = 0; i < instance.numAgents(); ++i)
    if (engine.canAppend(i, task)) {
      const double f = engine.earliestFinish(i, task);
      if (f < bestFinish) bestFinish = f, best = i;
    }
  return best;
}

Schedule EdfPolicy::schedule(const Instance& instance) const {
  std::vector<int> order(instance.numTasks());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return earlierDeadline(instance, a, b); });
  TimingEngine engine(instance, OrderHandling::Ignore);
  for (int k : order)
    if (const int agent = fastestFinisher(engine, instance, k); agent >= 0) engine.append(agent, k);
  return engine.schedule();
}

Schedule ConstraintAwareEdfPolicy::schedule(const Instance& instance) const {
  TimingEngine engine(instance, OrderHandling::Respect);
  const int T = instance.numTasks();
  // Tasks no agent can reach from where it stands are skipped (left unscheduled, as are
  // their successors); the validator names them.
  std::vector<char> stuck(T, 0);
  while (true) {
    int next = -1, agent = -1;
    for (int k = 0; k < T; ++k)
      if (!engine.scheduled(k) && !stuck[k] && engine.ready(k) &&
          (next < 0 || earlierDeadline(instance, k, next)))
        next = k;
    if (next < 0) break;
    agent = fastestFinisher(engine, instance, next);
    if (agent < 0) {
      stuck[next] = 1;
      continue;
    }
    engine.append(agent, next);
  }
  return engine.schedule();
}

namespace {
// Draws an index with weight exp(-(key - smallest key) / scale) (inverse CDF, headstart's own
// generator, so that it repeats everywhere).
int drawSoftmin(const std::vector<double>& keys, double scale, Rng& rng) {
  const double lo = *std::min_element(keys.begin(), keys.end());
  std::vector<double> w(keys.size());
  double sum = 0.0;
  for (std::size_t n = 0; n < keys.size(); ++n) sum += w[n] = std::exp(-(keys[n] - lo) / scale);
  double u = rng.uniform() * sum;
  for (std::size_t n = 0; n < w.size(); ++n) {
    if (u < w[n]) return static_cast<int>(n);
    u -= w[n];
  }
  return static_cast<int>(w.size()) - 1;
}
}  // namespace

Schedule ConstraintAwareEdfPolicy::sample(const Instance& instance, std::uint64_t seed,
                                          double temperature) const {
  if (!(temperature > 0.0) || !std::isfinite(temperature))
    throw InputError("cedf: temperature " + std::to_string(temperature) +
                     " is not a positive number");
  Rng rng(seed);
  TimingEngine engine(instance, OrderHandling::Respect);
  const int T = instance.numTasks();
  double meanDuration = 0.0;
  for (int k = 0; k < T; ++k) meanDuration += instance.fastestDuration(k) / T;
  const double scale = temperature * std::max(meanDuration, 1e-9);
  std::vector<char> stuck(T, 0);
  std::vector<int> ready, agents;
  std::vector<double> keys;
  while (true) {
    ready.clear();
    keys.clear();
    for (int k = 0; k < T; ++k)
      if (!engine.scheduled(k) && !stuck[k] && engine.ready(k)) {
        ready.push_back(k);
        keys.push_back(instance.task(k).deadlineSeconds);
      }
    if (ready.empty()) break;
    const int next = ready[drawSoftmin(keys, scale, rng)];
    agents.clear();
    keys.clear();
    for (int i = 0; i < instance.numAgents(); ++i)
      if (engine.canAppend(i, next)) {
        agents.push_back(i);
        keys.push_back(engine.earliestFinish(i, next));
      }
    if (agents.empty()) {
      stuck[next] = 1;
      continue;
    }
    engine.append(agents[drawSoftmin(keys, scale, rng)], next);
  }
  return engine.schedule();
}

BestRollout bestOf(const Instance& instance, std::vector<Schedule> schedules) {
  if (schedules.empty()) throw std::invalid_argument("bestOf: no schedules");
  BestRollout best;
  best.rollouts = static_cast<int>(schedules.size());
  double bestViolation = std::numeric_limits<double>::infinity(), bestMakespan = bestViolation;
  for (std::size_t s = 0; s < schedules.size(); ++s) {
    const ValidationReport v = validateSchedule(instance, schedules[s]);
    const double violation = violationShare(instance, v);
    best.feasible += v.feasible;
    if (violation < bestViolation || (violation == bestViolation && v.makespan < bestMakespan)) {
      bestViolation = violation;
      bestMakespan = v.makespan;
      best.chosen = static_cast<int>(s);
      best.violation = violation;
    }
  }
  best.schedule = std::move(schedules[best.chosen]);
  return best;
}

}  // namespace headstart

#include "headstart/learn/features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "headstart/core/error.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/world/instance.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

namespace {

float f(double v) {
  return static_cast<float>(v);
}

// The time scale: the latest deadline (positive for every valid instance).
double timeScale(const Instance& inst) {
  return std::max(inst.latestDeadline(), 1e-9);
}

void addEdge(EdgeSet& e, int src, int dst, std::initializer_list<float> feats) {
  e.src.push_back(src);
  e.dst.push_back(dst);
  e.features.insert(e.features.end(), feats);
}

}  // namespace

InstanceGraph instanceGraph(const Instance& inst) {
  InstanceGraph g;
  const int A = inst.numAgents(), T = inst.numTasks();
  g.numAgents = A;
  g.numTasks = T;
  const double tau = timeScale(inst);
  const double W = inst.data().siteWidthMeters, H = inst.data().siteHeightMeters;
  double meanSpeed = 0.0;
  for (int i = 0; i < A; ++i) meanSpeed += inst.agent(i).speedMps / A;

  for (int i = 0; i < A; ++i) {
    int able = 0;
    double durSum = 0.0;
    for (int k = 0; k < T; ++k)
      if (inst.canDo(i, k)) ++able, durSum += inst.duration(i, k);
    const Agent& a = inst.agent(i);
    g.agentFeatures.insert(
        g.agentFeatures.end(),
        {f(a.speedMps / meanSpeed), f(a.radiusMeters), f(a.start.x / W), f(a.start.y / H),
         f(static_cast<double>(able) / T), f(able ? durSum / able / tau : 0.0)});
  }

  // Depth in the order graph (longest chain of predecessors), from the topological order.
  std::vector<int> depth(T, 0);
  for (int k : inst.topologicalOrder())
    for (int c : inst.outgoingOrder(k)) {
      const int after = inst.order()[c].after;
      depth[after] = std::max(depth[after], depth[k] + 1);
    }
  const int maxDepth = std::max(1, *std::max_element(depth.begin(), depth.end()));
  for (int k = 0; k < T; ++k) {
    const Task& t = inst.task(k);
    int able = 0;
    double durSum = 0.0;
    for (int i = 0; i < A; ++i)
      if (inst.canDo(i, k)) ++able, durSum += inst.duration(i, k);
    g.taskFeatures.insert(
        g.taskFeatures.end(),
        {f(t.releaseSeconds / tau), f(t.deadlineSeconds / tau),
         f((t.deadlineSeconds - t.releaseSeconds) / tau), f(inst.fastestDuration(k) / tau),
         f(able ? durSum / able / tau : 0.0), f(static_cast<double>(able) / A), f(t.location.x / W),
         f(t.location.y / H), f(static_cast<double>(inst.incomingOrder(k).size()) / 3.0),
         f(static_cast<double>(inst.outgoingOrder(k).size()) / 3.0),
         f(static_cast<double>(depth[k]) / maxDepth)});
  }

  for (int i = 0; i < A; ++i)
    for (int k = 0; k < T; ++k) {
      if (!inst.canDo(i, k)) continue;
      const float d = f(inst.duration(i, k) / tau);
      const float tr = f(inst.travelFromStart(i, k) / tau);
      const float rel = f(inst.duration(i, k) / inst.fastestDuration(k) - 1.0);
      addEdge(g.agentToTask, i, k, {d, tr, rel});
      addEdge(g.taskToAgent, k, i, {d, tr, rel});
    }
  for (const OrderConstraint& oc : inst.order()) {
    addEdge(g.orderForward, oc.before, oc.after, {f(oc.waitSeconds / tau)});
    addEdge(g.orderBackward, oc.after, oc.before, {f(oc.waitSeconds / tau)});
  }

  // Near travel: mean over agents of the travel time, to the kNearNeighbours nearest tasks.
  // Agents of one footprint share the distance, so the sum over them is the distance times
  // the sum of their inverse speeds (T^2 x footprints, not T^2 x agents: 2e9 lookups at
  // 500 x 2000).
  const TravelData& travel = inst.travel();
  const std::size_t F = travel.taskDistanceMeters.size();
  std::vector<double> inverseSpeeds(F, 0.0);
  std::vector<int> agentsOf(F, 0);
  for (int i = 0; i < A; ++i) {
    const auto fp = static_cast<std::size_t>(travel.agentFootprint[i]);
    inverseSpeeds[fp] += 1.0 / inst.agent(i).speedMps;
    ++agentsOf[fp];
  }
  std::vector<std::pair<double, int>> near;
  for (int k = 0; k < T; ++k) {
    near.clear();
    for (int j = 0; j < T; ++j) {
      if (j == k) continue;
      double sum = 0.0;
      int n = 0;
      for (std::size_t fp = 0; fp < F; ++fp) {
        const double d = travel.taskDistanceMeters[fp][static_cast<std::size_t>(j) * T + k];
        if (agentsOf[fp] > 0 && std::isfinite(d)) sum += d * inverseSpeeds[fp], n += agentsOf[fp];
      }
      if (n) near.emplace_back(sum / n, j);
    }
    const std::size_t keep = std::min<std::size_t>(kNearNeighbours, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(keep), near.end());
    for (std::size_t n = 0; n < keep; ++n)
      addEdge(g.nearTravel, near[n].second, k, {f(near[n].first / tau)});
  }
  return g;
}

void decisionStep(const Instance& inst, const TimingEngine& engine, DecisionStep& step) {
  step.agent.clear();
  step.task.clear();
  step.features.clear();
  const int A = inst.numAgents(), T = inst.numTasks();
  const double tau = timeScale(inst);
  constexpr double inf = std::numeric_limits<double>::infinity();

  std::vector<int> ready;
  for (int k = 0; k < T; ++k)
    if (!engine.scheduled(k) && engine.ready(k)) ready.push_back(k);
  if (ready.empty()) return;
  std::vector<int> byDeadline = ready;
  std::sort(byDeadline.begin(), byDeadline.end(), [&](int a, int b) {
    const double da = inst.task(a).deadlineSeconds, db = inst.task(b).deadlineSeconds;
    return da != db ? da < db : a < b;
  });
  std::vector<int> deadlineRank(T, 0);
  for (std::size_t r = 0; r < byDeadline.size(); ++r)
    deadlineRank[byDeadline[r]] = static_cast<int>(r);
  const double minDeadline = inst.task(byDeadline.front()).deadlineSeconds;

  struct Cand {
    int agent, task;
    double est, eft;
  };
  std::vector<Cand> cands;
  std::vector<double> minEftTask(T, inf), minEftAgent(A, inf);
  std::vector<int> ableNow(T, 0);
  double minEst = inf;
  for (int k : ready)
    for (int i = 0; i < A; ++i) {
      if (!engine.canAppend(i, k)) continue;
      const double est = engine.earliestStart(i, k);
      const double eft = est + inst.duration(i, k);
      cands.push_back({i, k, est, eft});
      minEftTask[k] = std::min(minEftTask[k], eft);
      minEftAgent[i] = std::min(minEftAgent[i], eft);
      minEst = std::min(minEst, est);
      ++ableNow[k];
    }
  const double progress = static_cast<double>(engine.numScheduled()) / T;
  for (const Cand& c : cands) {
    const Task& t = inst.task(c.task);
    const int prev = engine.lastTask(c.agent);
    const double travel = prev < 0 ? inst.travelFromStart(c.agent, c.task)
                                   : inst.travelBetween(c.agent, prev, c.task);
    const double freeAt = engine.agentFreeAt(c.agent);
    const double dur = inst.duration(c.agent, c.task);
    int succ = 0;
    for (int o : inst.outgoingOrder(c.task))
      if (!engine.scheduled(inst.order()[o].after)) ++succ;
    step.agent.push_back(c.agent);
    step.task.push_back(c.task);
    step.features.insert(
        step.features.end(),
        {f(c.est / tau), f(c.eft / tau), f((t.deadlineSeconds - c.eft) / tau),
         f((c.est - freeAt) / tau), f(travel / tau), f(dur / tau),
         f(dur / inst.fastestDuration(c.task) - 1.0), f((c.eft - minEftTask[c.task]) / tau),
         f(c.eft <= minEftTask[c.task] ? 1.0 : 0.0), f((t.deadlineSeconds - minDeadline) / tau),
         f(static_cast<double>(deadlineRank[c.task]) / static_cast<double>(ready.size())),
         f(freeAt / tau), f(progress), f(succ / 3.0), f((c.est - minEst) / tau),
         f(c.eft > t.deadlineSeconds ? 1.0 : 0.0), f((t.releaseSeconds - freeAt) / tau),
         f(static_cast<double>(ableNow[c.task]) / A), f((c.eft - minEftAgent[c.agent]) / tau)});
  }
}

std::vector<float> incumbentFeatures(const Instance& inst, const Schedule& schedule) {
  const int A = inst.numAgents(), T = inst.numTasks();
  if (static_cast<int>(schedule.tasks.size()) != T)
    throw std::invalid_argument("incumbentFeatures: the schedule has another task count");
  const double tau = timeScale(inst);
  const double ms = std::max(makespan(schedule), 1e-9);
  std::vector<float> out(static_cast<std::size_t>(T) * kIncumbentFeatures, 0.0f);
  const auto sequences = agentSequences(schedule, A);
  std::vector<double> agentEnd(A, 0.0);
  for (int i = 0; i < A; ++i)
    for (int k : sequences[i]) agentEnd[i] = std::max(agentEnd[i], schedule.tasks[k].finish);
  for (int i = 0; i < A; ++i) {
    const auto& seq = sequences[i];
    const double n = static_cast<double>(std::max<std::size_t>(1, seq.size() - 1));
    double previous = 0.0;
    for (std::size_t p = 0; p < seq.size(); ++p) {
      const int k = seq[p];
      const ScheduledTask& s = schedule.tasks[k];
      double successorSlack = 1.0;
      for (int c : inst.outgoingOrder(k)) {
        const OrderConstraint& oc = inst.order()[c];
        const ScheduledTask& a = schedule.tasks[oc.after];
        if (a.agent < 0) continue;
        successorSlack =
            std::min(successorSlack, std::max(0.0, (a.start - s.finish - oc.waitSeconds) / tau));
      }
      float* row = &out[static_cast<std::size_t>(k) * kIncumbentFeatures];
      row[0] = f(s.start / tau);
      row[1] = f(s.finish / tau);
      row[2] = f((ms - s.finish) / tau);
      row[3] = f((inst.task(k).deadlineSeconds - s.finish) / tau);
      row[4] = f(std::max(0.0, s.start - previous) / tau);
      row[5] = f(agentEnd[i] / ms);
      row[6] = f(static_cast<double>(p) / n);
      row[7] = f(successorSlack);
      row[8] = agentEnd[i] >= ms - 1e-6 ? 1.0f : 0.0f;
      previous = s.finish;
    }
  }
  return out;
}

std::vector<int> topScoredTasks(const std::vector<float>& scores, int k) {
  std::vector<int> idx(scores.size());
  std::iota(idx.begin(), idx.end(), 0);
  const std::size_t keep =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(0, k)), idx.size());
  std::partial_sort(
      idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(keep), idx.end(),
      [&](int a, int b) { return scores[a] != scores[b] ? scores[a] > scores[b] : a < b; });
  idx.resize(keep);
  return idx;
}

const std::vector<std::string>& incumbentFeatureNames() {
  static const std::vector<std::string> names = {
      "start",           "finish",   "to_makespan",     "slack_to_deadline", "idle_before",
      "agent_end_share", "position", "successor_slack", "on_makespan_agent"};
  return names;
}

const std::vector<std::string>& agentFeatureNames() {
  static const std::vector<std::string> names = {"relative_speed", "radius",     "start_x",
                                                 "start_y",        "able_share", "mean_duration"};
  return names;
}

const std::vector<std::string>& taskFeatureNames() {
  static const std::vector<std::string> names = {
      "release", "deadline", "window",         "fastest_duration", "mean_duration", "able_fraction",
      "x",       "y",        "predecessors_3", "successors_3",     "order_depth"};
  return names;
}

const std::vector<std::string>& candidateFeatureNames() {
  static const std::vector<std::string> names = {
      "earliest_start",
      "earliest_finish",
      "slack_to_deadline",
      "idle_before",
      "travel",
      "duration",
      "relative_duration",
      "finish_after_task_best",
      "is_task_best_agent",
      "deadline_after_most_urgent",
      "deadline_rank",
      "agent_free_at",
      "progress",
      "unscheduled_successors",
      "start_after_earliest_candidate",
      "misses_deadline",
      "release_after_agent_free",
      "able_now_share",
      "finish_after_agent_best",
  };
  return names;
}

Schedule dispatchSchedule(const Instance& inst, const DispatchChooser& choose) {
  TimingEngine engine(inst, OrderHandling::Respect);
  DecisionStep step;
  while (engine.numScheduled() < inst.numTasks()) {
    decisionStep(inst, engine, step);
    if (step.size() == 0) break;
    const int c = choose(step, engine.schedule());
    if (c < 0 || c >= step.size())
      throw InputError("dispatch chooser: candidate " + std::to_string(c) + " is not one of the " +
                       std::to_string(step.size()) + " candidates of step " +
                       std::to_string(engine.numScheduled()));
    engine.append(step.agent[c], step.task[c]);
  }
  return engine.schedule();
}

std::vector<std::pair<int, int>> dispatchDecisions(const Instance& inst, const Schedule& schedule) {
  const int A = inst.numAgents(), T = inst.numTasks();
  if (static_cast<int>(schedule.tasks.size()) != T)
    throw std::invalid_argument("schedule has a different number of tasks");
  for (int k = 0; k < T; ++k) {
    const int i = schedule.tasks[k].agent;
    if (i < 0 || i >= A || !inst.canDo(i, k))
      throw std::invalid_argument("task " + inst.task(k).id + " has no able agent");
  }
  const TimingResult timed =
      timeSequences(inst, agentSequences(schedule, A), OrderHandling::Respect);
  if (!timed.complete) throw std::invalid_argument("schedule cannot be timed: " + timed.problem);
  std::vector<int> order(T);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const ScheduledTask &x = timed.schedule.tasks[a], &y = timed.schedule.tasks[b];
    if (x.start != y.start) return x.start < y.start;
    if (x.agent != y.agent) return x.agent < y.agent;
    return a < b;
  });
  std::vector<std::pair<int, int>> decisions;
  decisions.reserve(T);
  for (int k : order) decisions.emplace_back(timed.schedule.tasks[k].agent, k);
  return decisions;
}

}  // namespace headstart

#include "headstart/milp/formulation.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <set>

#include "headstart/core/error.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

const char* toString(Formulation f) {
  return enumName(f);
}
std::optional<Formulation> formulationFromString(const std::string& name) {
  return enumFromName<Formulation>(name);
}
const char* toString(MilpObjective o) {
  return enumName(o);
}
std::optional<MilpObjective> objectiveFromString(const std::string& name) {
  return enumFromName<MilpObjective>(name);
}
const char* toString(WarmStartMode m) {
  return enumName(m);
}
std::optional<WarmStartMode> warmStartModeFromString(const std::string& name) {
  return enumFromName<WarmStartMode>(name);
}

namespace {

// Column and row names from the ids: letters, digits and '_' only (valid in MPS and LP
// files); when two ids clash after that, index-based names are used instead.
std::vector<std::string> safeNames(const std::vector<std::string>& ids, const char* prefix) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  bool clash = false;
  for (const auto& id : ids) {
    std::string s;
    for (char c : id) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    if (s.empty() || !seen.insert(s).second) clash = true;
    out.push_back(s);
  }
  if (clash)
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = fmt::format("{}{}", prefix, i);
  return out;
}

}  // namespace

// A leg longer than the latest deadline can never be part of a feasible schedule, whether it
// takes 2H or forever; the cap keeps every coefficient finite and of the instance's own
// magnitude (unreachable pairs are infinite).
double milpTravelCap(const Instance& inst) {
  return 2.0 * inst.latestDeadline() + 1.0;
}

namespace {

// A task whose earliest start and latest finish leave no room for it, in the user's units
// (an import's minutes or clock times; seconds otherwise).
std::string windowConflict(const Instance& inst, int k, double est, double lft) {
  const Provenance& units = inst.data().provenance;
  const auto at = [&](double v) {
    return importedTime(units) ? userMoment(units, v) : fmt::format("{:.6g} s", v);
  };
  return fmt::format(
      "task \"{}\" cannot start before {} (release, travel, predecessors) yet must finish by "
      "{} (its deadline and its successors')",
      inst.task(k).id, at(est), at(lft));
}

// Every task's earliest start and fastest duration (release, the quickest able agent's way
// in, predecessors' earliest finish plus waits, in order) and its latest finish (deadline,
// successors' latest start less the wait, back in order): the strong formulation's time
// bounds without a makespan bound.
struct TimeWindows {
  std::vector<double> est, lft, minDur;
};
// The earliest an agent can begin each task, over every sequence of tasks it could do first:
// the shortest path from its start (Dijkstra on the dense graph: a leg's travel, and each task
// passed through its duration). With metric travel it is the direct leg; with a user's matrix
// that breaks the triangle inequality (a detour shorter than the direct leg, as rounded or
// measured matrices do) it is shorter, and bounds built on the direct leg would call a
// feasible instance infeasible.
std::vector<double> earliestArrivals(const Instance& inst, int i) {
  const int T = inst.numTasks();
  std::vector<double> d(T, kInf);
  std::vector<char> done(T, 0);
  for (int k = 0; k < T; ++k)
    if (inst.canDo(i, k)) d[k] = inst.travelFromStart(i, k);
  for (int step = 0; step < T; ++step) {
    int j = -1;
    for (int k = 0; k < T; ++k)
      if (!done[k] && std::isfinite(d[k]) && (j < 0 || d[k] < d[j])) j = k;
    if (j < 0) break;
    done[j] = 1;
    const double leave = d[j] + inst.duration(i, j);
    for (int k = 0; k < T; ++k)
      if (!done[k] && inst.canDo(i, k)) d[k] = std::min(d[k], leave + inst.travelBetween(i, j, k));
  }
  return d;
}

TimeWindows propagateWindows(const Instance& inst) {
  const int A = inst.numAgents(), T = inst.numTasks();
  const double cap = milpTravelCap(inst);
  TimeWindows w{std::vector<double>(T), std::vector<double>(T), std::vector<double>(T)};
  // A user's matrix may not be metric: the way in is then the shortest path (planned travel
  // is shortest paths already).
  std::vector<std::vector<double>> via;
  if (inst.travelGiven())
    for (int i = 0; i < A; ++i) via.push_back(earliestArrivals(inst, i));
  for (int k = 0; k < T; ++k) {
    double arrive = kInf, fastest = kInf;
    for (int i = 0; i < A; ++i)
      if (inst.canDo(i, k)) {
        const double in = via.empty() ? inst.travelFromStart(i, k)
                                      : std::min(inst.travelFromStart(i, k), via[i][k]);
        arrive = std::min(arrive, std::min(in, cap));
        fastest = std::min(fastest, inst.duration(i, k));
      }
    w.minDur[k] = fastest;
    w.est[k] = std::max(inst.task(k).releaseSeconds, arrive);
    w.lft[k] = inst.task(k).deadlineSeconds;
  }
  for (int k : inst.topologicalOrder())
    for (int c : inst.incomingOrder(k)) {
      const OrderConstraint& oc = inst.order()[c];
      w.est[k] = std::max(w.est[k], w.est[oc.before] + w.minDur[oc.before] + oc.waitSeconds);
    }
  const auto& topo = inst.topologicalOrder();
  for (auto it = topo.rbegin(); it != topo.rend(); ++it)
    for (int c : inst.outgoingOrder(*it)) {
      const OrderConstraint& oc = inst.order()[c];
      w.lft[oc.before] =
          std::min(w.lft[oc.before], w.lft[oc.after] - w.minDur[oc.after] - oc.waitSeconds);
    }
  return w;
}

}  // namespace

double makespanLowerBound(const Instance& inst) {
  const TimeWindows w = propagateWindows(inst);
  double lb = 0.0, work = 0.0;
  for (int k = 0; k < inst.numTasks(); ++k) {
    lb = std::max(lb, w.est[k] + w.minDur[k]);
    work += w.minDur[k];
  }
  // The agents share the work: each works its tasks one after another from second 0, so the
  // makespan is at least the fastest durations' sum shared evenly (on wide windows this is
  // the higher of the two).
  if (inst.numAgents() > 0) lb = std::max(lb, work / inst.numAgents());
  return lb;
}

std::string boundPropagationInfeasibility(const Instance& inst) {
  const TimeWindows w = propagateWindows(inst);
  const int A = inst.numAgents(), T = inst.numTasks();
  const double cap = milpTravelCap(inst);
  for (int k = 0; k < T; ++k)
    if (w.est[k] + w.minDur[k] > w.lft[k] + 1e-9)
      return windowConflict(inst, k, w.est[k], w.lft[k]);
  for (int k = 0; k < T; ++k) {
    bool some = false;
    for (int i = 0; i < A && !some; ++i)
      some = inst.canDo(i, k) &&
             std::max(w.est[k], std::min(inst.travelFromStart(i, k), cap)) + inst.duration(i, k) <=
                 w.lft[k] + 1e-9;
    if (!some) return fmt::format("no agent can do task \"{}\" within its window", inst.task(k).id);
  }
  return {};
}

int SchedulingMilp::numAgents() const {
  return instance_.numAgents();
}

double SchedulingMilp::travelIn(int agent, int task) const {
  return std::min(instance_.travelFromStart(agent, task), milpTravelCap(instance_));
}

double SchedulingMilp::travelVia(int agent, int from, int to) const {
  return std::min(instance_.travelBetween(agent, from, to), milpTravelCap(instance_));
}

void SchedulingMilp::addRow(const std::string& family, std::string name,
                            std::vector<std::pair<int, double>> terms, double lower, double upper) {
  ++families_[family];
  model_.addRow(std::move(name), std::move(terms), lower, upper);
}

// A horizon no schedule worth having passes: every task after the latest release, one after
// another, each with its slowest able duration, its longest way in and its waits.
double onTimeHorizon(const Instance& inst) {
  const int A = inst.numAgents(), T = inst.numTasks();
  double h = 0.0;
  for (int k = 0; k < T; ++k) {
    h = std::max(h, inst.task(k).releaseSeconds);
    h = std::max(h, inst.task(k).deadlineSeconds);
  }
  // The longest finite way into each task, per footprint (agents of a footprint share the
  // distances; dividing by a speed keeps the order, so the maximum of the times is the
  // longest distance's time): T^2 x footprints, not T^2 x agents.
  const TravelData& travel = inst.travel();
  std::vector<std::vector<double>> longestIn(travel.taskDistanceMeters.size(),
                                             std::vector<double>(T, 0.0));
  for (std::size_t fp = 0; fp < travel.taskDistanceMeters.size(); ++fp)
    for (int j = 0; j < T; ++j)
      for (int k = 0; k < T; ++k) {
        const double d = travel.taskDistanceMeters[fp][static_cast<std::size_t>(j) * T + k];
        if (j != k && std::isfinite(d)) longestIn[fp][k] = std::max(longestIn[fp][k], d);
      }
  for (int k = 0; k < T; ++k) {
    double dur = 0.0, in = 0.0;
    for (int i = 0; i < A; ++i) {
      if (!inst.canDo(i, k)) continue;
      dur = std::max(dur, inst.duration(i, k));
      if (std::isfinite(inst.travelFromStart(i, k))) in = std::max(in, inst.travelFromStart(i, k));
      const auto fp = static_cast<std::size_t>(travel.agentFootprint[i]);
      in = std::max(in, longestIn[fp][k] / inst.agent(i).speedMps);
    }
    h += dur + in;
  }
  for (const OrderConstraint& oc : inst.order()) h += oc.waitSeconds;
  return std::min(std::ceil(h + 1.0), kMaxTimeSeconds);
}

namespace {

std::unique_ptr<const Instance> relaxedDeadlines(const Instance& inst, double horizon) {
  InstanceData d = inst.data();
  for (Task& t : d.tasks) t.deadlineSeconds = horizon;
  return std::make_unique<const Instance>(std::move(d));
}

}  // namespace

// What the constructor's steps share: the names of agents and tasks in the model, and the
// time windows (earliest start, latest finish, fastest duration, order ancestry).
struct SchedulingMilp::Build {
  bool strong = false, bounded = false;
  std::vector<std::string> an, tn;
  std::vector<double> est, lft, minDur;
  std::vector<std::vector<char>> ancestor;
};

SchedulingMilp::SchedulingMilp(const Instance& given, Formulation formulation,
                               MilpObjective objective, double makespanBound)
    : relaxed_(objective == MilpObjective::OnTime ? relaxedDeadlines(given, onTimeHorizon(given))
                                                  : nullptr),
      instance_(relaxed_ ? *relaxed_ : given),
      given_(given),
      formulation_(formulation),
      objective_(objective),
      numTasks_(given.numTasks()) {
  const Instance& inst = instance_;
  assert(inst.hasTravel());
  Build b;
  b.strong = formulation == Formulation::Strong;
  std::vector<std::string> agentIds, taskIds;
  for (int i = 0; i < inst.numAgents(); ++i) agentIds.push_back(inst.agent(i).id);
  for (int k = 0; k < inst.numTasks(); ++k) taskIds.push_back(inst.task(k).id);
  b.an = safeNames(agentIds, "agent");
  b.tn = safeNames(taskIds, "task");
  propagateWindows(b, makespanBound);
  addColumns(b, makespanBound);
  addOneAgentRows(b);
  addPairRows(b);
  addTravelRows(b);
  addTimeRows(b);
  if (objective == MilpObjective::OnTime) addOnTimeRows(b);
  addMakespanAndStrongRows(b);
}

// Time bounds. Paper: the windows as given (C8, C10). Strong: propagated through travel from
// the start and the order constraints (earliest start forward, latest finish back); a
// makespan bound caps every latest finish.
void SchedulingMilp::propagateWindows(Build& b, double makespanBound) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  b.est.assign(T, 0.0);
  b.lft.assign(T, 0.0);
  b.minDur.assign(T, 0.0);
  for (int k = 0; k < T; ++k) {
    b.minDur[k] = inst.fastestDuration(k);
    b.est[k] = inst.task(k).releaseSeconds;
    b.lft[k] = inst.task(k).deadlineSeconds;
  }
  // Order ancestry (transitive), used by the strong fixings.
  b.ancestor.assign(T, std::vector<char>(T, 0));  // ancestor[j][k]: j before k
  // A makespan bound (an incumbent's) caps every latest finish; only with the makespan
  // objective, where no better schedule passes it.
  b.bounded = b.strong && objective_ == MilpObjective::Makespan && std::isfinite(makespanBound);
  if (b.bounded)
    for (int k = 0; k < T; ++k) b.lft[k] = std::min(b.lft[k], makespanBound);
  if (b.strong) {
    for (int k = 0; k < T; ++k) {
      double arrive = kInf, fastest = kInf;
      for (int i = 0; i < A; ++i)
        if (inst.canDo(i, k)) {
          arrive = std::min(arrive, travelIn(i, k));
          fastest = std::min(fastest, inst.duration(i, k));
        }
      b.minDur[k] = fastest;
      b.est[k] = std::max(b.est[k], arrive);
    }
    for (int k : inst.topologicalOrder())
      for (int c : inst.incomingOrder(k)) {
        const OrderConstraint& oc = inst.order()[c];
        b.est[k] = std::max(b.est[k], b.est[oc.before] + b.minDur[oc.before] + oc.waitSeconds);
        b.ancestor[oc.before][k] = 1;
        for (int j = 0; j < T; ++j)
          if (b.ancestor[j][oc.before]) b.ancestor[j][k] = 1;
      }
    const auto& topo = inst.topologicalOrder();
    for (auto it = topo.rbegin(); it != topo.rend(); ++it)
      for (int c : inst.outgoingOrder(*it)) {
        const OrderConstraint& oc = inst.order()[c];
        b.lft[oc.before] =
            std::min(b.lft[oc.before], b.lft[oc.after] - b.minDur[oc.after] - oc.waitSeconds);
      }
    for (int k = 0; k < T; ++k)
      if (b.est[k] + b.minDur[k] > b.lft[k] + 1e-9 && infeasibility_.empty())
        infeasibility_ = windowConflict(inst, k, b.est[k], b.lft[k]);
  }
}

// Columns: A_ik only where agent i is able to do k (and, strong, in time), S^i_jk where both
// are and the order fits, the times of each task, and the makespan.
void SchedulingMilp::addColumns(const Build& b, double makespanBound) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  a_.assign(static_cast<std::size_t>(A) * T, -1);
  s_.assign(static_cast<std::size_t>(A) * T * T, -1);
  tA_.assign(T, -1);
  tS_.assign(T, -1);
  tF_.assign(T, -1);
  auto possible = [&](int i, int k) {
    if (!inst.canDo(i, k)) return false;
    if (!b.strong) return true;
    return std::max(b.est[k], travelIn(i, k)) + inst.duration(i, k) <= b.lft[k] + 1e-9;
  };
  for (int i = 0; i < A; ++i)
    for (int k = 0; k < T; ++k) {
      if (possible(i, k))
        a_[i * T + k] = model_.addColumn(fmt::format("A_{}_{}", b.an[i], b.tn[k]), 0, 1, 0, true);
      else if (inst.canDo(i, k))
        ++fixedA_;
    }
  // S^i_jk: j before k on agent i (not necessarily immediately).
  for (int i = 0; i < A; ++i)
    for (int j = 0; j < T; ++j)
      for (int k = 0; k < T; ++k) {
        if (j == k || a_[i * T + j] < 0 || a_[i * T + k] < 0) continue;
        bool ok = true;
        if (b.strong) {
          const double finishJ = std::max(b.est[j], travelIn(i, j)) + inst.duration(i, j);
          const double startK = std::max(b.est[k], finishJ + travelVia(i, j, k));
          ok = startK + inst.duration(i, k) <= b.lft[k] + 1e-9 && !b.ancestor[k][j];
        }
        if (ok)
          s_[(static_cast<std::size_t>(i) * T + j) * T + k] =
              model_.addColumn(fmt::format("S_{}_{}_{}", b.an[i], b.tn[j], b.tn[k]), 0, 1, 0, true);
        else
          ++fixedS_;
      }
  for (int k = 0; k < T; ++k) {
    const Task& t = inst.task(k);
    const double startUb = b.strong ? b.lft[k] - b.minDur[k] : kInf;
    // C8: t^S_k >= s_k and C10: t^F_k <= e_k, as bounds.
    tA_[k] = model_.addColumn("tA_" + b.tn[k], 0.0, startUb, 0, false);
    tS_[k] = model_.addColumn("tS_" + b.tn[k], b.strong ? b.est[k] : t.releaseSeconds, startUb, 0,
                              false);
    tF_[k] = model_.addColumn("tF_" + b.tn[k], b.strong ? b.est[k] + b.minDur[k] : 0.0,
                              b.strong ? b.lft[k] : t.deadlineSeconds,
                              objective_ == MilpObjective::TotalCompletion ? 1.0 : 0.0, false);
  }
  if (b.strong) {
    // Arrival lower bound without knowing the agent: the cheapest way in.
    for (int k = 0; k < T; ++k) {
      double arrive = kInf;
      for (int i = 0; i < A; ++i)
        if (a_[i * T + k] >= 0) arrive = std::min(arrive, travelIn(i, k));
      model_.columns[tA_[k]].lower = arrive == kInf ? 0.0 : arrive;
    }
  }
  if (objective_ == MilpObjective::Makespan || objective_ == MilpObjective::OnTime) {
    double lb = 0.0;
    if (b.strong)
      for (int k = 0; k < T; ++k) lb = std::max(lb, b.est[k] + b.minDur[k]);
    double ub = b.strong ? inst.latestDeadline() : kInf;
    if (b.bounded) ub = std::min(ub, makespanBound);
    cmax_ = model_.addColumn("Cmax", lb, ub, 1.0, false);
  }
}

void SchedulingMilp::addOneAgentRows(const Build& b) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  // C1: every task to exactly one agent.
  for (int k = 0; k < T; ++k) {
    std::vector<std::pair<int, double>> terms;
    for (int i = 0; i < A; ++i)
      if (a_[i * T + k] >= 0) terms.push_back({a_[i * T + k], 1.0});
    if (terms.empty() && infeasibility_.empty())
      infeasibility_ =
          fmt::format("no agent can do task \"{}\" within its window", inst.task(k).id);
    addRow("C1", "C1_" + b.tn[k], terms, 1, 1);
  }
}

void SchedulingMilp::addPairRows(const Build& b) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  // C2, C3 and the sequencing row the printed model omits, per agent and unordered pair.
  for (int i = 0; i < A; ++i)
    for (int j = 0; j < T; ++j)
      for (int k = j + 1; k < T; ++k) {
        const int aj = a_[i * T + j], ak = a_[i * T + k];
        if (aj < 0 || ak < 0) continue;
        const int sjk = sequenceColumn(i, j, k), skj = sequenceColumn(i, k, j);
        std::vector<std::pair<int, double>> both;
        if (sjk >= 0) both.push_back({sjk, 1.0});
        if (skj >= 0) both.push_back({skj, 1.0});
        const std::string suffix = fmt::format("{}_{}_{}", b.an[i], b.tn[j], b.tn[k]);
        if (both.empty()) {
          // Neither order fits the windows: the two tasks cannot share agent i.
          addRow("PAIR", "PAIR_" + suffix, {{aj, 1.0}, {ak, 1.0}}, -kInf, 1);
          continue;
        }
        auto c2 = both, c3 = both, seq = both;
        c2.push_back({aj, -1.0});
        c3.push_back({ak, -1.0});
        addRow("C2", "C2_" + suffix, c2, -kInf, 0);
        addRow("C3", "C3_" + suffix, c3, -kInf, 0);
        seq.push_back({aj, -1.0});
        seq.push_back({ak, -1.0});
        addRow("SEQ", "SEQ_" + suffix, seq, -1, kInf);
      }
}

void SchedulingMilp::addTravelRows(const Build& b) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  auto lbOf = [this](int col) { return std::max(0.0, model_.columns[col].lower); };
  auto ubOf = [this](int col) { return model_.columns[col].upper; };
  // C4: t^A_k >= t^F_j + t^T_ijk - M (3 - A_ij - A_ik - S^i_jk), M per row.
  for (int i = 0; i < A; ++i)
    for (int j = 0; j < T; ++j)
      for (int k = 0; k < T; ++k) {
        const int s = j == k ? -1 : sequenceColumn(i, j, k);
        if (s < 0) continue;
        const double travel = travelVia(i, j, k);
        const double m = std::max(0.0, ubOf(tF_[j]) + travel - lbOf(tA_[k]));
        addRow("C4", fmt::format("C4_{}_{}_{}", b.an[i], b.tn[j], b.tn[k]),
               {{tA_[k], 1.0}, {tF_[j], -1.0}, {a_[i * T + j], -m}, {a_[i * T + k], -m}, {s, -m}},
               travel - 3 * m, kInf);
      }
  // C5: t^A_k >= t^T_ik - M (1 - A_ik), with M = t^T_ik - lb(t^A_k).
  for (int i = 0; i < A; ++i)
    for (int k = 0; k < T; ++k) {
      if (a_[i * T + k] < 0) continue;
      const double travel = travelIn(i, k);
      const double m = std::max(0.0, travel - lbOf(tA_[k]));
      if (m <= 0.0) continue;  // implied by the bound of t^A_k
      addRow("C5", fmt::format("C5_{}_{}", b.an[i], b.tn[k]), {{tA_[k], 1.0}, {a_[i * T + k], -m}},
             travel - m, kInf);
    }
}

void SchedulingMilp::addTimeRows(const Build& b) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  // C6: t^S_k >= t^A_k.
  for (int k = 0; k < T; ++k)
    addRow("C6", "C6_" + b.tn[k], {{tS_[k], 1.0}, {tA_[k], -1.0}}, 0, kInf);
  // C7: t^S_k >= t^F_j + W_jk where O_jk = 1 (rows with O_jk = 0 are vacuous and left out).
  for (const OrderConstraint& oc : inst.order())
    addRow("C7", fmt::format("C7_{}_{}", b.tn[oc.before], b.tn[oc.after]),
           {{tS_[oc.after], 1.0}, {tF_[oc.before], -1.0}}, oc.waitSeconds, kInf);
  // C9: t^F_k >= t^S_k + A_ik t^E_ik. Strong: aggregated over agents, as an equality.
  for (int k = 0; k < T; ++k) {
    if (b.strong) {
      std::vector<std::pair<int, double>> terms = {{tF_[k], 1.0}, {tS_[k], -1.0}};
      for (int i = 0; i < A; ++i)
        if (a_[i * T + k] >= 0) terms.push_back({a_[i * T + k], -inst.duration(i, k)});
      addRow("C9", "C9_" + b.tn[k], terms, 0, 0);
    } else {
      for (int i = 0; i < A; ++i)
        if (a_[i * T + k] >= 0)
          addRow("C9", fmt::format("C9_{}_{}", b.an[i], b.tn[k]),
                 {{tF_[k], 1.0}, {tS_[k], -1.0}, {a_[i * T + k], -inst.duration(i, k)}}, 0, kInf);
    }
  }
}

void SchedulingMilp::addOnTimeRows(const Build& b) {
  const Instance& inst = instance_;
  const int T = inst.numTasks();
  auto ubOf = [this](int col) { return model_.columns[col].upper; };
  // OnTime: soft deadlines, t^F_k <= e_k + M_k L_k, each late task weighing more than any
  // makespan the model allows (Cmax <= the horizon).
  horizon_ = inst.latestDeadline();
  lateWeight_ = horizon_ + 1.0;
  model_.columns[cmax_].upper = horizon_;
  late_.assign(T, -1);
  for (int k = 0; k < T; ++k) {
    const double e = given_.task(k).deadlineSeconds;
    const double m = ubOf(tF_[k]) - e;
    if (m <= 1e-9) continue;  // cannot be late
    late_[k] = model_.addColumn("L_" + b.tn[k], 0, 1, lateWeight_, true);
    addRow("LATE", "LATE_" + b.tn[k], {{tF_[k], 1.0}, {late_[k], -m}}, -kInf, e);
  }
}

void SchedulingMilp::addMakespanAndStrongRows(const Build& b) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  // Objective link: Cmax >= t^F_k.
  if (cmax_ >= 0)
    for (int k = 0; k < T; ++k)
      addRow("MS", "MS_" + b.tn[k], {{cmax_, 1.0}, {tF_[k], -1.0}}, 0, kInf);

  if (b.strong) {
    // Aggregated arrival and start: exactly one A_ik is 1, so these are valid and tighter
    // than C5's big-M rows.
    for (int k = 0; k < T; ++k) {
      std::vector<std::pair<int, double>> arrive = {{tA_[k], 1.0}}, start = {{tS_[k], 1.0}};
      for (int i = 0; i < A; ++i)
        if (a_[i * T + k] >= 0) {
          arrive.push_back({a_[i * T + k], -travelIn(i, k)});
          start.push_back({a_[i * T + k], -std::max(b.est[k], travelIn(i, k))});
        }
      addRow("ARR", "ARR_" + b.tn[k], arrive, 0, kInf);
      addRow("STA", "STA_" + b.tn[k], start, 0, kInf);
    }
    // Workload: an agent's tasks, each with its cheapest way in, fit before the makespan.
    if (cmax_ >= 0)
      for (int i = 0; i < A; ++i) {
        std::vector<std::pair<int, double>> terms = {{cmax_, 1.0}};
        for (int k = 0; k < T; ++k) {
          if (a_[i * T + k] < 0) continue;
          double in = travelIn(i, k);
          for (int j = 0; j < T; ++j)
            if (j != k && a_[i * T + j] >= 0) in = std::min(in, travelVia(i, j, k));
          terms.push_back({a_[i * T + k], -(inst.duration(i, k) + in)});
        }
        addRow("WL", "WL_" + b.an[i], terms, 0, kInf);
      }
  }
}

SchedulingMilp::StartVector SchedulingMilp::valuesOf(const Schedule& schedule) const {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  StartVector out;
  out.x.assign(model_.columns.size(), 0.0);
  if (static_cast<int>(schedule.tasks.size()) != T) {
    out.problem = "the schedule does not cover every task";
    return out;
  }
  const auto seqs = agentSequences(schedule, A);
  double cmax = 0.0;
  for (int i = 0; i < A; ++i) {
    const auto& seq = seqs[i];
    for (std::size_t p = 0; p < seq.size(); ++p) {
      const int k = seq[p];
      const int a = a_[i * T + k];
      if (a < 0) {
        if (out.problem.empty())
          out.problem = fmt::format("task \"{}\" on agent \"{}\" is impossible in this formulation",
                                    inst.task(k).id, inst.agent(i).id);
        continue;
      }
      out.x[a] = 1.0;
      double arrival = travelIn(i, k);
      for (std::size_t q = 0; q < p; ++q) {
        const int j = seq[q];
        if (a_[i * T + j] < 0) continue;
        const int s = sequenceColumn(i, j, k);
        if (s >= 0)
          out.x[s] = 1.0;
        else if (out.problem.empty())
          out.problem =
              fmt::format("\"{}\" before \"{}\" on agent \"{}\" is impossible in this formulation",
                          inst.task(j).id, inst.task(k).id, inst.agent(i).id);
        arrival = std::max(arrival, schedule.tasks[j].finish + travelVia(i, j, k));
      }
      out.x[tA_[k]] = std::min(arrival, schedule.tasks[k].start);
      out.x[tS_[k]] = schedule.tasks[k].start;
      out.x[tF_[k]] = schedule.tasks[k].finish;
      cmax = std::max(cmax, schedule.tasks[k].finish);
    }
  }
  if (cmax_ >= 0) out.x[cmax_] = cmax;
  for (int k = 0; k < T && !late_.empty(); ++k)
    if (late_[k] >= 0)
      out.x[late_[k]] =
          schedule.tasks[k].finish > given_.task(k).deadlineSeconds + 1e-9 ? 1.0 : 0.0;
  return out;
}

MilpStart SchedulingMilp::startFrom(const Schedule& schedule, WarmStartMode mode) const {
  const StartVector v = valuesOf(schedule);
  MilpStart start;
  if (mode == WarmStartMode::Full) {
    for (std::size_t c = 0; c < v.x.size(); ++c) start.push_back({static_cast<int>(c), v.x[c]});
  } else {
    for (int col : a_)
      if (col >= 0) start.push_back({col, v.x[col]});
  }
  return start;
}

SchedulingMilp::ReadBack SchedulingMilp::scheduleFrom(const std::vector<double>& x) const {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  ReadBack out;
  std::vector<std::vector<int>> seqs(A);
  for (int k = 0; k < T; ++k) {
    int agent = -1;
    double best = 0.5;
    for (int i = 0; i < A; ++i) {
      const int a = a_[i * T + k];
      if (a >= 0 && x[a] > best) best = x[a], agent = i;
    }
    if (agent < 0) {
      out.problem = fmt::format("the solution assigns task \"{}\" to no agent", inst.task(k).id);
      return out;
    }
    seqs[agent].push_back(k);
  }
  for (auto& seq : seqs)
    std::stable_sort(seq.begin(), seq.end(), [&](int j, int k) { return x[tS_[j]] < x[tS_[k]]; });
  TimingResult timed = timeSequences(inst, seqs, OrderHandling::Respect);
  if (!timed.complete) {
    out.problem = timed.problem;
    return out;
  }
  out.schedule = std::move(timed.schedule);
  return out;
}

}  // namespace headstart

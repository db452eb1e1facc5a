#include "headstart/search/subproblem.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <queue>
#include <tuple>

#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

// ---------------------------------------------------------------------------------------
// SearchState

SearchState::SearchState(const Instance& instance)
    : instance_(&instance), sequences_(instance.numAgents()), agentOf_(instance.numTasks(), -1) {}

SearchState::SearchState(const Instance& instance, const Schedule& schedule)
    : SearchState(instance) {
  auto seqs = agentSequences(schedule, instance.numAgents());
  for (int i = 0; i < instance.numAgents(); ++i)
    for (int k : seqs[i])
      if (k < instance.numTasks() && instance.canDo(i, k) && agentOf_[k] < 0) {
        sequences_[i].push_back(k);
        agentOf_[k] = i;
      }
}

std::vector<int> SearchState::unscheduled() const {
  std::vector<int> out;
  for (int k = 0; k < static_cast<int>(agentOf_.size()); ++k)
    if (agentOf_[k] < 0) out.push_back(k);
  return out;
}

void SearchState::remove(int task) {
  const int a = agentOf_[task];
  if (a < 0) return;
  auto& seq = sequences_[a];
  seq.erase(std::find(seq.begin(), seq.end(), task));
  agentOf_[task] = -1;
}

void SearchState::insert(int agent, std::size_t position, int task) {
  if (agentOf_[task] >= 0) throw std::invalid_argument("SearchState::insert: task is placed");
  auto& seq = sequences_[agent];
  seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(std::min(position, seq.size())), task);
  agentOf_[task] = agent;
}

TimingResult SearchState::timed() const {
  const Instance& inst = *instance_;
  TimingResult result;
  // Time what is placed: the engine appends each agent's next task once it is ready.
  TimingEngine engine(inst, OrderHandling::Respect);
  const int A = inst.numAgents();
  std::vector<std::size_t> next(A, 0);
  bool progress = true;
  while (progress) {
    progress = false;
    for (int i = 0; i < A; ++i)
      while (next[i] < sequences_[i].size()) {
        const int k = sequences_[i][next[i]];
        if (!engine.ready(k) || !engine.canAppend(i, k)) break;
        engine.append(i, k);
        ++next[i];
        progress = true;
      }
  }
  result.schedule = engine.schedule();
  result.complete = engine.numScheduled() == inst.numTasks();
  if (!result.complete) {
    int stuck = 0;
    for (int i = 0; i < A; ++i) stuck += static_cast<int>(sequences_[i].size() - next[i]);
    result.problem = fmt::format("{} tasks unplaced, {} blocked (unreachable leg or deadlock)",
                                 static_cast<int>(unscheduled().size()), stuck);
  }
  return result;
}

// ---------------------------------------------------------------------------------------
// Insertion

bool InsertionCost::operator<(const InsertionCost& o) const {
  if (late < o.late - 1e-9) return true;
  if (late > o.late + 1e-9) return false;
  if (span < o.span - 1e-9) return true;
  if (span > o.span + 1e-9) return false;
  return total < o.total - 1e-9;
}

InsertionCost insertionCost(const Instance& inst, const Schedule& timed) {
  InsertionCost c{0.0, 0.0, 0.0};
  for (int k = 0; k < inst.numTasks(); ++k) {
    const ScheduledTask& t = timed.tasks[k];
    if (t.agent < 0) {
      c.late += kUnplacedSeconds;
      continue;
    }
    c.late += std::max(0.0, t.finish - inst.task(k).deadlineSeconds);
    c.span = std::max(c.span, t.finish);
    c.total += t.finish;
  }
  return c;
}

namespace {

// What every task but k contributes to the cost of inserting k, at least: no insertion lowers
// a timed task's times in `current` (the state's timing without k), so these are lower bounds
// of the sums and the maximum after it. A task in no sequence stays out, and so does one
// blocked behind such a task (by order or on its agent: an insertion only adds what a task
// waits for); each counts kUnplacedSeconds. Any other blocked task (k may unblock it) counts
// as placed no earlier than its release plus its shortest duration (had it stayed out, its
// kUnplacedSeconds would be more).
struct PlacedCost {
  double late = 0.0, span = 0.0, total = 0.0;
  std::vector<double> mayRunFinish;  ///< per task: that earliest finish, or -1 when none
  std::vector<char> staysOut;        ///< per task: it stays out whatever k's position
};

PlacedCost placedCost(const SearchState& state, const Schedule& current, int k) {
  const Instance& inst = state.instance();
  const int T = inst.numTasks();
  // Blocked tasks that wait, directly or not, for a task in no sequence other than k.
  std::vector<int> previous(T, -1);
  for (const auto& seq : state.sequences())
    for (std::size_t n = 1; n < seq.size(); ++n) previous[seq[n]] = seq[n - 1];
  enum : char { kUnknown, kVisiting, kStaysOut, kMayRun };
  std::vector<char> mark(T, kUnknown);
  const std::function<bool(int)> staysOut = [&](int j) -> bool {
    if (j == k) return false;
    if (state.agentOf(j) < 0) return true;
    if (current.tasks[j].agent >= 0) return false;
    if (mark[j] != kUnknown) return mark[j] == kStaysOut;  // a cycle counts as may run
    mark[j] = kVisiting;
    bool out = previous[j] >= 0 && staysOut(previous[j]);
    for (int c : inst.incomingOrder(j))
      if (!out) out = staysOut(inst.order()[c].before);
    mark[j] = out ? kStaysOut : kMayRun;
    return out;
  };
  PlacedCost c;
  c.mayRunFinish.assign(T, -1.0);
  c.staysOut.assign(T, 0);
  for (int j = 0; j < T; ++j) {
    const ScheduledTask& t = current.tasks[j];
    if (j == k) continue;
    if (t.agent < 0) {
      if (staysOut(j)) {
        c.staysOut[j] = 1;
        c.late += kUnplacedSeconds;
      } else {
        const double shortest = inst.fastestDuration(j);
        c.mayRunFinish[j] =
            inst.task(j).releaseSeconds + (std::isfinite(shortest) ? shortest : 0.0);
        c.span = std::max(c.span, c.mayRunFinish[j]);
        c.total += c.mayRunFinish[j];
      }
      continue;
    }
    c.late += std::max(0.0, t.finish - inst.task(j).deadlineSeconds);
    c.span = std::max(c.span, t.finish);
    c.total += t.finish;
  }
  return c;
}

// A lower bound of the cost of k inserted at `pos` on agent i, from k's earliest time there,
// what it delays down agent i's own sequence and the earliest finish of k's blocked order
// successors after it (what it delays further, through order constraints, only adds; travel
// times obey the triangle inequality, as shortest paths do). Nothing when the bound cannot be
// had cheaply (k's predecessor on the agent blocked); an infinite lateness when k cannot be
// timed there (what it waits for stays out).
std::optional<InsertionCost> insertionLowerBound(const Instance& inst, const Schedule& current,
                                                 const PlacedCost& placed,
                                                 const std::vector<int>& seq, int i,
                                                 std::size_t pos, int k) {
  const Task& task = inst.task(k);
  double arrival = 0.0;
  if (pos == 0) {
    arrival = inst.travelFromStart(i, k);
  } else {
    const ScheduledTask& p = current.tasks[seq[pos - 1]];
    if (placed.staysOut[seq[pos - 1]]) return InsertionCost{kInf, kInf, kInf};
    if (p.agent < 0) return std::nullopt;
    arrival = p.finish + inst.travelBetween(i, seq[pos - 1], k);
  }
  double start = std::max(arrival, task.releaseSeconds);
  for (int c : inst.incomingOrder(k)) {
    const OrderConstraint& oc = inst.order()[c];
    if (placed.staysOut[oc.before]) return InsertionCost{kInf, kInf, kInf};
    const double before = current.tasks[oc.before].agent >= 0 ? current.tasks[oc.before].finish
                                                              : placed.mayRunFinish[oc.before];
    start = std::max(start, before + oc.waitSeconds);
  }
  const double finishK = start + inst.duration(i, k);
  if (!std::isfinite(finishK)) return std::nullopt;
  InsertionCost c{placed.late + std::max(0.0, finishK - task.deadlineSeconds),
                  std::max(placed.span, finishK), placed.total + finishK};
  std::vector<std::pair<int, double>> successors;  // (task, earliest finish after k)
  for (int o : inst.outgoingOrder(k)) {
    const OrderConstraint& oc = inst.order()[o];
    const double earliest = placed.mayRunFinish[oc.after];
    if (earliest < 0) continue;
    const Task& after = inst.task(oc.after);
    successors.push_back({oc.after, std::max(after.releaseSeconds, finishK + oc.waitSeconds) +
                                        (earliest - after.releaseSeconds)});
  }
  std::sort(successors.begin(), successors.end(), [](const auto& x, const auto& y) {
    return x.first < y.first || (x.first == y.first && x.second > y.second);
  });
  for (std::size_t n = 0; n < successors.size(); ++n) {
    const auto [j, f] = successors[n];
    if (n > 0 && successors[n - 1].first == j) continue;  // one constraint per task counts
    const double earliest = placed.mayRunFinish[j];
    if (f <= earliest) continue;
    c.late += std::max(0.0, f - inst.task(j).deadlineSeconds);
    c.span = std::max(c.span, f);
    c.total += f - earliest;
  }
  double finish = finishK;
  int before = k;
  for (std::size_t n = pos; n < seq.size(); ++n) {
    const int j = seq[n];
    const ScheduledTask& t = current.tasks[j];
    if (t.agent < 0) break;
    const double pushed = finish + inst.travelBetween(i, before, j);
    if (!std::isfinite(pushed)) return std::nullopt;
    if (pushed <= t.start) break;  // agent i's later tasks keep their times (at least)
    const double deadline = inst.task(j).deadlineSeconds;
    finish = t.finish + (pushed - t.start);
    c.late += std::max(0.0, finish - deadline) - std::max(0.0, t.finish - deadline);
    c.span = std::max(c.span, finish);
    c.total += finish - t.finish;
    before = j;
  }
  return c;
}

// True when no cost at or above `bound` (scaled by a factor >= 1) is below `best`, or ties
// with it where ties go to the best (`tieToBest`).
bool cannotBeat(const InsertionCost& bound, const InsertionCost& best, bool tieToBest) {
  if (bound.late > best.late + 1e-9) return true;
  if (bound.late < best.late - 1e-9) return false;
  if (bound.span > best.span + 1e-9) return true;
  if (bound.span < best.span - 1e-9) return false;
  return tieToBest ? bound.total >= best.total - 1e-9 : bound.total > best.total + 1e-9;
}

}  // namespace

InsertionEvaluator::InsertionEvaluator(const SearchState& state, const Schedule& current, int task)
    : state_(state),
      current_(current),
      task_(task),
      base_(insertionCost(state.instance(), current)) {
  const int T = state.instance().numTasks();
  positionOf_.assign(T, -1);
  for (const auto& seq : state.sequences())
    for (std::size_t n = 0; n < seq.size(); ++n) positionOf_[seq[n]] = static_cast<int>(n);
  newStart_.assign(T, NAN);
  newFinish_.assign(T, NAN);
  queued_.assign(T, 0);
}

InsertionEvaluator::Outcome InsertionEvaluator::evaluate(int i, std::size_t pos,
                                                         InsertionCost& cost) {
  const Instance& inst = state_.instance();
  const int k = task_;
  const auto& seqs = state_.sequences();
  const std::vector<int>& seq = seqs[i];
  for (int j : touched_) {
    newStart_[j] = newFinish_[j] = NAN;
    queued_[j] = 0;
  }
  touched_.clear();
  // queued_: 1 waiting to be re-timed, 2 re-timed (or found unchanged), 3 waited for the task.
  enum : char { kNone, kWaiting, kDone, kWaitedForIt };

  const double dk = inst.duration(i, k);
  if (!(dk > 0.0) || !std::isfinite(dk)) return Outcome::Unknown;  // ties of zero length
  const int prev = pos > 0 ? seq[pos - 1] : -1;
  double arrival = 0.0;
  if (prev < 0) {
    arrival = inst.travelFromStart(i, k);
  } else {
    if (current_.tasks[prev].agent < 0) return Outcome::Untimed;
    arrival = current_.tasks[prev].finish + inst.travelBetween(i, prev, k);
  }
  if (!std::isfinite(arrival)) return Outcome::Untimed;
  double start = std::max(arrival, inst.task(k).releaseSeconds);
  for (int c : inst.incomingOrder(k)) {
    const OrderConstraint& oc = inst.order()[c];
    if (current_.tasks[oc.before].agent < 0) return Outcome::Untimed;
    start = std::max(start, current_.tasks[oc.before].finish + oc.waitSeconds);
  }
  const double finishK = start + dk;
  newStart_[k] = start;
  newFinish_[k] = finishK;
  queued_[k] = kDone;
  touched_.push_back(k);

  // The sequences with k inserted, seen through the old ones.
  const auto before = [&](int j) -> int {
    if (j == k) return prev;
    const int a = state_.agentOf(j), n = positionOf_[j];
    if (a == i && n == static_cast<int>(pos)) return k;
    return n > 0 ? seqs[a][n - 1] : -1;
  };
  const auto after = [&](int j) -> int {
    if (j == k) return pos < seq.size() ? seq[pos] : -1;
    const int a = state_.agentOf(j), n = positionOf_[j];
    if (a == i && n + 1 == static_cast<int>(pos)) return k;
    return n + 1 < static_cast<int>(seqs[a].size()) ? seqs[a][n + 1] : -1;
  };
  const auto finishOf = [&](int j) {
    return std::isnan(newFinish_[j]) ? current_.tasks[j].finish : newFinish_[j];
  };

  using Key = std::tuple<double, double, int>;
  std::priority_queue<Key, std::vector<Key>, std::greater<>> heap;
  std::vector<int> waited;  // tasks not timed before that k's insertion reaches
  // False where the insertion cannot be followed cheaply: back to k (a cycle), or to a task
  // already re-timed from times that were not yet final.
  const auto reach = [&](int s) {
    if (s < 0 || (s != k && state_.agentOf(s) < 0)) return true;  // out: stays out
    if (s == k || queued_[s] == kDone) return false;
    if (queued_[s] != kNone) return true;
    touched_.push_back(s);
    if (current_.tasks[s].agent >= 0) {
      queued_[s] = kWaiting;
      heap.emplace(current_.tasks[s].start, current_.tasks[s].finish, s);
    } else {
      queued_[s] = kWaitedForIt;
      waited.push_back(s);
    }
    return true;
  };
  const auto reachAfter = [&](int j) {
    if (!reach(after(j))) return false;
    for (int c : inst.outgoingOrder(j))
      if (!reach(inst.order()[c].after)) return false;
    return true;
  };
  if (!reachAfter(k)) return Outcome::Unknown;

  // Tasks timed before, in the order of their old times (what they wait for comes first).
  while (!heap.empty()) {
    const int j = std::get<2>(heap.top());
    heap.pop();
    const int a = state_.agentOf(j), p = before(j);
    double at = 0.0;
    if (p < 0) {
      at = inst.travelFromStart(a, j);
    } else {
      if (queued_[p] == kWaiting) return Outcome::Unknown;
      at = finishOf(p) + inst.travelBetween(a, p, j);
    }
    if (!std::isfinite(at)) return Outcome::Unknown;  // k's leg to it is unreachable
    double st = std::max(at, inst.task(j).releaseSeconds);
    for (int c : inst.incomingOrder(j)) {
      const OrderConstraint& oc = inst.order()[c];
      if (queued_[oc.before] == kWaiting) return Outcome::Unknown;
      st = std::max(st, finishOf(oc.before) + oc.waitSeconds);
    }
    queued_[j] = kDone;
    const double old = current_.tasks[j].start;
    if (st < old) return Outcome::Unknown;  // earlier after an insertion: travel not metric
    if (st == old) continue;                // unchanged, and so is what follows from it
    newStart_[j] = st;
    newFinish_[j] = st + inst.duration(a, j);
    if (!reachAfter(j)) return Outcome::Unknown;
  }

  // Tasks that were not timed (they waited for k, directly or not): everything after them is
  // untimed too. Each is timed once all it waits for is; one that waits for a task that stays
  // untimed (out, or blocked by something else) stays untimed, and so does what follows it.
  for (std::size_t n = 0; n < waited.size(); ++n) {
    const int b = waited[n];
    const auto add = [&](int s) {
      if (s < 0 || queued_[s] == kWaitedForIt) return true;
      if (s == k || current_.tasks[s].agent >= 0 || queued_[s] != kNone) return false;
      if (state_.agentOf(s) < 0) return true;  // out of every sequence: stays out
      queued_[s] = kWaitedForIt;
      touched_.push_back(s);
      waited.push_back(s);
      return true;
    };
    if (!add(after(b))) return Outcome::Unknown;
    for (int c : inst.outgoingOrder(b))
      if (!add(inst.order()[c].after)) return Outcome::Unknown;
  }
  std::vector<int> need(waited.size(), 0), ready;
  std::vector<char> stuck(waited.size(), 0);
  std::map<int, std::size_t> slot;
  for (std::size_t n = 0; n < waited.size(); ++n) slot[waited[n]] = n;
  const auto untimedAfter = [&](int p) {
    return p != k && queued_[p] != kWaitedForIt &&
           (state_.agentOf(p) < 0 || current_.tasks[p].agent < 0);
  };
  for (std::size_t n = 0; n < waited.size(); ++n) {
    const int b = waited[n];
    std::vector<int> preds{before(b)};
    for (int c : inst.incomingOrder(b)) preds.push_back(inst.order()[c].before);
    for (int p : preds) {
      if (p < 0) continue;
      if (queued_[p] == kWaitedForIt)
        ++need[n];
      else if (untimedAfter(p))
        stuck[n] = 1;
    }
    if (need[n] == 0 && !stuck[n]) ready.push_back(b);
  }
  for (std::size_t r = 0; r < ready.size(); ++r) {
    const int b = ready[r];
    const int a = state_.agentOf(b), p = before(b);
    const double at =
        p < 0 ? inst.travelFromStart(a, b) : finishOf(p) + inst.travelBetween(a, p, b);
    if (!std::isfinite(at)) continue;  // stays untimed, and so does what follows it
    double st = std::max(at, inst.task(b).releaseSeconds);
    for (int c : inst.incomingOrder(b)) {
      const OrderConstraint& oc = inst.order()[c];
      st = std::max(st, finishOf(oc.before) + oc.waitSeconds);
    }
    newStart_[b] = st;
    newFinish_[b] = st + inst.duration(a, b);
    std::vector<int> succ{after(b)};
    for (int c : inst.outgoingOrder(b)) succ.push_back(inst.order()[c].after);
    for (int s : succ) {
      if (s < 0 || queued_[s] != kWaitedForIt) continue;
      const std::size_t m = slot.at(s);
      if (--need[m] == 0 && !stuck[m]) ready.push_back(s);
    }
  }

  InsertionCost c = base_;
  c.late += std::max(0.0, finishK - inst.task(k).deadlineSeconds) - kUnplacedSeconds;
  c.span = std::max(c.span, finishK);
  c.total += finishK;
  for (int j : touched_) {
    if (j == k || std::isnan(newFinish_[j])) continue;
    const double f = newFinish_[j], deadline = inst.task(j).deadlineSeconds;
    if (current_.tasks[j].agent >= 0) {
      const double old = current_.tasks[j].finish;
      c.late += std::max(0.0, f - deadline) - std::max(0.0, old - deadline);
      c.total += f - old;
    } else {
      c.late += std::max(0.0, f - deadline) - kUnplacedSeconds;
      c.total += f;
    }
    c.span = std::max(c.span, f);
  }
  cost = c;
  return Outcome::Cost;
}

bool insertCheapest(SearchState& state, int k, double noise, Rng& rng) {
  const Instance& inst = state.instance();
  const Task& task = inst.task(k);
  const Schedule current = state.timed().schedule;
  const PlacedCost placed = placedCost(state, current, k);
  InsertionEvaluator evaluator(state, current, k);
  // The positions considered, in order, each with a lower bound of its cost when one is cheap.
  struct Candidate {
    int agent;
    std::size_t pos;
    std::optional<InsertionCost> bound;
  };
  std::vector<Candidate> candidates;
  for (int i = 0; i < inst.numAgents(); ++i) {
    if (!inst.canDo(i, k)) continue;
    const std::vector<int>& seq = state.sequences()[i];
    for (std::size_t pos = 0; pos <= seq.size(); ++pos) {
      // Not before a task that ends before k's release (unless it is the agent's last).
      if (pos + 1 < seq.size()) {
        const ScheduledTask& next = current.tasks[seq[pos]];
        if (next.agent >= 0 && next.finish < task.releaseSeconds) continue;
      }
      candidates.push_back({i, pos, insertionLowerBound(inst, current, placed, seq, i, pos, k)});
      // Past a task that ends after k's deadline, later positions are no better.
      if (pos > 0 && current.tasks[seq[pos - 1]].agent >= 0 &&
          current.tasks[seq[pos - 1]].finish > task.deadlineSeconds)
        break;
    }
  }
  // Timed whole (most of the cost at 100 x 1000) in the order of their bounds, those without
  // one first; a position whose bound cannot beat the best is not timed. Of equal costs the
  // first position in the order above wins, as if every one were timed in that order.
  std::vector<std::size_t> order(candidates.size());
  for (std::size_t n = 0; n < order.size(); ++n) order[n] = n;
  const auto key = [&](std::size_t n) {
    const auto& b = candidates[n].bound;
    return b ? std::make_tuple(1, b->late, b->span, b->total) : std::make_tuple(0, 0.0, 0.0, 0.0);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
  InsertionCost bestScaled;
  std::size_t bestIndex = candidates.size();
  for (std::size_t n : order) {
    const Candidate& cand = candidates[n];
    if (cand.bound && !std::isfinite(cand.bound->late)) continue;  // k cannot be timed there
    if (bestIndex < candidates.size() && cand.bound &&
        cannotBeat(*cand.bound, bestScaled, n > bestIndex))
      continue;
    InsertionCost c;
    const auto outcome = evaluator.evaluate(cand.agent, cand.pos, c);
    if (outcome == InsertionEvaluator::Outcome::Untimed) continue;
    if (outcome == InsertionEvaluator::Outcome::Unknown) {
      state.insert(cand.agent, cand.pos, k);
      const TimingResult timed = state.timed();
      state.remove(k);
      if (timed.schedule.tasks[k].agent < 0) continue;
      c = insertionCost(inst, timed.schedule);
    }
    const double factor = noise > 0 ? 1.0 + noise * rng.uniform() : 1.0;
    // With noise, the lateness and the makespan are compared scaled by a random factor.
    const InsertionCost scaled{c.late * factor, c.span * factor, c.total * factor};
    if (bestIndex == candidates.size() || scaled < bestScaled ||
        (n < bestIndex && !(bestScaled < scaled))) {
      bestScaled = scaled;
      bestIndex = n;
    }
  }
  if (bestIndex == candidates.size()) return false;
  state.insert(candidates[bestIndex].agent, candidates[bestIndex].pos, k);
  return true;
}

// ---------------------------------------------------------------------------------------
// SubproblemMilp

namespace {

double cappedTravelIn(const Instance& inst, int i, int k) {
  return std::min(inst.travelFromStart(i, k), milpTravelCap(inst));
}
double cappedTravelVia(const Instance& inst, int i, int j, int k) {
  return std::min(inst.travelBetween(i, j, k), milpTravelCap(inst));
}

// Order ancestry, for the sequencing fixings (j before k on one agent is impossible when k
// must precede j).
std::vector<std::vector<char>> orderAncestry(const Instance& inst) {
  const int T = inst.numTasks();
  std::vector<std::vector<char>> ancestor(T, std::vector<char>(T, 0));
  for (int k : inst.topologicalOrder())
    for (int c : inst.incomingOrder(k)) {
      const int b = inst.order()[c].before;
      ancestor[b][k] = 1;
      for (int j = 0; j < T; ++j)
        if (ancestor[j][b]) ancestor[j][k] = 1;
    }
  return ancestor;
}

constexpr int kAllowed = -2;  // assign_'s mark of an allowed agent before its column

}  // namespace

// The windows a sub-problem is built in: each task's deadline (the horizon with soft
// deadlines), the earliest start of a task on an agent, and which orders fit them.
struct SubproblemMilp::Windows {
  const Instance& inst;
  bool soft;
  double horizon;
  std::vector<std::vector<char>> ancestor;  ///< ancestor[j][k]: the order puts j before k

  std::vector<double> latest;  ///< with soft deadlines, each task's latest finish (or empty)

  double deadline(int k) const {
    return !soft ? inst.task(k).deadlineSeconds : latest.empty() ? horizon : latest[k];
  }
  double duration(int i, int k) const { return inst.duration(i, k); }
  double earliest(int i, int k) const {
    return std::max(inst.task(k).releaseSeconds, cappedTravelIn(inst, i, k));
  }
  // j (on agent i) before k (on agent i) fits the windows.
  bool canPrecede(int i, int j, int k) const {
    if (ancestor[k][j]) return false;
    if (!std::isfinite(inst.travelBetween(i, j, k))) return false;
    const double finishJ = earliest(i, j) + duration(i, j);
    const double startK = std::max(earliest(i, k), finishJ + cappedTravelVia(inst, i, j, k));
    return startK + duration(i, k) <= deadline(k) + 1e-9 && finishJ <= deadline(j) + 1e-9;
  }
  bool alone(int i, int k) const {
    return inst.canDo(i, k) && earliest(i, k) + duration(i, k) <= deadline(k) + 1e-9;
  }
};

SubproblemMilp::SubproblemMilp(const Instance& inst, const std::vector<std::vector<int>>& base,
                               const std::vector<char>& freed,
                               const std::vector<int>& preferredAgent, double changePenaltySeconds,
                               double totalFinishWeight, double lateWeight, double horizon,
                               std::vector<double> latestFinish)
    : instance_(inst), base_(base), freed_(freed) {
  const int A = inst.numAgents(), T = inst.numTasks();
  agentOfFixed_.assign(T, -1);
  for (int i = 0; i < A; ++i)
    for (int k : base_[i]) agentOfFixed_[k] = i;
  for (int k = 0; k < T; ++k)
    if (!freed_[k] && agentOfFixed_[k] < 0)
      throw std::invalid_argument(
          fmt::format("SubproblemMilp: task {} is neither freed nor in the base", k));
  // Soft deadlines (repair): a task may finish late at a price per second; times are then
  // bounded by the horizon instead of the deadlines.
  const bool soft = lateWeight > 0;
  if (!latestFinish.empty() && static_cast<int>(latestFinish.size()) != T)
    throw std::invalid_argument("SubproblemMilp: latestFinish needs one value per task");
  const Windows w{inst, soft, std::max(horizon, inst.latestDeadline()), orderAncestry(inst),
                  soft ? std::move(latestFinish) : std::vector<double>{}};
  const std::vector<double> minDur = allowAgents(w);
  addColumns(w, minDur, preferredAgent, changePenaltySeconds, totalFinishWeight);
  addFreedTaskRows(w);
  addChainRows(w);
  for (int i = 0; i < A; ++i) addSequencingRows(w, i);
  addOrderAndMakespanRows(w);
  if (soft) addLatenessRows(w, lateWeight);
  for (int k = 0; k < T; ++k)
    if (model_.columns[start_[k]].upper < model_.columns[start_[k]].lower - 1e-9 &&
        infeasibility_.empty())
      infeasibility_ =
          fmt::format("task \"{}\" cannot meet its window on its fixed agent", inst.task(k).id);
}

// Which agents a freed task may take: able, alone in time, and with some order against each
// fixed task of that agent (assign_ marks them); returns each task's fastest duration there.
std::vector<double> SubproblemMilp::allowAgents(const Windows& w) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  assign_.assign(T, std::vector<int>(A, -1));
  std::vector<double> minDur(T, kInf);
  for (int k = 0; k < T; ++k) {
    if (!freed_[k]) {
      minDur[k] = w.duration(agentOfFixed_[k], k);
      continue;
    }
    for (int i = 0; i < A; ++i) {
      if (!w.alone(i, k)) continue;
      bool ok = true;
      for (int j : base_[i])
        if (!w.canPrecede(i, j, k) && !w.canPrecede(i, k, j)) {
          ok = false;
          break;
        }
      if (!ok) continue;
      assign_[k][i] = kAllowed;
      minDur[k] = std::min(minDur[k], w.duration(i, k));
    }
    if (minDur[k] == kInf && infeasibility_.empty())
      infeasibility_ =
          fmt::format("no agent can take task \"{}\" beside the fixed tasks", inst.task(k).id);
  }
  return minDur;
}

// Columns: the times first, the makespan, then the freed tasks' assignments.
void SubproblemMilp::addColumns(const Windows& w, const std::vector<double>& minDur,
                                const std::vector<int>& preferredAgent, double changePenaltySeconds,
                                double totalFinishWeight) {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  start_.assign(T, -1);
  finish_.assign(T, -1);
  for (int k = 0; k < T; ++k) {
    const Task& t = inst.task(k);
    const double ub = minDur[k] == kInf ? w.deadline(k) : w.deadline(k) - minDur[k];
    start_[k] = model_.addColumn(fmt::format("tS_{}", k), t.releaseSeconds,
                                 std::max(t.releaseSeconds, ub), 0, false);
    if (freed_[k])
      finish_[k] =
          model_.addColumn(fmt::format("tF_{}", k), t.releaseSeconds, w.deadline(k), 0, false);
  }
  cmax_ = model_.addColumn("Cmax", 0, w.horizon, 1.0, false);
  // Total finish time / T: the finish column of a freed task, the start of a fixed one (its
  // duration is a constant).
  for (int k = 0; k < T; ++k)
    model_.columns[freed_[k] ? finish_[k] : start_[k]].objective = totalFinishWeight / T;
  for (int k = 0; k < T; ++k)
    if (freed_[k])
      for (int i = 0; i < A; ++i)
        if (assign_[k][i] == kAllowed) {
          const bool preferred =
              !preferredAgent.empty() && preferredAgent[static_cast<std::size_t>(k)] == i;
          assign_[k][i] = model_.addColumn(fmt::format("A_{}_{}", i, k), 0, 1,
                                           preferred ? -changePenaltySeconds : 0.0, true);
        }
}

// The finish of task j as terms plus a constant (a fixed task's is its start plus its
// duration).
double SubproblemMilp::finishTerms(const Windows& w, int j, double sign,
                                   std::vector<std::pair<int, double>>& terms) const {
  if (freed_[j]) {
    terms.push_back({finish_[j], sign});
    return 0.0;
  }
  terms.push_back({start_[j], sign});
  return sign * w.duration(agentOfFixed_[j], j);
}

// Freed tasks: one agent, finish = start + duration, arrival from the start position.
void SubproblemMilp::addFreedTaskRows(const Windows& w) {
  const int A = instance_.numAgents(), T = instance_.numTasks();
  for (int k = 0; k < T; ++k) {
    if (!freed_[k]) continue;
    std::vector<std::pair<int, double>> one, dur = {{finish_[k], 1.0}, {start_[k], -1.0}},
                                             arrive = {{start_[k], 1.0}};
    for (int i = 0; i < A; ++i)
      if (assign_[k][i] >= 0) {
        one.push_back({assign_[k][i], 1.0});
        dur.push_back({assign_[k][i], -w.duration(i, k)});
        arrive.push_back({assign_[k][i], -w.earliest(i, k)});
      }
    model_.addRow(fmt::format("ONE_{}", k), one, 1, 1);
    model_.addRow(fmt::format("DUR_{}", k), dur, 0, 0);
    model_.addRow(fmt::format("ARR_{}", k), arrive, 0, kInf);
  }
}

// Fixed chains: each fixed task after its predecessor on its agent.
void SubproblemMilp::addChainRows(const Windows& w) {
  const int A = instance_.numAgents();
  for (int i = 0; i < A; ++i) {
    const auto& chain = base_[i];
    for (std::size_t p = 0; p < chain.size(); ++p) {
      const int v = chain[p];
      if (p == 0) {
        model_.columns[start_[v]].lower =
            std::max(model_.columns[start_[v]].lower, w.earliest(i, v));
        continue;
      }
      const int u = chain[p - 1];
      model_.addRow(fmt::format("CH_{}_{}", u, v), {{start_[v], 1.0}, {start_[u], -1.0}},
                    w.duration(i, u) + cappedTravelVia(instance_, i, u, v), kInf);
    }
  }
}

// Sequencing on agent i: "before" precedes "after" when the column is 1.
int SubproblemMilp::addSequence(const Windows& w, int i, int before, int after) {
  const int col = model_.addColumn(fmt::format("S_{}_{}_{}", i, before, after), 0, 1, 0, true);
  sequence_.emplace_back(i, before, after, col);
  const double travel = cappedTravelVia(instance_, i, before, after);
  const double m = std::max(0.0, w.deadline(before) + travel - model_.columns[start_[after]].lower);
  std::vector<std::pair<int, double>> terms = {{start_[after], 1.0}};
  const double offset = finishTerms(w, before, -1.0, terms);
  terms.push_back({col, -m});
  // tS_after - F_before - m S >= travel - m, with F_before = terms + |offset|.
  model_.addRow(fmt::format("SQ_{}_{}_{}", i, before, after), terms, travel - m - offset, kInf);
  return col;
}

// Agent i's orders: each freed task it may take against each of its fixed tasks (one order
// when the task is on the agent, consistent along the chain), and each pair of freed tasks.
void SubproblemMilp::addSequencingRows(const Windows& w, int i) {
  const int T = instance_.numTasks();
  std::map<std::tuple<int, int, int>, int> seqCol;
  const auto& chain = base_[i];
  for (int k = 0; k < T; ++k) {
    if (!freed_[k] || assign_[k][i] < 0) continue;
    // Against each fixed task of the agent: exactly one order when k is on the agent.
    for (int j : chain) {
      std::vector<std::pair<int, double>> both;
      if (w.canPrecede(i, j, k)) {
        const int c = addSequence(w, i, j, k);
        seqCol[{i, j, k}] = c;
        both.push_back({c, 1.0});
      }
      if (w.canPrecede(i, k, j)) {
        const int c = addSequence(w, i, k, j);
        seqCol[{i, k, j}] = c;
        both.push_back({c, 1.0});
      }
      both.push_back({assign_[k][i], -1.0});
      model_.addRow(fmt::format("OR_{}_{}_{}", i, j, k), both, 0, 0);
    }
    // Consistency along the chain: after v means after u; before u means before v.
    for (std::size_t p = 1; p < chain.size(); ++p) {
      const int u = chain[p - 1], v = chain[p];
      auto uk = seqCol.find({i, u, k}), vk = seqCol.find({i, v, k});
      if (vk != seqCol.end()) {
        if (uk == seqCol.end())
          model_.columns[vk->second].upper = 0;
        else
          model_.addRow(fmt::format("CU_{}_{}_{}", i, p, k),
                        {{uk->second, 1.0}, {vk->second, -1.0}}, 0, kInf);
      }
      auto ku = seqCol.find({i, k, u}), kv = seqCol.find({i, k, v});
      if (ku != seqCol.end()) {
        if (kv == seqCol.end())
          model_.columns[ku->second].upper = 0;
        else
          model_.addRow(fmt::format("CV_{}_{}_{}", i, p, k),
                        {{kv->second, 1.0}, {ku->second, -1.0}}, 0, kInf);
      }
    }
  }
  // Freed pairs on the agent.
  for (int j = 0; j < T; ++j) {
    if (!freed_[j] || assign_[j][i] < 0) continue;
    for (int k = j + 1; k < T; ++k) {
      if (!freed_[k] || assign_[k][i] < 0) continue;
      const int aj = assign_[j][i], ak = assign_[k][i];
      std::vector<std::pair<int, double>> both;
      for (auto [b, a] : {std::pair{j, k}, std::pair{k, j}})
        if (w.canPrecede(i, b, a)) {
          const int c = addSequence(w, i, b, a);
          both.push_back({c, 1.0});
          model_.addRow(fmt::format("SA_{}_{}_{}", i, b, a), {{c, 1.0}, {aj, -1.0}}, -kInf, 0);
          model_.addRow(fmt::format("SB_{}_{}_{}", i, b, a), {{c, 1.0}, {ak, -1.0}}, -kInf, 0);
        }
      if (both.empty()) {
        model_.addRow(fmt::format("PAIR_{}_{}_{}", i, j, k), {{aj, 1.0}, {ak, 1.0}}, -kInf, 1);
        continue;
      }
      auto atLeast = both;
      atLeast.push_back({aj, -1.0});
      atLeast.push_back({ak, -1.0});
      model_.addRow(fmt::format("SP_{}_{}_{}", i, j, k), atLeast, -1, kInf);
      model_.addRow(fmt::format("SM_{}_{}_{}", i, j, k), both, -kInf, 1);
    }
  }
}

// Order constraints, windows through the bounds, and the makespan.
void SubproblemMilp::addOrderAndMakespanRows(const Windows& w) {
  const Instance& inst = instance_;
  const int T = inst.numTasks();
  for (const OrderConstraint& oc : inst.order()) {
    std::vector<std::pair<int, double>> terms = {{start_[oc.after], 1.0}};
    const double offset = finishTerms(w, oc.before, -1.0, terms);
    model_.addRow(fmt::format("ORD_{}_{}", oc.before, oc.after), terms, oc.waitSeconds - offset,
                  kInf);
  }
  for (int k = 0; k < T; ++k) {
    std::vector<std::pair<int, double>> terms = {{cmax_, 1.0}};
    const double offset = finishTerms(w, k, -1.0, terms);
    model_.addRow(fmt::format("MS_{}", k), terms, -offset, kInf);
    if (!freed_[k])  // a fixed task's own deadline
      model_.columns[start_[k]].upper = std::min(model_.columns[start_[k]].upper,
                                                 w.deadline(k) - w.duration(agentOfFixed_[k], k));
  }
}

// Soft deadlines: a lateness column per task, F_k - L_k <= deadline.
void SubproblemMilp::addLatenessRows(const Windows& w, double lateWeight) {
  const Instance& inst = instance_;
  const int T = inst.numTasks();
  late_.assign(T, -1);
  for (int k = 0; k < T; ++k) {
    late_[k] = model_.addColumn(fmt::format("L_{}", k), 0, kInf, lateWeight, false);
    std::vector<std::pair<int, double>> terms;
    const double offset = finishTerms(w, k, 1.0, terms);
    terms.push_back({late_[k], -1.0});
    // F_k - L_k <= deadline.
    model_.addRow(fmt::format("LATE_{}", k), terms, -kInf, inst.task(k).deadlineSeconds - offset);
  }
}

std::vector<double> SubproblemMilp::valuesOf(const Schedule& s) const {
  const Instance& inst = instance_;
  const int T = inst.numTasks();
  std::vector<double> x(model_.columns.size(), 0.0);
  for (int k = 0; k < T; ++k) {
    const ScheduledTask& t = s.tasks[k];
    if (t.agent < 0) return {};
    if (!freed_[k] && t.agent != agentOfFixed_[k]) return {};
    x[start_[k]] = t.start;
    if (freed_[k]) {
      if (assign_[k][t.agent] < 0) return {};
      x[assign_[k][t.agent]] = 1.0;
      x[finish_[k]] = t.finish;
    }
  }
  x[cmax_] = makespan(s);
  for (int k = 0; k < static_cast<int>(late_.size()); ++k)
    x[late_[k]] = std::max(0.0, s.tasks[k].finish - inst.task(k).deadlineSeconds);
  for (const auto& [i, before, after, col] : sequence_)
    x[col] = s.tasks[before].agent == i && s.tasks[after].agent == i &&
                     s.tasks[before].start < s.tasks[after].start
                 ? 1.0
                 : 0.0;
  // Every pair on one agent needs its sequencing column.
  for (int k = 0; k < T; ++k) {
    if (!freed_[k]) continue;
    const int i = s.tasks[k].agent;
    int needed = 0, have = 0;
    for (int j = 0; j < T; ++j)
      if (j != k && s.tasks[j].agent == i) ++needed;
    for (const auto& [a, before, after, col] : sequence_)
      if (a == i && (before == k || after == k) && x[col] > 0.5) ++have;
    if (have != needed) return {};
  }
  return x;
}

std::vector<std::vector<int>> SubproblemMilp::sequencesFrom(const std::vector<double>& x) const {
  const Instance& inst = instance_;
  const int A = inst.numAgents(), T = inst.numTasks();
  std::vector<std::vector<int>> seqs = base_;
  for (int k = 0; k < T; ++k) {
    if (!freed_[k]) continue;
    int best = -1;
    double value = 0.5;
    for (int i = 0; i < A; ++i)
      if (assign_[k][i] >= 0 && x[assign_[k][i]] > value) value = x[assign_[k][i]], best = i;
    if (best >= 0) seqs[best].push_back(k);
  }
  for (auto& seq : seqs)
    std::stable_sort(seq.begin(), seq.end(),
                     [&](int a, int b) { return x[start_[a]] < x[start_[b]]; });
  return seqs;
}

SubproblemResult solveSubproblem(const Instance& instance,
                                 const std::vector<std::vector<int>>& base,
                                 const std::vector<char>& freed, const SubproblemOptions& options,
                                 const Schedule* start, const std::vector<int>& preferredAgent) {
  const auto t0 = std::chrono::steady_clock::now();
  SubproblemResult result;
  double horizon = 0.0;
  if (start) horizon = 2.0 * makespan(*start) + 1.0;
  // Soft deadlines with the lateness capped: no task may finish later than its deadline or
  // than it does in the start, whichever is later (the windows then prune the model).
  std::vector<double> latestFinish;
  if (options.lateWeight > 0 && options.capLateness && start)
    for (int k = 0; k < instance.numTasks(); ++k)
      latestFinish.push_back(
          std::max(instance.task(k).deadlineSeconds, start->tasks[k].finish + 1e-6));
  if (options.engine == SubproblemEngine::CpSat) {
    CpSatSubproblem cp;
    cp.base = base;
    cp.latestFinish = std::move(latestFinish);
    cp.lateWeight = options.lateWeight;
    cp.probing = options.probing;
    if (cp.lateWeight > 0 && cp.latestFinish.empty())
      cp.latestFinish.assign(static_cast<std::size_t>(instance.numTasks()),
                             horizon > 0 ? horizon : onTimeHorizon(instance));
    SolverOptions so;
    so.timeLimitSeconds = std::max(0.01, options.timeLimitSeconds);
    so.seed = options.seed;
    so.threads = 1;
    so.workLimit = options.workLimit;
    const MilpScheduleResult r = solveCpSatSubproblem(instance, cp, so, start);
    result.status = r.solve.status;
    result.message = r.solve.message;
    result.numColumns = r.numColumns;
    result.numRows = r.numRows;
    result.numIntegers = r.numIntegers;
    if (r.schedule) {
      result.schedule = r.schedule;
      result.sequences = agentSequences(*r.schedule, instance.numAgents());
      result.objective = makespan(*r.schedule);
    }
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }
  const SubproblemMilp milp(instance, base, freed, preferredAgent, options.changePenaltySeconds,
                            options.totalFinishWeight, options.lateWeight, horizon,
                            std::move(latestFinish));
  result.numColumns = static_cast<int>(milp.model().columns.size());
  result.numRows = static_cast<int>(milp.model().rows.size());
  result.numIntegers = milp.model().numIntegers();
  if (milp.trivialInfeasible()) {
    result.status = SolveStatus::Infeasible;
    result.message = milp.infeasibility();
    return result;
  }
  MilpStart mipStart;
  if (start) {
    const std::vector<double> x = milp.valuesOf(*start);
    for (std::size_t c = 0; c < x.size(); ++c) mipStart.push_back({static_cast<int>(c), x[c]});
  }
  SolverOptions so;
  so.timeLimitSeconds = std::max(0.01, options.timeLimitSeconds);
  so.nodeLimit = options.nodeLimit;
  so.seed = options.seed;
  so.threads = 1;
  so.preprocess = false;
  // Cuts cost more than they give on these small models (measured: about twice the LNS
  // iterations per second with -cuts off, the same or better makespans).
  so.cbcArguments = {"-cuts", "off"};
  const auto solver = makeSolver("cbc", options.isolate);
  const SolveResult r = solver->solve(milp.model(), so, mipStart.empty() ? nullptr : &mipStart);
  result.status = r.status;
  result.nodes = r.nodes;
  result.message = r.message;
  if (!r.solution.empty()) {
    result.objective = r.solution[static_cast<std::size_t>(milp.makespanColumn())];
    result.sequences = milp.sequencesFrom(r.solution);
    const TimingResult timed = timeSequences(instance, result.sequences, OrderHandling::Respect);
    if (timed.complete)
      result.schedule = timed.schedule;
    else
      result.message = timed.problem;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace headstart

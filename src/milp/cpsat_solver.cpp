// CP-SAT as an engine (`--solver cpsat`): a scheduling model of its own, not the MILP.
//
// The model, in CP-SAT's integer time units (1/scale seconds, scale the largest of 10^4 ..
// 10^0 that keeps the horizon under 2e9 units):
//   - per task k: start_k, end_k; per (agent i, task k) that i can do and, with hard
//     deadlines, can finish in k's window from its start: a presence literal x_ik, with
//     x_ik => end_k = start_k + d_ik; exactly one x_ik per task;
//   - per agent a circuit over its depot (node 0) and its tasks: an arc literal per pair the
//     windows allow (j -> k is left out where j's earliest finish plus the way to k and k's
//     duration passes k's deadline, or where k must come before j), arc => start_k >=
//     end_j + travel_ijk, depot -> k => start_k >= travel from i's start, the self-loop of k
//     is not x_ik, the depot's self-loop is an idle agent;
//   - releases and deadlines as domains, order constraints start_b >= end_a + wait;
//   - objectives: makespan (C >= end_k), total completion (sum end_k), on-time (a literal
//     late_k per task, not late_k => end_k <= deadline; W * sum late_k + C with W above
//     any makespan, as the MILP's).
// Rounding: durations, travel, releases and waits are rounded up to the unit, deadlines down,
// so any integer schedule of the model is a real schedule too. The solution's assignment and
// per-agent order are then timed again by headstart's timing engine (in seconds) and checked
// by the validator: the returned schedule never depends on the rounding, and is never later
// than CP-SAT's. Where every number is a whole count of units the model is exact and its
// proofs are proofs; elsewhere the rounded model is a restriction, so its bound is lowered by
// what the rounding can add along one chain ((2 T + 1) units) and its "infeasible" is
// reported as no schedule found, not as a proof.
//
// The model is written as protobuf bytes here (the few messages and fields it needs, by
// their numbers in OR-Tools 9.15's cp_model.proto and sat_parameters.proto) and solved by
// headstart's worker program (src/workers/cpsat_worker.cpp, `headstart-cpsat`), which loads
// libortools in a process of its own.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"
#include "solvers.hpp"
#include "worker_process.hpp"

#ifndef HEADSTART_CPSAT_WORKER_BUILD
#define HEADSTART_CPSAT_WORKER_BUILD ""
#endif
#ifndef HEADSTART_WORKER_INSTALL_DIR
#define HEADSTART_WORKER_INSTALL_DIR ""
#endif

namespace headstart {

namespace {

using Clock = std::chrono::steady_clock;

// ---- protobuf wire format: just what the model, the parameters and the response need ----

class Proto {
 public:
  void varint(uint64_t v) {
    while (v >= 0x80) {
      bytes_.push_back(static_cast<char>((v & 0x7f) | 0x80));
      v >>= 7;
    }
    bytes_.push_back(static_cast<char>(v));
  }
  void tag(int field, int wire) { varint((static_cast<uint64_t>(field) << 3) | wire); }
  void int64(int field, int64_t v) {
    tag(field, 0);
    varint(static_cast<uint64_t>(v));
  }
  void boolean(int field, bool v) { int64(field, v ? 1 : 0); }
  void real(int field, double v) {
    tag(field, 1);
    char b[8];
    std::memcpy(b, &v, 8);
    bytes_.append(b, 8);
  }
  void packed(int field, const std::vector<int64_t>& values) {
    if (values.empty()) return;
    Proto inner;
    for (const int64_t v : values) inner.varint(static_cast<uint64_t>(v));
    message(field, inner);
  }
  void message(int field, const Proto& inner) {
    tag(field, 2);
    varint(inner.bytes_.size());
    bytes_ += inner.bytes_;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Field numbers (OR-Tools 9.15).
namespace pb {
constexpr int kModelVariables = 2, kModelConstraints = 3, kModelObjective = 4, kModelHint = 6;
constexpr int kVarDomain = 2;
constexpr int kCtEnforcement = 2, kCtLinear = 12, kCtCircuit = 15, kCtExactlyOne = 29;
constexpr int kLinVars = 1, kLinCoeffs = 2, kLinDomain = 3;
constexpr int kBoolLiterals = 1;
constexpr int kCircuitTails = 3, kCircuitHeads = 4, kCircuitLiterals = 5;
constexpr int kObjVars = 1, kObjCoeffs = 4, kObjDomain = 5;
constexpr int kHintVars = 1, kHintValues = 2;
constexpr int kParamMaxTime = 36, kParamSeed = 31, kParamLog = 41, kParamLogToStdout = 186;
constexpr int kParamWorkers = 206, kParamRelativeGap = 160, kParamProbingLevel = 110;
constexpr int kParamDeterministicTime = 67;  // max_deterministic_time
constexpr int kRespStatus = 1, kRespSolution = 2, kRespObjective = 3, kRespBound = 4;
constexpr int kRespInfo = 20, kRespWallTime = 15;
}  // namespace pb

constexpr int64_t kInt64Max = std::numeric_limits<int64_t>::max() / 4;

// The response's fields headstart reads.
struct Response {
  int status = 0;  // 0 unknown, 1 model invalid, 2 feasible, 3 infeasible, 4 optimal
  std::vector<int64_t> solution;
  double objective = 0.0, bound = 0.0, wallTime = 0.0;
  std::string info;
};

bool readVarint(const std::string& b, std::size_t& at, uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 64 && at < b.size(); shift += 7) {
    const auto byte = static_cast<unsigned char>(b[at++]);
    v |= static_cast<uint64_t>(byte & 0x7f) << shift;
    if (!(byte & 0x80)) return true;
  }
  return false;
}

std::optional<Response> parseResponse(const std::string& b) {
  Response r;
  std::size_t at = 0;
  while (at < b.size()) {
    uint64_t key = 0;
    if (!readVarint(b, at, key)) return std::nullopt;
    const int field = static_cast<int>(key >> 3), wire = static_cast<int>(key & 7);
    uint64_t v = 0;
    if (wire == 0) {
      if (!readVarint(b, at, v)) return std::nullopt;
      if (field == pb::kRespStatus) r.status = static_cast<int>(v);
      if (field == pb::kRespSolution) r.solution.push_back(static_cast<int64_t>(v));
    } else if (wire == 1) {
      if (at + 8 > b.size()) return std::nullopt;
      double d = 0.0;
      std::memcpy(&d, b.data() + at, 8);
      at += 8;
      if (field == pb::kRespObjective) r.objective = d;
      if (field == pb::kRespBound) r.bound = d;
      if (field == pb::kRespWallTime) r.wallTime = d;
    } else if (wire == 2) {
      if (!readVarint(b, at, v) || at + v > b.size()) return std::nullopt;
      const std::size_t end = at + static_cast<std::size_t>(v);
      if (field == pb::kRespSolution) {
        while (at < end) {
          uint64_t x = 0;
          if (!readVarint(b, at, x)) return std::nullopt;
          r.solution.push_back(static_cast<int64_t>(x));
        }
      } else if (field == pb::kRespInfo) {
        r.info = b.substr(at, end - at);
      }
      at = end;
    } else if (wire == 5) {
      at += 4;
    } else {
      return std::nullopt;
    }
  }
  return r;
}

// ---- the scheduling model ----

int64_t negated(int64_t literal) {
  return -literal - 1;
}

class CpModel {
 public:
  int64_t variable(int64_t lo, int64_t hi) {
    Proto v;
    v.packed(pb::kVarDomain, {lo, hi});
    model_.message(pb::kModelVariables, v);
    return numVariables_++;
  }
  int64_t boolean() { return variable(0, 1); }
  /// lo <= sum coeffs * vars <= hi, where every enforcement literal holds.
  void linear(const std::vector<int64_t>& vars, const std::vector<int64_t>& coeffs, int64_t lo,
              int64_t hi, const std::vector<int64_t>& enforcement = {}) {
    Proto lin, ct;
    lin.packed(pb::kLinVars, vars);
    lin.packed(pb::kLinCoeffs, coeffs);
    lin.packed(pb::kLinDomain, {lo, hi});
    ct.packed(pb::kCtEnforcement, enforcement);
    ct.message(pb::kCtLinear, lin);
    model_.message(pb::kModelConstraints, ct);
    ++numConstraints_;
  }
  void exactlyOne(const std::vector<int64_t>& literals) {
    Proto arg, ct;
    arg.packed(pb::kBoolLiterals, literals);
    ct.message(pb::kCtExactlyOne, arg);
    model_.message(pb::kModelConstraints, ct);
    ++numConstraints_;
  }
  void circuit(const std::vector<int64_t>& tails, const std::vector<int64_t>& heads,
               const std::vector<int64_t>& literals) {
    Proto c, ct;
    c.packed(pb::kCircuitTails, tails);
    c.packed(pb::kCircuitHeads, heads);
    c.packed(pb::kCircuitLiterals, literals);
    ct.message(pb::kCtCircuit, c);
    model_.message(pb::kModelConstraints, ct);
    ++numConstraints_;
  }
  void objective(const std::vector<int64_t>& vars, const std::vector<int64_t>& coeffs,
                 int64_t upper = kInt64Max) {
    Proto o;
    o.packed(pb::kObjVars, vars);
    o.packed(pb::kObjCoeffs, coeffs);
    if (upper < kInt64Max) o.packed(pb::kObjDomain, {-kInt64Max, upper});
    model_.message(pb::kModelObjective, o);
  }
  void hint(const std::vector<int64_t>& vars, const std::vector<int64_t>& values) {
    Proto h;
    h.packed(pb::kHintVars, vars);
    h.packed(pb::kHintValues, values);
    model_.message(pb::kModelHint, h);
  }
  const std::string& bytes() const { return model_.bytes(); }
  int64_t numVariables() const { return numVariables_; }
  int numConstraints() const { return numConstraints_; }

 private:
  Proto model_;
  int64_t numVariables_ = 0;
  int numConstraints_ = 0;
};

// Times in units of 1/scale seconds, rounded the safe way.
struct Units {
  double scale = 1.0;
  bool exact = true;  ///< every number so far was a whole count of units
  int64_t up(double seconds) {
    const double x = seconds * scale, r = std::round(x);
    if (std::abs(x - r) <= 1e-6) return static_cast<int64_t>(r);
    exact = false;
    return static_cast<int64_t>(std::ceil(x));
  }
  int64_t down(double seconds) {
    const double x = seconds * scale, r = std::round(x);
    if (std::abs(x - r) <= 1e-6) return static_cast<int64_t>(r);
    exact = false;
    return static_cast<int64_t>(std::floor(x));
  }
};

struct Arc {
  int agent = -1, from = -1, to = -1;  ///< task indices; -1 is the agent's start (depot)
  int64_t literal = -1;
};

struct Built {
  CpModel model;
  Units units;
  int64_t horizon = 0;  ///< units
  int64_t lateWeight = 0;
  double lateWeightSeconds = 0.0;
  std::vector<int64_t> start, end, late;
  int64_t makespan = -1;
  /// presence[i * T + k]: x_ik, or -1 where agent i cannot take task k.
  std::vector<int64_t> presence;
  std::vector<Arc> arcs;
  /// Per agent the depot's self-loop (the agent idle), and the arcs back to the depot
  /// (to = -1): with them a full start hints every variable.
  std::vector<int64_t> idle;
  std::vector<Arc> returns;
  std::string infeasible;  ///< a task no agent can take in its window
  int numPresence = 0;
  /// Sub-problems with soft deadlines: per task its lateness in units, and its weight.
  std::vector<int64_t> lateness;
  int64_t latenessWeight = 0;
  bool overCap = false;  ///< built for counting only, and stopped at its cap
};

// `variableCap` > 0: the building stops once the model has more variables than that (for
// counting; the model is then incomplete and b.overCap says so).
Built buildModel(const Instance& inst, MilpObjective objective,
                 const CpSatSubproblem* sub = nullptr, int64_t variableCap = 0) {
  Built b;
  const int A = inst.numAgents(), T = inst.numTasks();
  const bool softDeadlines = objective == MilpObjective::OnTime;
  // A sub-problem: the fixed tasks stay on their agent, in their order; with soft deadlines
  // no task finishes past its latest finish, and lateness is priced.
  std::vector<int> fixedAgent(T, -1), nextFixed(T, -2), firstFixed(A, -1), lastFixed(A, -1);
  if (sub) {
    for (int i = 0; i < A && i < static_cast<int>(sub->base.size()); ++i) {
      const auto& seq = sub->base[i];
      for (std::size_t p = 0; p < seq.size(); ++p) {
        fixedAgent[seq[p]] = i;
        nextFixed[seq[p]] = p + 1 < seq.size() ? seq[p + 1] : -1;
      }
      if (!seq.empty()) firstFixed[i] = seq.front(), lastFixed[i] = seq.back();
    }
  }
  const bool softLateness = sub && sub->lateWeight > 0;
  const double horizonSeconds = std::max(onTimeHorizon(inst), inst.latestDeadline());
  b.units.scale = 1.0;
  for (double s = 1e4; s >= 1.0; s /= 10.0)
    if (horizonSeconds * s <= 2e9) {
      b.units.scale = s;
      break;
    }
  Units& u = b.units;
  b.horizon = u.down(horizonSeconds);
  std::vector<int64_t> release(T), deadline(T);
  std::vector<int64_t> dur(static_cast<std::size_t>(A) * T, -1),
      fromStart(static_cast<std::size_t>(A) * T, -1);
  for (int k = 0; k < T; ++k) {
    release[k] = u.up(inst.task(k).releaseSeconds);
    deadline[k] =
        softDeadlines ? b.horizon : std::min(b.horizon, u.down(inst.task(k).deadlineSeconds));
    // A soft latest finish is rounded up, with room for what rounding adds along a chain, so
    // that the start it came from still fits (the validator judges the timed schedule).
    if (softLateness)
      deadline[k] = sub->latestFinish.empty()
                        ? b.horizon
                        : std::min(b.horizon, u.up(sub->latestFinish[k]) + 2 * T + 1);
  }
  b.presence.assign(static_cast<std::size_t>(A) * T, -1);
  for (int k = 0; k < T; ++k) {
    b.start.push_back(b.model.variable(release[k], b.horizon));
    b.end.push_back(b.model.variable(release[k], deadline[k]));
  }
  // Who can take each task in its window.
  for (int i = 0; i < A; ++i)
    for (int k = 0; k < T; ++k) {
      if (!inst.canDo(i, k)) continue;
      if (fixedAgent[k] >= 0 && fixedAgent[k] != i) continue;
      const double in = inst.travelFromStart(i, k);
      if (!std::isfinite(in)) continue;
      const std::size_t c = static_cast<std::size_t>(i) * T + k;
      dur[c] = u.up(inst.duration(i, k));
      fromStart[c] = u.up(in);
      if (fixedAgent[k] < 0 && std::max(release[k], fromStart[c]) + dur[c] > deadline[k]) continue;
      b.presence[c] = b.model.boolean();
      ++b.numPresence;
    }
  for (int k = 0; k < T && b.infeasible.empty(); ++k) {
    std::vector<int64_t> xs;
    for (int i = 0; i < A; ++i)
      if (const int64_t x = b.presence[static_cast<std::size_t>(i) * T + k]; x >= 0)
        xs.push_back(x);
    if (xs.empty()) {
      b.infeasible = fmt::format("no agent can do task {} within its window", inst.task(k).id);
      return b;
    }
    b.model.exactlyOne(xs);
  }
  // Order: which task must precede which (direct constraints), for pruning arcs.
  std::vector<std::vector<char>> before;
  if (T <= 2000) {
    before.assign(T, std::vector<char>(T, 0));
    for (const OrderConstraint& oc : inst.order()) before[oc.before][oc.after] = 1;
  }
  for (const OrderConstraint& oc : inst.order())
    b.model.linear({b.start[oc.after], b.end[oc.before]}, {1, -1}, u.up(oc.waitSeconds), kInt64Max);
  // The fixed tasks in their order (tasks may come between them).
  for (int k = 0; k < T; ++k)
    if (nextFixed[k] >= 0) b.model.linear({b.start[nextFixed[k]], b.end[k]}, {1, -1}, 0, kInt64Max);
  const auto over = [&] { return variableCap > 0 && b.model.numVariables() > variableCap; };
  for (int i = 0; i < A; ++i) {
    if (over()) {
      b.overCap = true;
      return b;
    }
    std::vector<int> tasks;
    for (int k = 0; k < T; ++k)
      if (b.presence[static_cast<std::size_t>(i) * T + k] >= 0) tasks.push_back(k);
    std::vector<int64_t> tails, heads, lits;
    const auto node = [&](int idx) { return static_cast<int64_t>(idx + 1); };
    // The depot's self-loop: the agent stays idle.
    b.idle.push_back(b.model.boolean());
    tails.push_back(0), heads.push_back(0), lits.push_back(b.idle.back());
    for (std::size_t a = 0; a < tasks.size(); ++a) {
      const int k = tasks[a];
      const std::size_t c = static_cast<std::size_t>(i) * T + k;
      const int64_t x = b.presence[c];
      b.model.linear({b.end[k], b.start[k]}, {1, -1}, dur[c], dur[c], {x});
      tails.push_back(node(static_cast<int>(a))), heads.push_back(node(static_cast<int>(a)));
      lits.push_back(negated(x));
      // A fixed task leaves the depot only as its agent's first, returns only as its last.
      if (fixedAgent[k] < 0 || firstFixed[i] == k) {
        const int64_t in = b.model.boolean();
        tails.push_back(0), heads.push_back(node(static_cast<int>(a))), lits.push_back(in);
        b.model.linear({b.start[k]}, {1}, fromStart[c], kInt64Max, {in});
        b.arcs.push_back({i, -1, k, in});
      }
      if (fixedAgent[k] < 0 || lastFixed[i] == k) {
        const int64_t out = b.model.boolean();
        tails.push_back(node(static_cast<int>(a))), heads.push_back(0), lits.push_back(out);
        b.returns.push_back({i, k, -1, out});
      }
    }
    for (std::size_t a = 0; a < tasks.size() && !over(); ++a) {
      const int j = tasks[a];
      const std::size_t cj = static_cast<std::size_t>(i) * T + j;
      const int64_t earliestFinishJ = std::max(release[j], fromStart[cj]) + dur[cj];
      for (std::size_t z = 0; z < tasks.size(); ++z) {
        if (z == a) continue;
        const int k = tasks[z];
        if (!before.empty() && before[k][j]) continue;
        // Between two fixed tasks only the step from one to the next in the base order.
        if (fixedAgent[j] >= 0 && fixedAgent[k] >= 0 && nextFixed[j] != k) continue;
        const double t = inst.travelBetween(i, j, k);
        if (!std::isfinite(t)) continue;
        const std::size_t ck = static_cast<std::size_t>(i) * T + k;
        const int64_t travel = u.up(t);
        if (std::max(earliestFinishJ + travel, release[k]) + dur[ck] > deadline[k]) continue;
        const int64_t l = b.model.boolean();
        tails.push_back(node(static_cast<int>(a))), heads.push_back(node(static_cast<int>(z)));
        lits.push_back(l);
        b.model.linear({b.start[k], b.end[j]}, {1, -1}, travel, kInt64Max, {l});
        b.arcs.push_back({i, j, k, l});
      }
    }
    b.model.circuit(tails, heads, lits);
  }
  if (over()) {
    b.overCap = true;
    return b;
  }
  if (objective == MilpObjective::TotalCompletion) {
    b.model.objective(b.end, std::vector<int64_t>(T, 1));
    return b;
  }
  b.makespan = b.model.variable(0, b.horizon);
  for (int k = 0; k < T; ++k) b.model.linear({b.makespan, b.end[k]}, {1, -1}, 0, kInt64Max);
  if (softLateness) {
    // lateWeight x the total lateness (in units, against the deadlines rounded down: never
    // less than the real lateness) plus the makespan.
    b.latenessWeight = std::max<int64_t>(1, std::llround(sub->lateWeight));
    std::vector<int64_t> vars{b.makespan}, coeffs{1};
    for (int k = 0; k < T; ++k) {
      const int64_t due = u.down(inst.task(k).deadlineSeconds);
      const int64_t l = b.model.variable(0, std::max<int64_t>(0, deadline[k] - due));
      b.lateness.push_back(l);
      b.model.linear({l, b.end[k]}, {1, -1}, -due, kInt64Max);
      vars.push_back(l);
      coeffs.push_back(b.latenessWeight);
    }
    b.model.objective(vars, coeffs);
    return b;
  }
  if (objective == MilpObjective::Makespan) {
    b.model.objective({b.makespan}, {1});
    return b;
  }
  // On time: soft deadlines, each late task weighing more than any makespan.
  b.lateWeight = b.horizon + 1;
  b.lateWeightSeconds = onTimeHorizon(inst) + 1.0;
  std::vector<int64_t> vars{b.makespan}, coeffs{1};
  for (int k = 0; k < T; ++k) {
    const int64_t late = b.model.boolean();
    b.late.push_back(late);
    b.model.linear({b.end[k]}, {1}, -kInt64Max, u.down(inst.task(k).deadlineSeconds),
                   {negated(late)});
    vars.push_back(late);
    coeffs.push_back(b.lateWeight);
  }
  b.model.objective(vars, coeffs);
  return b;
}

// The start's values as a hint: the assignment (every x_ik), and with a full start the arcs,
// the times (timed again in the model's units, so that the hint is consistent with its
// rounding) and the objective's variables. A start whose orders wait on each other in a cycle
// gives its assignment only.
int addHint(const Instance& inst, Built& b, const Schedule& s, WarmStartMode mode) {
  const int A = inst.numAgents(), T = inst.numTasks();
  if (static_cast<int>(s.tasks.size()) != T) return 0;
  std::vector<int64_t> vars, values;
  for (int k = 0; k < T; ++k)
    for (int i = 0; i < A; ++i)
      if (const int64_t x = b.presence[static_cast<std::size_t>(i) * T + k]; x >= 0) {
        vars.push_back(x);
        values.push_back(s.tasks[k].agent == i ? 1 : 0);
      }
  if (mode == WarmStartMode::Full) {
    const auto seqs = agentSequences(s, A);
    std::vector<int> prev(T, -2);  // -1: first of its agent
    for (const auto& seq : seqs)
      for (std::size_t p = 0; p < seq.size(); ++p) prev[seq[p]] = p == 0 ? -1 : seq[p - 1];
    Units& u = b.units;
    std::vector<int64_t> st(T, 0), en(T, 0);
    bool stable = false;
    for (int pass = 0; pass <= T + 1 && !stable; ++pass) {
      stable = true;
      for (int k = 0; k < T; ++k) {
        const int i = s.tasks[k].agent;
        if (i < 0 || prev[k] == -2) return 0;
        int64_t t = u.up(inst.task(k).releaseSeconds);
        if (prev[k] == -1)
          t = std::max(t, u.up(inst.travelFromStart(i, k)));
        else
          t = std::max(t, en[prev[k]] + u.up(inst.travelBetween(i, prev[k], k)));
        for (const int o : inst.incomingOrder(k)) {
          const OrderConstraint& oc = inst.order()[o];
          t = std::max(t, en[oc.before] + u.up(oc.waitSeconds));
        }
        const int64_t e = t + u.up(inst.duration(i, k));
        if (t != st[k] || e != en[k]) stable = false;
        st[k] = t, en[k] = e;
      }
    }
    if (stable) {
      for (const Arc& arc : b.arcs) {
        const bool used = s.tasks[arc.to].agent == arc.agent && prev[arc.to] == arc.from;
        vars.push_back(arc.literal);
        values.push_back(used ? 1 : 0);
      }
      for (const Arc& arc : b.returns) {
        const auto& seq = seqs[static_cast<std::size_t>(arc.agent)];
        vars.push_back(arc.literal);
        values.push_back(!seq.empty() && seq.back() == arc.from ? 1 : 0);
      }
      for (std::size_t i = 0; i < b.idle.size(); ++i) {
        vars.push_back(b.idle[i]);
        values.push_back(seqs[i].empty() ? 1 : 0);
      }
      int64_t cmax = 0;
      for (int k = 0; k < T; ++k) {
        vars.push_back(b.start[k]), values.push_back(st[k]);
        vars.push_back(b.end[k]), values.push_back(en[k]);
        cmax = std::max(cmax, en[k]);
        if (!b.late.empty()) {
          const bool late = en[k] > u.down(inst.task(k).deadlineSeconds);
          vars.push_back(b.late[k]), values.push_back(late ? 1 : 0);
        }
        if (!b.lateness.empty())
          vars.push_back(b.lateness[k]),
              values.push_back(std::max<int64_t>(0, en[k] - u.down(inst.task(k).deadlineSeconds)));
      }
      if (b.makespan >= 0) vars.push_back(b.makespan), values.push_back(cmax);
    }
  }
  b.model.hint(vars, values);
  return static_cast<int>(vars.size());
}

// `probing` false: no probing in presolve (sub-problems: on a 20 x 100 one with every task
// free CP-SAT's probing took 5.5 s of the 7.7 s before it took its complete hint).
std::string parameters(const SolverOptions& o, double seconds, bool probing = true) {
  Proto p;
  if (!probing) p.int64(pb::kParamProbingLevel, 0);
  p.real(pb::kParamMaxTime, std::max(0.01, seconds));
  // A work limit: CP-SAT's deterministic time, on one worker (several race, and which wins
  // depends on timing).
  if (o.workLimit > 0) p.real(pb::kParamDeterministicTime, o.workLimit);
  p.int64(pb::kParamWorkers, o.workLimit > 0 ? 1 : std::max(1, o.threads));
  p.int64(pb::kParamSeed, o.seed);
  p.boolean(pb::kParamLog, true);  // the incumbents come off the log
  p.boolean(pb::kParamLogToStdout, true);
  if (o.relativeGap > 0) p.real(pb::kParamRelativeGap, o.relativeGap);
  return p.bytes();
}

// Looked up at each solve (a few file checks): HEADSTART_CPSAT_WORKER may change.
detail::WorkerLocation locate() {
  return detail::locateWorker(
      "HEADSTART_CPSAT_WORKER", "headstart-cpsat", HEADSTART_CPSAT_WORKER_BUILD,
      HEADSTART_WORKER_INSTALL_DIR,
      "--solver cpsat needs OR-Tools' CP-SAT, which this build left out",
      "run make deps (it fetches the ortools wheel pinned in deps/engines.txt into "
      "deps/engines/ortools) and build again, or set HEADSTART_CPSAT_WORKER to a "
      "headstart-cpsat program");
}

// False, with the error in `r`, where the worker is missing; InputError where the instance
// has no travel data.
bool workerReady(const detail::WorkerLocation& setup, const Instance& instance, SolveResult& r) {
  if (!setup.problem.empty()) {
    r.status = SolveStatus::Error;
    r.message = setup.problem;
    return false;
  }
  if (!instance.hasTravel())
    throw InputError("travel: missing: CP-SAT needs travel data (run `headstart plan` first)");
  return true;
}

// The objective in seconds from CP-SAT's integer one.
double objectiveSeconds(const Built& b, double value) {
  if (b.lateWeight > 0) {
    const double late = std::floor((value + 0.5) / static_cast<double>(b.lateWeight));
    return late * b.lateWeightSeconds +
           (value - late * static_cast<double>(b.lateWeight)) / b.units.scale;
  }
  return value / b.units.scale;
}

// A valid lower bound in seconds from CP-SAT's bound on the rounded model.
double boundSeconds(const Built& b, double value, int numTasks) {
  if (!std::isfinite(value)) return -kInf;
  if (b.units.exact) return objectiveSeconds(b, value);
  if (b.lateWeight > 0) return -kInf;  // the count of late tasks is not bounded by a restriction
  // Along one chain of the makespan; every task's for the total completion.
  const double chain = 2.0 * numTasks + 1.0;
  const double rounding = b.makespan < 0 ? numTasks * chain : chain;
  return std::max(0.0, (value - rounding) / b.units.scale);
}

struct WorkerRun {
  std::vector<IncumbentEvent> trajectory;  ///< from the log, on the worker's clock
  std::string response;
  std::string errorText;
  bool killed = false, interrupted = false, callbackAsked = false, killedForSignal = false;
  int waitStatus = 0;
  double seconds = 0.0;  ///< from the worker's start to its end
  std::string spawnProblem;
};

// Starts the worker, sends it the model and the parameters, and watches it to its end; the
// run's clock (its trajectory, its time limit) starts with the worker, as a MILP solver's does.
WorkerRun runWorker(const std::string& worker, const Built& b, const std::string& params,
                    const SolverOptions& o, int numTasks) {
  WorkerRun run;
  detail::Worker w;
  std::vector<std::string> args{worker};
  if (o.logLevel > 0) args.push_back("--log");
  const auto t0 = Clock::now();
  if (const std::string why = detail::spawn(w, args, o.logLevel > 0); !why.empty()) {
    run.spawnProblem = why;
    return run;
  }
  std::string request;
  for (const std::string* bytes : {&b.model.bytes(), &params}) {
    const auto n = static_cast<uint32_t>(bytes->size());
    request.append(reinterpret_cast<const char*>(&n), 4);
    request += *bytes;
  }
  (void)detail::sendAll(w.input, request.data(), request.size());
  ::close(w.input);
  w.input = -1;
  request = std::string();
  detail::WorkerWatch watch(w, o, t0);
  ProgressEvent& last = watch.last;
  watch.run([&](uint32_t kind, const std::string& p) {
    if ((kind == 1 || kind == 2) && p.size() >= 24) {
      const std::vector<double> v = detail::readDoubles(p, 0);
      const double bound = boundSeconds(b, v[2], numTasks);
      if (std::isfinite(bound)) last.bound = std::max(last.bound, bound);
      if (kind == 2) return;
      const double objective = objectiveSeconds(b, v[1]);
      if (!run.trajectory.empty() && objective >= run.trajectory.back().objective - 1e-9) return;
      run.trajectory.push_back({watch.elapsed(), objective, last.bound});
      last.objective = objective;
      if (o.onIncumbent && !run.callbackAsked && !o.onIncumbent(run.trajectory.back())) {
        run.callbackAsked = true;
        watch.askStop();
      }
    } else if (kind == 3) {
      run.response = p;
    }
  });
  run.killed = watch.killed;
  run.killedForSignal = watch.killedForSignal;
  run.interrupted = watch.interrupted;
  run.errorText = std::move(watch.errorText);
  run.waitStatus = watch.waitStatus;
  run.seconds = watch.elapsed();
  return run;
}

// False, with the error in `r`, where the worker could not be started.
bool spawned(const WorkerRun& run, SolveResult& r) {
  if (run.spawnProblem.empty()) return true;
  r.status = SolveStatus::Error;
  r.message = "cannot start the CP-SAT worker: " + run.spawnProblem;
  return false;
}

std::optional<Response> responseOf(const WorkerRun& run) {
  return run.response.empty() ? std::nullopt : parseResponse(run.response);
}

// The solution's assignment and per-agent order, timed by the engine.
std::optional<Schedule> scheduleFrom(const Instance& inst, const Built& b,
                                     const std::vector<int64_t>& x, std::string& problem) {
  const int A = inst.numAgents(), T = inst.numTasks();
  std::vector<std::vector<int>> seqs(A);
  for (int k = 0; k < T; ++k) {
    int agent = -1;
    for (int i = 0; i < A && agent < 0; ++i) {
      const int64_t v = b.presence[static_cast<std::size_t>(i) * T + k];
      if (v >= 0 && x[static_cast<std::size_t>(v)] == 1) agent = i;
    }
    if (agent < 0) {
      problem = fmt::format("CP-SAT's solution assigns task {} to no agent", inst.task(k).id);
      return std::nullopt;
    }
    seqs[agent].push_back(k);
  }
  for (auto& seq : seqs)
    std::sort(seq.begin(), seq.end(), [&](int p, int q) {
      const auto sp = x[static_cast<std::size_t>(b.start[p])],
                 sq = x[static_cast<std::size_t>(b.start[q])];
      return sp != sq ? sp < sq : p < q;
    });
  TimingResult timed = timeSequences(inst, seqs, OrderHandling::Respect);
  if (!timed.complete) {
    problem = "CP-SAT's order could not be timed: " + timed.problem;
    return std::nullopt;
  }
  return std::move(timed.schedule);
}

double scheduleObjective(const Instance& inst, const Built& b, const Schedule& s,
                         MilpObjective objective) {
  if (objective == MilpObjective::TotalCompletion) return totalFinish(s);
  if (objective == MilpObjective::Makespan) return makespan(s);
  int late = 0;
  for (int k = 0; k < inst.numTasks(); ++k)
    late += s.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-9;
  return late * b.lateWeightSeconds + makespan(s);
}

}  // namespace

long long cpsatModelVariables(const Instance& instance, long long cap) {
  if (!instance.hasTravel()) return cap + 1;
  const Built b = buildModel(instance, MilpObjective::Makespan, nullptr, cap);
  return b.overCap ? cap + 1 : static_cast<long long>(b.model.numVariables());
}

std::string cpsatWorkerPath() {
  return locate().path;
}

std::string cpsatUnavailable() {
  return locate().problem;
}

std::string cpsatVersion() {
  static std::once_flag once;
  static std::string version;
  std::call_once(once, [] { version = detail::workerVersion(locate().path); });
  return version;
}

MilpScheduleResult solveSchedulingCpSat(const Instance& instance, const MilpSolveOptions& options,
                                        const WarmStart* start) {
  const auto t0 = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  MilpScheduleResult out;
  SolveResult& r = out.solve;
  const SolverOptions& o = options.solverOptions;
  out.timeLimitSeconds = o.timeLimitSeconds;
  const detail::WorkerLocation setup = locate();
  if (!workerReady(setup, instance, r)) return out;
  if (!options.assignmentRows.empty() || !options.assignmentHints.empty() || !o.branching.empty()) {
    r.status = SolveStatus::Error;
    r.message = "CP-SAT takes no branching hints or assignment rows (they are the MILP's)";
    return out;
  }
  if (options.objective != MilpObjective::OnTime)
    if (const std::string why = boundPropagationInfeasibility(instance); !why.empty()) {
      r.status = SolveStatus::Infeasible;
      r.message = "bound propagation: " + why;
      return out;
    }
  Built b = buildModel(instance, options.objective);
  out.numColumns = static_cast<int>(b.model.numVariables());
  out.numRows = b.model.numConstraints();
  out.numIntegers = out.numColumns;
  if (!b.infeasible.empty()) {
    r.status = b.units.exact ? SolveStatus::Infeasible : SolveStatus::NoSolution;
    r.message = "CP-SAT's model: " + b.infeasible;
    return out;
  }
  if (start) {
    out.startGiven = r.startGiven = true;
    const ValidationReport report = validateSchedule(instance, start->schedule);
    out.startFeasible = report.feasible;
    if (!report.feasible)
      out.startNote = fmt::format("the warm start from {} is infeasible ({} of {} tasks feasible)",
                                  start->source, report.numFeasible, instance.numTasks());
    const int hinted = addHint(instance, b, start->schedule, start->mode);
    r.startNote = hinted == 0 ? "CP-SAT got no hint from the start (it does not fit the model)"
                              : fmt::format("CP-SAT hinted with {} values ({} start)", hinted,
                                            toString(start->mode));
  }
  out.buildSeconds = elapsed();
  const double left = std::max(0.01, o.timeLimitSeconds - out.buildSeconds);
  SolverOptions so = o;
  so.timeLimitSeconds = left;
  WorkerRun run = runWorker(setup.path, b, parameters(o, left), so, instance.numTasks());
  r.seconds = run.seconds;
  r.trajectory = run.trajectory;
  if (!spawned(run, r)) return out;
  const std::optional<Response> resp = responseOf(run);
  if (!resp) {
    // Its last line of output says why, where it said anything.
    std::string lastLine = run.errorText;
    if (const auto nl = lastLine.rfind('\n'); nl != std::string::npos)
      lastLine = lastLine.substr(nl + 1);
    // Killed by the budget past its limit: a time limit without a schedule, as for HiGHS.
    r.killed = run.killed;
    r.status =
        run.killed && o.killAfterSeconds >= 0.0 ? SolveStatus::NoSolution : SolveStatus::Error;
    if (run.killedForSignal) {
      r.status = SolveStatus::Interrupted;
      r.message = fmt::format(
          "interrupted: the CP-SAT worker did not stop within {:.0f} s of the signal and was "
          "killed (its last solution is lost)",
          kInterruptGraceSeconds);
      return out;
    }
    r.message = run.killed ? fmt::format(
                                 "the CP-SAT worker did not stop at its time limit of "
                                 "{:.2f} s and was killed after {:.2f} s (its last "
                                 "solution is lost)",
                                 left, r.seconds)
                           : fmt::format("the CP-SAT worker ended without a result ({}){}",
                                         detail::endedHow(run.waitStatus),
                                         lastLine.empty() ? "" : ": " + lastLine);
    return out;
  }
  r.startupSeconds = std::max(0.0, r.seconds - resp->wallTime);
  if (resp->status == 1) {
    r.status = SolveStatus::Error;
    r.message = "CP-SAT called headstart's model invalid: " + resp->info;
    return out;
  }
  const bool have = (resp->status == 2 || resp->status == 4) &&
                    resp->solution.size() == static_cast<std::size_t>(b.model.numVariables());
  r.bound = boundSeconds(b, resp->bound, instance.numTasks());
  if (have) {
    std::string problem;
    if (auto s = scheduleFrom(instance, b, resp->solution, problem)) {
      const ValidationReport check = validateSchedule(instance, *s);
      if (!check.feasible && options.objective != MilpObjective::OnTime) {
        out.readBackProblem =
            fmt::format("CP-SAT's schedule, timed by the engine, is not feasible ({} of {} tasks)",
                        check.numFeasible, instance.numTasks());
      } else {
        out.schedule = std::move(*s);
        r.objective = scheduleObjective(instance, b, *out.schedule, options.objective);
      }
    } else {
      out.readBackProblem = problem;
    }
    // The engine's timing is never later than CP-SAT's: the last point is the schedule's own.
    if (out.schedule &&
        (r.trajectory.empty() || r.objective < r.trajectory.back().objective - 1e-9))
      r.trajectory.push_back({r.seconds, r.objective, r.bound});
    else if (out.schedule && !r.trajectory.empty())
      r.trajectory.back().objective = std::min(r.trajectory.back().objective, r.objective);
  }
  detail::finishTimes(r);
  const bool gotSchedule = out.schedule.has_value();
  // The hint was taken where CP-SAT's first incumbent is no worse than the start (within
  // what rounding adds): CP-SAT says no more of its hints through its C entry points.
  if (start && out.startFeasible && !r.trajectory.empty()) {
    const double given = scheduleObjective(instance, b, start->schedule, options.objective);
    const double rounding = (2.0 * instance.numTasks() + 1.0) / b.units.scale + 1e-9;
    r.startAccepted = r.trajectory.front().objective <= given + rounding;
  }
  if (resp->status == 4 && gotSchedule) {
    if (b.units.exact && o.relativeGap <= 0) {
      r.status = SolveStatus::Optimal;
      r.bound = std::min(r.objective, objectiveSeconds(b, resp->objective));
      r.secondsToProof = r.seconds;
    } else {
      // Optimal for the rounded model: the instance's optimum lies between the lowered
      // bound and the schedule, a gap CP-SAT cannot close (stopped by the gap, not the clock).
      r.status = SolveStatus::Feasible;
      r.stoppedByGap = true;
      if (!b.units.exact)
        r.message = fmt::format(
            "optimal for CP-SAT's model at {:g} s resolution (the instance's times are not whole "
            "units of it, so the bound is lowered by what rounding can add)",
            1.0 / b.units.scale);
    }
  } else if (resp->status == 3) {
    r.status = b.units.exact ? SolveStatus::Infeasible : SolveStatus::NoSolution;
    if (!b.units.exact)
      r.message = fmt::format(
          "CP-SAT's model at {:g} s resolution has no schedule (not a proof for the instance: its "
          "deadlines were rounded down)",
          1.0 / b.units.scale);
  } else if (run.callbackAsked) {
    r.stoppedByCallback = true;
    r.status = gotSchedule ? SolveStatus::Feasible : SolveStatus::NoSolution;
    r.message = "stopped by the incumbent callback";
  } else if (run.interrupted || interruptRequested()) {
    r.status = SolveStatus::Interrupted;
  } else {
    r.status = gotSchedule ? SolveStatus::Feasible : SolveStatus::NoSolution;
  }
  if (gotSchedule && std::isfinite(r.bound))
    r.gap = std::max(0.0, (r.objective - r.bound) / std::max(1e-9, std::abs(r.objective)));
  if (o.nodeLimit > 0 && r.message.empty())
    r.message =
        "CP-SAT has no node limit (--node-limit is the MILP engines'): the time limit holds";
  return out;
}

MilpScheduleResult solveCpSatSubproblem(const Instance& instance, const CpSatSubproblem& sub,
                                        const SolverOptions& options, const Schedule* hint) {
  const auto t0 = Clock::now();
  MilpScheduleResult out;
  SolveResult& r = out.solve;
  out.timeLimitSeconds = options.timeLimitSeconds;
  const detail::WorkerLocation setup = locate();
  if (!workerReady(setup, instance, r)) return out;
  if (!sub.latestFinish.empty() && static_cast<int>(sub.latestFinish.size()) != instance.numTasks())
    throw std::invalid_argument("solveCpSatSubproblem: one latest finish per task");
  const bool soft = sub.lateWeight > 0;
  Built b = buildModel(instance, MilpObjective::Makespan, &sub);
  out.numColumns = static_cast<int>(b.model.numVariables());
  out.numRows = b.model.numConstraints();
  out.numIntegers = out.numColumns;
  if (!b.infeasible.empty()) {
    r.status = SolveStatus::Infeasible;
    r.message = "CP-SAT's sub-problem: " + b.infeasible;
    return out;
  }
  if (hint) {
    r.startGiven = true;
    r.startNote =
        fmt::format("hinted with {} values", addHint(instance, b, *hint, WarmStartMode::Full));
  }
  out.buildSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  SolverOptions so = options;
  so.timeLimitSeconds = std::max(0.01, options.timeLimitSeconds - out.buildSeconds);
  WorkerRun run = runWorker(setup.path, b, parameters(options, so.timeLimitSeconds, sub.probing),
                            so, instance.numTasks());
  r.seconds = run.seconds;
  if (!spawned(run, r)) return out;
  const std::optional<Response> resp = responseOf(run);
  if (!resp) {
    r.killed = run.killed;
    r.status = run.killedForSignal ? SolveStatus::Interrupted
               : run.killed        ? SolveStatus::NoSolution
                                   : SolveStatus::Error;
    r.message = fmt::format("the CP-SAT worker ended without a result ({})",
                            detail::endedHow(run.waitStatus));
    return out;
  }
  if (resp->status == 1) {
    r.status = SolveStatus::Error;
    r.message = "CP-SAT called headstart's sub-problem invalid: " + resp->info;
    return out;
  }
  if ((resp->status == 2 || resp->status == 4) &&
      resp->solution.size() == static_cast<std::size_t>(b.model.numVariables())) {
    std::string problem;
    if (auto s = scheduleFrom(instance, b, resp->solution, problem)) {
      if (soft || validateSchedule(instance, *s).feasible) {
        out.schedule = std::move(*s);
        r.objective = soft ? resp->objective / b.units.scale : makespan(*out.schedule);
      } else {
        out.readBackProblem = "CP-SAT's schedule, timed by the engine, is not feasible";
      }
    } else {
      out.readBackProblem = problem;
    }
  }
  const bool got = out.schedule.has_value();
  if (resp->status == 3)
    r.status = b.units.exact ? SolveStatus::Infeasible : SolveStatus::NoSolution;
  else if (resp->status == 4 && got)
    r.status = b.units.exact ? SolveStatus::Optimal : SolveStatus::Feasible;
  else if (run.interrupted || interruptRequested())
    r.status = SolveStatus::Interrupted;
  else
    r.status = got ? SolveStatus::Feasible : SolveStatus::NoSolution;
  if (!got && !out.readBackProblem.empty()) r.message = out.readBackProblem;
  return out;
}

}  // namespace headstart

#include "headstart/methods/report_json.hpp"

#include <cmath>
#include <filesystem>

namespace headstart {

namespace {

using nlohmann::json;

json finiteOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json toJson(const RepairReport& r) {
  return {{"feasible", r.feasible},
          {"start_feasible", r.startFeasible},
          {"proven_infeasible", r.provenInfeasible},
          {"violated_tasks", r.violatedTasks},
          {"freed_tasks", r.freedTasks},
          {"reassigned_tasks", r.reassignedTasks},
          {"retimed_tasks", r.retimedTasks},
          {"rounds", r.rounds},
          {"descent_steps", r.descentSteps},
          {"seconds", r.seconds},
          {"message", r.message}};
}

json toJson(const RestartReport& r) {
  if (!r.error.empty()) return {{"start", r.start}, {"error", r.error}};
  return {
      {"start", r.start}, {"feasible", r.feasible}, {"seconds", r.seconds}, {"message", r.message}};
}

json toJson(const GuidanceReport& g) {
  return {{"policy", g.policy},
          {"model", g.model},
          {"prediction", enumName(g.prediction)},
          {"samples", g.samples},
          {"mean_confidence", g.meanConfidence},
          {"seconds", g.seconds}};
}

json toJson(const LnsReport& l) {
  json traj = json::array();
  for (const IncumbentEvent& e : l.trajectory) traj.push_back({e.seconds, e.objective});
  json hoods = json::array();
  for (const NeighbourhoodStats& n : l.neighbourhoods)
    hoods.push_back({{"name", n.name},
                     {"tries", n.tries},
                     {"improvements", n.improvements},
                     {"solved_optimal", n.solvedOptimal}});
  json out = {{"start_makespan", l.startMakespan},
              {"makespan", l.makespan},
              {"iterations", l.iterations},
              {"insertion_steps", l.insertionSteps},
              {"improvements", l.improvements},
              {"seconds", l.seconds},
              {"seed", l.seed},
              {"stop_reason", toString(l.stopReason)},
              {"trajectory", traj},
              {"neighbourhoods", hoods}};
  if (!l.selector.empty()) {
    out["selector"] = l.selector;
    out["selector_seconds"] = l.selectorSeconds;
  }
  if (l.workers > 1 || l.deterministic) {
    out["workers"] = l.workers;
    out["deterministic"] = l.deterministic;
    json ws = json::array();
    for (const LnsWorkerStats& w : l.workerStats)
      ws.push_back({{"worker", w.worker},
                    {"rank", w.rank},
                    {"jobs", w.jobs},
                    {"improvements", w.improvements},
                    {"stale", w.stale},
                    {"lost", w.lost},
                    {"cut", w.cut},
                    {"restarts", w.restarts},
                    {"busy_seconds", w.busySeconds},
                    {"idle_seconds", w.idleSeconds}});
    out["worker_stats"] = ws;
  }
  return out;
}

json toJson(const TrustRegionReport& t) {
  return {{"policy", t.policy},
          {"model", t.model},
          {"prediction", enumName(t.prediction)},
          {"tasks", t.tasks},
          {"delta", t.delta},
          {"start_inside", t.startInside},
          {"makespan_bound", finiteOrNull(t.makespanBound)},
          {"columns", t.columns},
          {"status", toString(t.status)},
          {"objective", finiteOrNull(t.objective)},
          {"nodes", t.nodes},
          {"improved", t.improved},
          {"seconds", t.seconds}};
}

json toJson(const LocalBranchingReport& b) {
  json rounds = json::array();
  for (const LocalBranchingRound& r : b.rounds) {
    json round = {{"status", toString(r.status)},
                  {"nodes", r.nodes},
                  {"seconds", r.seconds},
                  {"improved", r.improved}};
    if (r.improved) round["makespan"] = r.makespan;
    rounds.push_back(std::move(round));
  }
  return {{"k", b.k}, {"rounds", rounds}, {"cuts", b.cuts}, {"seconds", b.seconds}};
}

json toJson(const BranchingReport& b) {
  json out = {{"source", enumName(b.source)}, {"seconds", b.seconds}};
  if (b.prediction) out["prediction"] = enumName(*b.prediction);
  if (b.hints) out["hints"] = *b.hints;
  return out;
}

}  // namespace

json toJson(const RolloutReport& r) {
  json out = {{"policy", r.policy},      {"rollouts", r.rollouts}, {"temperature", r.temperature},
              {"seed", r.seed},          {"chosen", r.chosen},     {"feasible", r.feasible},
              {"violation", r.violation}};
  if (!r.model.empty()) out["model"] = r.model;
  return out;
}

json toJson(const HeadStartReport& h) {
  if (h.empty()) return nullptr;
  json out = json::object();
  if (h.repair) {
    out["start"] = h.start;
    out["repair"] = toJson(*h.repair);
  }
  if (h.startRollouts) out["start_rollouts"] = toJson(*h.startRollouts);
  if (h.restarts) {
    json tries = json::array();
    for (const RestartReport& r : *h.restarts) tries.push_back(toJson(r));
    out["restarts"] = tries;
  }
  if (h.lowerBound) out["lower_bound"] = *h.lowerBound;
  if (h.startBound) out["start_bound"] = *h.startBound;
  if (h.guidance) out["guidance"] = toJson(*h.guidance);
  if (h.lns) out["lns"] = toJson(*h.lns);
  if (h.trustRegion) out["trust_region"] = toJson(*h.trustRegion);
  if (h.localBranching) out["local_branching"] = toJson(*h.localBranching);
  if (h.seconds) out["seconds"] = *h.seconds;
  if (!h.proofSkipped.empty()) out["proof_skipped"] = h.proofSkipped;
  if (h.proofBound) out["proof_bound"] = *h.proofBound;
  if (h.branching) out["branching"] = toJson(*h.branching);
  if (h.handOff) out["hand_off"] = enumName(*h.handOff);
  if (h.cutoff) out["cutoff"] = *h.cutoff;
  return out;
}

json toJson(const EscalationReport& e) {
  return {{"from", e.from},
          {"to", e.to},
          {"at", e.at},
          {"first",
           {{"status", toString(e.firstStatus)},
            {"objective", finiteOrNull(e.firstObjective)},
            {"bound", finiteOrNull(e.firstBound)},
            {"nodes", e.firstNodes}}},
          {"status", toString(e.status)},
          {"objective", finiteOrNull(e.objective)},
          {"bound", finiteOrNull(e.bound)},
          {"nodes", e.nodes},
          {"start_makespan", finiteOrNull(e.startMakespan)},
          {"cutoff", finiteOrNull(e.cutoff)},
          {"improved", e.improved},
          {"seconds", e.seconds}};
}

json toJson(const AutoPlan& p) {
  json out = {{"method", p.method},
              {"start", p.start},
              {"policy_rollouts", p.policyRollouts},
              {"sequencing_columns", p.sequencingColumns},
              {"threshold", kAutoProofColumns},
              {"solver", p.solver},
              {"reason", p.reason}};
  if (!p.model.empty()) out["model"] = std::filesystem::path(p.model).filename().string();
  return out;
}

}  // namespace headstart

#include "headstart/milp/solve_json.hpp"

#include <cmath>

namespace headstart {

namespace {
nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json solveStatsToJson(const MilpScheduleResult& r, const MilpSolveOptions& o) {
  nlohmann::json trajectory = nlohmann::json::array();
  for (const auto& e : r.solve.trajectory)
    trajectory.push_back(
        {{"seconds", e.seconds}, {"objective", e.objective}, {"bound", finiteOrNull(e.bound)}});
  nlohmann::json s = {
      {"solver", o.solver},
      {"formulation", toString(o.formulation)},
      {"objective_kind", toString(o.objective)},
      {"status", toString(r.solve.status)},
      {"objective", finiteOrNull(r.solve.objective)},
      {"bound", finiteOrNull(r.solve.bound)},
      {"gap", finiteOrNull(r.solve.gap)},
      {"nodes", r.solve.nodes},
      {"seconds", r.solve.seconds},
      {"seconds_to_first", finiteOrNull(r.solve.secondsToFirst)},
      {"seconds_to_best", finiteOrNull(r.solve.secondsToBest)},
      {"seconds_to_proof", finiteOrNull(r.solve.secondsToProof)},
      {"trajectory", trajectory},
      {"time_limit",
       r.timeLimitSeconds > 0 ? r.timeLimitSeconds : o.solverOptions.timeLimitSeconds},
      {"seed", o.solverOptions.seed},
      {"threads", o.solverOptions.threads},
      {"build_seconds", r.buildSeconds},
      {"columns", r.numColumns},
      {"rows", r.numRows},
      {"integers", r.numIntegers},
  };
  if (o.solverOptions.nodeLimit > 0) s["node_limit"] = o.solverOptions.nodeLimit;
  if (r.numBranchingHints > 0) s["branching_hints"] = r.numBranchingHints;
  if (std::isfinite(o.makespanBound)) s["makespan_bound"] = o.makespanBound;
  if (!r.solve.message.empty()) s["message"] = r.solve.message;
  if (r.startGiven) {
    s["warm_start"] = {
        {"feasible", r.startFeasible},
        {"accepted",
         r.solve.startAccepted ? nlohmann::json(*r.solve.startAccepted) : nlohmann::json(nullptr)},
        {"note", r.startNote.empty() ? r.solve.startNote : r.startNote + "; " + r.solve.startNote}};
  }
  return s;
}

}  // namespace headstart

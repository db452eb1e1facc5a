// What each stage of a method did, as typed reports inside MethodResult: the start's
// rollouts, repair and its restarts, the LNS (and its learned guidance), predict-and-search's
// trust region, local branching, and the proof's hand-off. methods/report_json.hpp writes them as
// the `head_start` and `rollouts` members of schedule files and bench runs (docs/formats.md);
// nothing here knows JSON.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "headstart/core/stop_reason.hpp"
#include "headstart/methods/stages.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/search/lns.hpp"

namespace headstart {

/// The best of several rollouts of a constructive method (MethodContext::rollouts.count > 1).
struct RolloutReport {
  std::string policy;      ///< the method: cedf, bc, bcrl or a user's policy
  std::string model;       ///< a learned policy's model file name; empty for a heuristic
  int rollouts = 0;        ///< how many were made (the greedy one among them)
  double temperature = 0;  ///< of the sampled ones
  std::uint64_t seed = 0;  ///< of the first sampled one (each next one: +1)
  int chosen = 0;          ///< which one won (0: the greedy one)
  int feasible = 0;        ///< how many were feasible
  double violation = 0.0;  ///< the chosen one's total violation (0 when feasible)
};

/// Repair of the start (search/lns.hpp's RepairResult, without the schedule).
struct RepairReport {
  bool feasible = false;          ///< repair ended with a feasible schedule
  bool startFeasible = false;     ///< the start needed none
  bool provenInfeasible = false;  ///< the instance is infeasible (every task freed)
  int violatedTasks = 0, freedTasks = 0, reassignedTasks = 0, retimedTasks = 0, rounds = 0;
  long long descentSteps = 0;
  double seconds = 0.0;
  std::string message;
};

/// One other start tried when repair failed from the first (RepairStageOptions::restarts).
struct RestartReport {
  std::string start;  ///< what it was ("cedf@64 (seed 8, temperature 0.5)", "empty ...")
  std::string error;  ///< why it could not be made (then nothing else is set)
  bool feasible = false;
  double seconds = 0.0;
  std::string message;  ///< repair's
};

/// The learned prediction that guided LNS (LnsStageOptions::guidance).
struct GuidanceReport {
  std::string policy, model;
  PredictionMode prediction = PredictionMode::Rollouts;
  int samples = 0;
  double meanConfidence = 0.0;
  double seconds = 0.0;
};

/// The LNS stage (search/lns.hpp's LnsResult, without the schedule, and its seed).
struct LnsReport {
  double startMakespan = 0.0, makespan = 0.0;
  long long iterations = 0, insertionSteps = 0;
  int improvements = 0;
  double seconds = 0.0;
  std::uint64_t seed = 0;
  StopReason stopReason = StopReason::None;
  std::vector<IncumbentEvent> trajectory;  ///< on the LNS's own clock
  std::vector<NeighbourhoodStats> neighbourhoods;
  int workers = 1;             ///< worker processes (--threads); 1: the sequential search
  bool deterministic = false;  ///< synchronous rounds (--deterministic)
  std::vector<LnsWorkerStats> workerStats;  ///< a parallel search's, per worker
  std::string selector;                     ///< the neighbourhood selector's model file ("": none)
  double selectorSeconds = 0.0;             ///< loading it and encoding the instance
};

/// Predict-and-search's trust-region MILP (TrustRegionOptions).
struct TrustRegionReport {
  std::string policy, model;
  PredictionMode prediction = PredictionMode::Rollouts;
  int tasks = 0, delta = 0;     ///< the region: its tasks, and how many may leave the prediction
  bool startInside = false;     ///< the polished start lay in it (its MIP start)
  double makespanBound = kInf;  ///< the bounds of the polished start (kInf: none)
  int columns = 0;
  SolveStatus status = SolveStatus::Error;
  double objective = kInf;
  long long nodes = 0;
  bool improved = false;
  double seconds = 0.0;
};

/// One round of local branching: the MILP of a neighbourhood, with the centre as cutoff.
struct LocalBranchingRound {
  SolveStatus status = SolveStatus::Error;
  long long nodes = 0;
  double seconds = 0.0;
  bool improved = false;
  double makespan = kInf;  ///< the improved schedule's (kInf: none)
};

struct LocalBranchingReport {
  int k = 0;  ///< tasks that may change agent
  std::vector<LocalBranchingRound> rounds;
  int cuts = 0;  ///< neighbourhoods proven to hold nothing better, cut off from the proof
  double seconds = 0.0;
};

/// The proof's branching hints (ProofOptions::branching).
struct BranchingReport {
  ProofBranching source = ProofBranching::Start;
  std::optional<PredictionMode> prediction;  ///< for a learned policy's hints
  double seconds = 0.0;
  std::optional<int> hints;  ///< how many reached the solver, once the model is built
};

/// The full MILP handed from one engine to another (EscalationOptions): the first engine's
/// proof as it ended, and the second's.
struct EscalationReport {
  std::string from, to;  ///< the engines
  double at = 0.0;       ///< when the second began, on the method's clock
  SolveStatus firstStatus = SolveStatus::Error;
  double firstObjective = kInf, firstBound = -kInf;
  long long firstNodes = 0;
  SolveStatus status = SolveStatus::Error;  ///< the second's
  double objective = kInf, bound = -kInf;   ///< the second's
  long long nodes = 0;
  double startMakespan = kInf;  ///< of the schedule handed on (kInf: none)
  double cutoff = kInf;         ///< kInf: none
  bool improved = false;        ///< the second found a better schedule
  double seconds = 0.0;         ///< the second's, on the method's clock
};

/// Everything before the full MILP and how it was handed on: the `head_start` member of
/// schedule files. A field not set is a stage that did not run.
struct HeadStartReport {
  std::string start;  ///< where the start came from (a method, a file, "given")
  std::optional<RepairReport> repair;
  std::optional<RolloutReport> startRollouts;
  std::optional<std::vector<RestartReport>> restarts;
  std::optional<double> lowerBound;  ///< the makespan lower bound
  /// A bound proven with the start: CP-SAT's (the start "cpsat" at its rounded optimum).
  std::optional<double> startBound;
  std::optional<GuidanceReport> guidance;
  std::optional<LnsReport> lns;
  std::optional<TrustRegionReport> trustRegion;
  std::optional<LocalBranchingReport> localBranching;
  std::optional<double> seconds;     ///< repair, LNS and the rest before the proof
  std::string proofSkipped;          ///< why no proof followed (a MILP too large to build)
  std::optional<double> proofBound;  ///< ProofOptions::bounds: the bound of every finish
  std::optional<BranchingReport> branching;
  std::optional<HandOff> handOff;  ///< set with a cutoff
  std::optional<double> cutoff;
  /// No stage reported (a constructive method, a cold MILP).
  bool empty() const;
};

}  // namespace headstart

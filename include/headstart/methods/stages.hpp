// The stages a method is made of (start, repair, LNS, trust region, local branching, proof),
// each with its typed options struct and the OptionSet that describes those options once:
// the command line's flags, Python's keywords, JSON records and docs/options.md all follow
// from these sets (MethodContext nests them: methodOptions()). A recipe (methodRecipe) lists
// the stages a registered method runs, in order. Free of MILP headers: the proof's solver
// settings are the context's.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "headstart/core/names.hpp"
#include "headstart/core/option_set.hpp"

namespace headstart {

/// How a pipeline hands its polished start to the proof: a MIP start, only an objective
/// cutoff just above its makespan, both, or local branching around it first.
enum class HandOff { Start, Cutoff, Both, Local };
/// The solver's preprocessing in the full MILP: auto is off in a pipeline's proof and the
/// solver's default in `milp`.
enum class Preprocess { Auto, On, Off };
/// Branching priorities in a pipeline's proof (CBC only): none, the polished start's
/// assignment, or a learned policy's predicted assignment.
enum class ProofBranching { Off, Start, Bc, Bcrl };
/// How a learned policy's predicted assignment is made: the shares of sampled rollouts, or
/// the network's softmax in the greedy rollout.
enum class PredictionMode { Rollouts, Softmax };
/// When repair cannot make the start feasible: every other start (on: the learned policy's,
/// where a model loads, cEDF's randomised rollouts, every task from empty), those that call
/// no network (heuristic: a pipeline that is non-learned throughout), or none (off).
enum class RestartMode { On, Heuristic, Off };

template <>
struct EnumNames<HandOff> {
  static constexpr std::array table = {
      std::pair{HandOff::Start, "start"}, std::pair{HandOff::Cutoff, "cutoff"},
      std::pair{HandOff::Both, "both"}, std::pair{HandOff::Local, "local"}};
};
template <>
struct EnumNames<Preprocess> {
  static constexpr std::array table = {std::pair{Preprocess::Auto, "auto"},
                                       std::pair{Preprocess::On, "on"},
                                       std::pair{Preprocess::Off, "off"}};
};
template <>
struct EnumNames<ProofBranching> {
  static constexpr std::array table = {
      std::pair{ProofBranching::Off, "off"}, std::pair{ProofBranching::Start, "start"},
      std::pair{ProofBranching::Bc, "bc"}, std::pair{ProofBranching::Bcrl, "bcrl"}};
};
template <>
struct EnumNames<RestartMode> {
  static constexpr std::array table = {std::pair{RestartMode::On, "on"},
                                       std::pair{RestartMode::Heuristic, "heuristic"},
                                       std::pair{RestartMode::Off, "off"}};
};
template <>
struct EnumNames<PredictionMode> {
  static constexpr std::array table = {std::pair{PredictionMode::Rollouts, "rollouts"},
                                       std::pair{PredictionMode::Softmax, "softmax"}};
};

/// The start (a constructive method's schedule): the learned policies (bc, bcrl) and cedf,
/// as methods and as the start of the others. 1 is the greedy schedule (the paper's); K > 1
/// the best of the greedy one and K - 1 sampled ones, seeded by the context's seed (bestOf:
/// feasible and shortest first, else least violated); their time counts. A learned policy
/// samples its softmax at policyTemperature; cedf draws its tasks and agents at
/// heuristicTemperature. edf and users' policies are not affected.
struct RolloutOptions {
  int count = 1;
  double policyTemperature = 0.5;
  double heuristicTemperature = 0.25;
};
const OptionSet<RolloutOptions>& rolloutOptionSet();

/// Repair: sub-MILPs around the start's violations until it is feasible.
struct RepairStageOptions {
  double seconds = 30.0;  ///< repair's own cap (within the budget)
  /// When repair cannot make the start feasible: other starts, each repaired, until one is
  /// (on; heuristic: only those no network makes), or the method ends without a schedule
  /// (off: what the start alone gives).
  RestartMode restarts = RestartMode::On;
  /// The engine of repair's sub-problems: "cbc" (sub-MILPs) or "cpsat" (CP-SAT's scheduling
  /// model over larger neighbourhoods of the late tasks); "" is CBC, except where auto's
  /// plan for a tight site (CP-SAT's start, more sequencing columns than a proof takes) asks
  /// for CP-SAT.
  std::string engine;
};
const OptionSet<RepairStageOptions>& repairOptionSet();

/// Large-neighbourhood search over sub-MILPs.
struct LnsStageOptions {
  /// Pipelines: the LNS polish before the proof, seconds, and its stall limit (0: none).
  double headStartSeconds = 1.0;
  long long headStartStall = 8;
  /// Iterations at most (0: until its time is up); with node-capped sub-solves a bound here
  /// makes LNS deterministic for a seed.
  long long iterations = 0;
  /// LNS guided by a learned policy ("bc", "bcrl"; "": none): its predicted assignment drives
  /// an extra neighbourhood that frees the tasks the prediction doubts or the incumbent
  /// contradicts (predictedNeighbourhood), beside the random and structured ones.
  std::string guidance;
  /// A trained neighbourhood selector (a model file, or the name of a shipped one; "": none):
  /// one more neighbourhood that frees the tasks it scores highest (HoodSelector).
  std::string selector;
  /// With --threads above 1: synchronous rounds merged in worker order (LnsOptions).
  bool deterministic = false;
  /// Under mpirun (solve): the other ranks join the LNS as workers (LnsOptions::acrossRanks).
  bool acrossRanks = false;
};
const OptionSet<LnsStageOptions>& lnsOptionSet();

/// The learned predictions (LNS guidance, trust region, proof branching).
struct PredictionOptions {
  PredictionMode mode = PredictionMode::Rollouts;
  int samples = 16;  ///< sampled rollouts of the prediction (their time counts)
};
const OptionSet<PredictionOptions>& predictionOptionSet();

/// Predict-and-search before a pipeline's proof (Han et al., ICLR 2023) with a learned policy
/// ("bc", "bcrl"; "": none): the `share` of the tasks it is surest of keep its predicted
/// agent, all but `delta` of them (a share of those), in a MILP of the whole problem solved
/// for up to `seconds` with the polished start as its MIP start; a better schedule it finds
/// becomes the proof's start. The proof itself stays exact.
struct TrustRegionOptions {
  std::string policy;
  double share = 0.6;
  double delta = 0.1;
  double seconds = 5.0;
};
const OptionSet<TrustRegionOptions>& trustRegionOptionSet();

/// Local branching (Fischetti and Lodi 2003) around the polished start before the proof
/// (hand-off local): the MILP of the schedules that give at most `share` of the tasks (at
/// least 2) another agent than the centre does, solved with a cutoff below it, recentred on
/// each improvement, for up to `seconds` in all; every neighbourhood proven to hold nothing
/// better is cut off from the proof, whose start is then only its cutoff.
struct LocalBranchingOptions {
  double share = 0.1;
  double seconds = 5.0;
};
const OptionSet<LocalBranchingOptions>& localBranchingOptionSet();

/// The full MILP after a head start (a pipeline's proof).
struct ProofOptions {
  HandOff handOff = HandOff::Start;
  /// CBC 2.10.8 was seen to prove a wrong optimum with preprocessing and a start above the
  /// optimum (docs/benchmarks.md, "CBC's wrong proofs with a start"): auto leaves it off.
  Preprocess preprocess = Preprocess::Auto;
  /// The bounds the polished start implies (every latest finish at most its makespan,
  /// propagated; SchedulingMilp's makespanBound): measured faster on 32 and 30 of 40
  /// instances (docs/benchmarks.md).
  bool bounds = true;
  ProofBranching branching = ProofBranching::Off;
};
const OptionSet<ProofOptions>& proofOptionSet();

/// Escalation: a full MILP (milp's, or a pipeline's proof) that its engine has not closed
/// within `after` seconds of its own goes on in `engine` (cbc, glpk, highs; "": never) for the
/// rest of the budget, from the best schedule so far (a MIP start and, for the makespan, a
/// cutoff just above it). Where each engine is the faster differs by instance (docs/milp.md):
/// CBC closes the small trees a polished start leaves, HiGHS the hard tail.
struct EscalationOptions {
  std::string engine;
  double after = 10.0;
};
const OptionSet<EscalationOptions>& escalationOptionSet();

/// The stages of the methods, in the order a recipe runs them.
enum class StageKind { Start, Repair, Lns, TrustRegion, LocalBranching, Proof, Escalation };
template <>
struct EnumNames<StageKind> {
  static constexpr std::array table = {std::pair{StageKind::Start, "start"},
                                       std::pair{StageKind::Repair, "repair"},
                                       std::pair{StageKind::Lns, "lns"},
                                       std::pair{StageKind::TrustRegion, "trust-region"},
                                       std::pair{StageKind::LocalBranching, "local-branching"},
                                       std::pair{StageKind::Proof, "proof"},
                                       std::pair{StageKind::Escalation, "escalation"}};
};

}  // namespace headstart

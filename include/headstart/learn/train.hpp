// Training the learned policies: behaviour cloning from expert schedules, then policy-gradient
// fine-tuning (REINFORCE with a per-instance baseline). Both write their model atomically,
// keep a checkpoint beside it and resume from it after an interruption. See docs/learning.md.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace headstart {

class Instance;
struct Schedule;

struct BcOptions {
  std::string expertDir;  ///< from `headstart expert`
  std::string out;        ///< model file (.pt); the checkpoint is out + ".ckpt"
  std::string name = "bc";
  int hidden = 32, layers = 2;
  int epochs = 80;
  int patience = 15;  ///< stop after this many epochs without a better validation result
  int batch = 8;      ///< instances per gradient step
  double learningRate = 2e-3;
  double weightDecay = 1e-5;
  double validationFraction = 0.2;
  int maxInstances = 0;  ///< 0: all
  std::uint64_t seed = 1;
  int threads = 1;
};

struct BcEpoch {
  int epoch = 0;
  double trainLoss = 0, trainAccuracy = 0, validationLoss = 0, validationAccuracy = 0;
  double validationScore = 0;     ///< mean normalised quality score of the greedy schedules
  double validationFeasible = 0;  ///< share of validation instances scheduled feasibly
  double seconds = 0;             ///< since training started
};

struct BcResult {
  std::vector<BcEpoch> history;
  int bestEpoch = 0;
  int trainInstances = 0, validationInstances = 0;
  double expertValidationScore = 0;  ///< the expert's own mean score on the validation set
  double seconds = 0;
  bool resumed = false;
};

using EpochCallback = std::function<void(const BcEpoch&, bool best)>;
BcResult trainBc(const BcOptions& options, const EpochCallback& onEpoch = {});

/// RL reward per schedule: scoreWeight * (normalised quality score, eq. 1) - solverWeight *
/// effort, where effort = min(nodes, nodeCap) / nodeCap of CBC warm-started from the
/// schedule (1 when it does not prove optimality within the caps). solverWeight 0 skips the
/// solver; timeWeight > 0 adds - timeWeight * seconds / timeCap, the paper's wall-clock term
/// (noisy, off by default). Two terms from the search pipeline a start feeds (off by
/// default): + feasibleWeight when the schedule is feasible as it stands (repair has nothing
/// to do), - violationWeight * the sum of its violations' amounts (seconds late, early or
/// out of order; a task left unassigned counts the whole horizon) over the latest deadline,
/// at most 1 (a dense form of the same aim: 0 exactly when feasible), and
/// - pipelineWeight * the relative gap of the makespan that repair and
/// pipelineIterations LNS sub-MILPs (node-capped, LNS seed 1: deterministic) reach from it
/// to the makespan lower bound (1 when repair fails). The validation measure that picks the
/// model kept is the greedy schedule's score plus the same terms.
struct RlOptions {
  std::string init;  ///< model to start from (the BC model)
  std::string expertDir;
  std::string out;
  std::string name = "bcrl";
  int iterations = 40;
  int batch = 4;    ///< instances per iteration
  int samples = 4;  ///< sampled schedules per instance (their mean reward is the baseline)
  double learningRate = 3e-4;
  double temperature = 1.0;
  double scoreWeight = 1.0;
  double solverWeight = 0.1;
  double timeWeight = 0.0;
  long long nodeCap = 200;
  double solverTimeLimit = 10.0;
  double feasibleWeight = 0.0;
  double violationWeight = 0.0;
  double pipelineWeight = 0.0;
  long long pipelineIterations = 10;
  int evalEvery = 5;  ///< greedy validation score every this many iterations
  double validationFraction = 0.2;
  std::uint64_t seed = 1;
  int threads = 1;
};

struct RlIteration {
  int iteration = 0;
  double meanReward = 0, meanScore = 0, meanEffort = 0;
  double validationScore = -1;  ///< when evaluated this iteration, else -1
  double seconds = 0;
  double meanFeasible = 0;     ///< share of the sampled schedules feasible as they stand
  double meanPipelineGap = 0;  ///< their mean gap after repair and LNS (pipelineWeight > 0)
  double meanViolation = 0;    ///< their mean violation share (the violationWeight term)
};

struct RlResult {
  std::vector<RlIteration> history;
  double initialValidationScore = 0, bestValidationScore = 0;
  int bestIteration = 0;
  double seconds = 0;
  bool resumed = false;
};

/// The pipeline's gap of a start (RlOptions::pipelineWeight): the relative gap to the makespan
/// lower bound, (makespan - bound) / bound clamped to [0, 1], of the schedule that repair and
/// then `lnsIterations` LNS sub-MILPs (LNS seed 1) make from it, with node caps deciding
/// rather than time, so that the same start gives the same gap. 1 when repair fails.
double pipelineGap(const Instance& instance, const Schedule& start, long long lnsIterations);

using IterationCallback = std::function<void(const RlIteration&)>;
RlResult trainRl(const RlOptions& options, const IterationCallback& onIteration = {});

}  // namespace headstart

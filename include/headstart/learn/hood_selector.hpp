// A neighbourhood selector trained for the search (issue 25; in the spirit of learned LNS,
// Sonnerat et al. 2021, and contrastive-learning LNS, Huang et al. 2023): a score per task
// given the instance and the incumbent, the graph encoder of the policies under a small head
// over incumbentFeatures. The LNS frees the top-k tasks by score, sampled (Gumbel top-k) at
// the adaptive size it already has, beside its built-in neighbourhoods.
//
// Data: `headstart hood-samples` runs, from the repaired cEDF start of each training
// instance, rounds of several built-in neighbourhoods on one incumbent, each evaluated by its
// sub-MILP or by the LNS's insertion step, and records which tasks each freed and how much it
// gained; the incumbent moves to the best of the round, then on by a few plain LNS sub-MILPs.
// Training (`headstart train hoods`): a listwise loss over each round, a set's score being the mean
// of its tasks' scores, the target the rounds' gains. Model files record `predicts:
// "neighbourhood-scores"`; the policies refuse them, and this selector refuses the policies' files.
// See docs/learning.md.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "headstart/search/lns.hpp"

namespace headstart {

class Instance;
struct Schedule;

inline constexpr const char* kHoodModelPredicts = "neighbourhood-scores";

struct HoodSampleOptions {
  std::string instanceDir;  ///< instance files (*.json)
  std::string out;          ///< folder: one INSTANCE.jsonl per instance, written when done
  int rounds = 12;          ///< incumbents per instance at most
  int stall = 3;            ///< an instance ends after this many rounds without a better one
  int candidates = 6;       ///< neighbourhoods solved per round
  /// Plain LNS sub-MILPs (with their insertion steps) between rounds, after the incumbent
  /// took the round's best: the rounds then see the incumbents of a search under way.
  long long advance = 3;
  int minFreed = 5, maxFreed = 25;
  long long nodeLimit = 500;  ///< of each sub-MILP (the LNS's cap)
  double subSeconds = 2.0;    ///< of each sub-MILP
  /// How a candidate's gain is measured: "milp" (its sub-MILP, as the LNS's iterations) or
  /// "insertion" (the LNS's insertion step: the freed tasks put back cheapest first; about a
  /// hundred times cheaper, and what most of the search's improvements come from above 40
  /// tasks).
  std::string evaluate = "milp";
  std::uint64_t seed = 1;
};

struct HoodSampleResult {
  int instances = 0;     ///< with samples written now
  int skipped = 0;       ///< already done (their file exists): resumed runs skip them
  int failed = 0;        ///< no feasible start (repair failed)
  long long rounds = 0;  ///< written now
  long long subMilps = 0;
  double seconds = 0.0;
};

/// Collects the samples of every instance of options.instanceDir whose sample file is not
/// there yet; `progress(file, rounds)` after each instance. Throws InputError on a bad folder.
HoodSampleResult collectHoodSamples(
    const HoodSampleOptions& options,
    const std::function<void(const std::string&, int)>& progress = {});

struct HoodTrainOptions {
  std::string samples;    ///< folder of hood-samples
  std::string instances;  ///< the instances they came from (by file name)
  std::string out;        ///< model file (.pt), written atomically when validation improves
  std::string name = "hoods";
  int hidden = 32, layers = 2;
  int epochs = 40;
  int patience = 10;
  int batch = 8;  ///< rounds per gradient step
  double learningRate = 2e-3;
  double weightDecay = 1e-5;
  double validationFraction = 0.2;  ///< of the instances, held out
  std::uint64_t seed = 1;
  int threads = 1;
};

struct HoodEpoch {
  int epoch = 0;
  double trainLoss = 0, validationLoss = 0;
  /// Share of held-out rounds where the set of highest mean score gained the most.
  double validationTop1 = 0;
  double seconds = 0;
};

struct HoodTrainResult {
  std::vector<HoodEpoch> history;
  int bestEpoch = 0;
  int trainRounds = 0, validationRounds = 0;
  /// The same top-1 share of a scorer that picks uniformly (the mean of 1/sets over rounds,
  /// counting ties as the best's share): what the model must beat.
  double chanceTop1 = 0;
  double seconds = 0;
};

HoodTrainResult trainHoodSelector(
    const HoodTrainOptions& options,
    const std::function<void(const HoodEpoch&, bool best)>& onEpoch = {});

/// A loaded selector model.
class HoodSelector {
 public:
  /// Throws InputError naming the file when it is not a selector model (a policy's model
  /// included) or is damaged.
  static std::shared_ptr<const HoodSelector> load(const std::string& path);
  ~HoodSelector();
  std::string name() const;
  std::string trainingJson() const;
  /// One score per task of the instance for the incumbent (higher: free it sooner).
  std::vector<float> scores(const Instance& instance, const Schedule& incumbent) const;
  /// The LNS neighbourhood: encodes the instance once (now), then per call scores the
  /// incumbent's tasks in plain C++ (no torch: safe in the search's worker processes) and
  /// frees `count` of them by Gumbel top-k at `temperature` (0: the top-k).
  NeighbourhoodChooser chooser(const Instance& instance, double temperature = 1.0) const;
  struct Impl;

 private:
  explicit HoodSelector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace headstart

// The learned policies: a graph attention network (see docs/learning.md) that dispatches
// tasks to agents step by step through the timing engine, behind the same Policy interface
// as EDF and constraint-aware EDF. Torch stays behind this header.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "headstart/heuristics/policy.hpp"

namespace headstart {

/// A policy's predicted assignment: for each (agent, task), the share of sampled rollouts
/// that give the task to the agent (predictAssignments), or the network's softmax over the
/// task's agents in the greedy rollout (predictSoftmax, samples = 0). Over a task's able
/// agents the shares sum to 1 (a task no rollout could place has none). Their agreement is a
/// free confidence score.
struct AssignmentPrediction {
  int numAgents = 0, numTasks = 0, samples = 0;
  std::vector<double> probability;  ///< row-major agents x tasks
  double operator()(int agent, int task) const { return probability[agent * numTasks + task]; }
  /// The largest share of a task over agents: 1 when every rollout agrees.
  double confidence(int task) const {
    double best = 0.0;
    for (int i = 0; i < numAgents; ++i) best = std::max(best, (*this)(i, task));
    return best;
  }
  /// The agent with that share (the lowest index among ties).
  int likeliestAgent(int task) const {
    int agent = 0;
    for (int i = 1; i < numAgents; ++i)
      if ((*this)(i, task) > (*this)(agent, task)) agent = i;
    return agent;
  }
};

/// A learned rollout given up because it would end past its share of the budget (what() says
/// how far it got and at what pace).
struct RolloutAbandoned : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class GnnPolicy : public Policy {
 public:
  /// Loads a model file; throws InputError naming the file when it is not a headstart model,
  /// is damaged, or was made for another feature layout.
  static std::unique_ptr<GnnPolicy> load(const std::string& path);
  ~GnnPolicy() override;

  std::string name() const override;
  /// Greedy: the highest-scoring candidate at every step.
  Schedule schedule(const Instance& instance) const override;
  /// Sampled from the softmax over candidates at `temperature`, seeded.
  Schedule sample(const Instance& instance, std::uint64_t seed, double temperature = 1.0) const;
  /// `samples` rollouts sampled at `temperature` (rollout s seeded seed + s), the graph
  /// encoded once: the same seed gives the same prediction.
  AssignmentPrediction predictAssignments(const Instance& instance, int samples, std::uint64_t seed,
                                          double temperature = 1.0) const;
  /// From the greedy rollout alone, no sampling: for each task, the network's softmax over
  /// the agents it could go to at the step the rollout dispatched it (samples = 0). Costs one
  /// rollout; the same instance gives the same prediction.
  AssignmentPrediction predictSoftmax(const Instance& instance) const;
  /// The greedy rollout and `rollouts - 1` sampled at `temperature` (sample s seeded
  /// seed + s - 1), the graph encoded once; the best by the validator: a feasible one with the
  /// smallest makespan, else the one of least violationShare (then makespan); ties go to the
  /// earlier, so one rollout is the greedy schedule. The same seed gives the same schedule.
  /// `stop` (if set) is asked before each sampled rollout with the seconds the last one took:
  /// true ends the sampling there (a budget), the best of those made kept. `jobs` > 1: the
  /// sampled rollouts shared out over that many worker processes (the same schedules).
  /// `giveUp` (if set) is asked every 16 decisions of a rollout made here with the seconds
  /// that rollout would still take at its pace so far: true gives it up; the greedy one given
  /// up throws RolloutAbandoned (at 500 x 2000 one greedy rollout takes over a minute), a
  /// sampled one ends the sampling.
  BestRollout bestRollout(const Instance& instance, int rollouts, std::uint64_t seed,
                          double temperature = 0.5, const std::function<bool(double)>& stop = {},
                          int jobs = 1, const std::function<bool(double)>& giveUp = {}) const;
  /// How the model was trained (JSON text stored in the file).
  std::string trainingJson() const;
  const std::string& path() const { return path_; }

  struct Impl;

 private:
  explicit GnnPolicy(std::unique_ptr<Impl> impl, std::string path);
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

/// Where the shipped models are looked up: $HEADSTART_MODELS, then the source tree's
/// models/ folder, then the installed share/headstart/models.
std::string findShippedModel(const std::string& name);

/// Any policy by name: the heuristics (edf, cedf) and the learned ones (bc, bcrl: the shipped
/// models). `modelPath`, when given, replaces the shipped model of a learned policy. Returns
/// nullptr for an unknown name; throws InputError when a model file is missing or bad.
std::unique_ptr<Policy> makePolicy(const std::string& name, const std::string& modelPath = "");
/// A model file loaded once and kept while the file is unchanged (what makePolicy uses).
std::shared_ptr<const GnnPolicy> sharedModel(const std::string& path);
/// Every name makePolicy knows.
std::vector<std::string> policyNames();
bool isLearnedPolicy(const std::string& name);

/// Torch's intra-op threads (the default here is 1).
void setTorchThreads(int threads);
/// "libtorch 1.13.0", or "no libtorch" in a build without it.
std::string torchVersion();

}  // namespace headstart

// The learned policies: a graph attention network (see docs/learning.md) that dispatches
// tasks to agents step by step through the timing engine, behind the same Policy interface
// as EDF and constraint-aware EDF. Torch stays behind this header.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "headstart/heuristics/policy.hpp"

namespace headstart {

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
/// Every name makePolicy knows.
std::vector<std::string> policyNames();
bool isLearnedPolicy(const std::string& name);

/// Torch's intra-op threads (the default here is 1).
void setTorchThreads(int threads);
/// "libtorch 1.13.0", or "no libtorch" in a build without it.
std::string torchVersion();

}  // namespace headstart

// Policies compared without a solver (`headstart evaluate`, headstart.evaluate in Python):
// feasibility, the paper's quality score, the makespan gap to the best known schedule and
// the time per instance, for any constructive method, a user's registered policy included.
#pragma once

#include "headstart/methods/stages.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace headstart {

class Progress;

struct EvaluationOptions {
  std::vector<std::string> instancePaths;
  /// Folder of best known schedules NAME.json (optional): a reference for the gap.
  std::string bestDir;
  std::vector<std::string> methods;           ///< constructive methods
  std::map<std::string, std::string> models;  ///< NAME -> model file of a learned method
  int repeats = 3;                            ///< timing repetitions per instance (median)
  /// Learned methods and cedf: the best of rollouts.count rollouts (1: the greedy one),
  /// sampled at their temperatures from `seed` (as MethodContext::rollouts).
  RolloutOptions rollouts;
  std::uint64_t seed = 1;
  std::string source;  ///< how the instances are named in the table
};

struct Evaluation {
  /// summary (one entry per method), instances (one per instance), commit, host, cpu.
  nlohmann::json document;
  std::string markdown;  ///< the table of evaluation.md
  bool interrupted = false;
};

/// Throws InputError for a method that is not constructive, an instance without travel, a
/// bad reference schedule. Stops between instances when an interrupt is requested.
Evaluation evaluatePolicies(const EvaluationOptions& options, Progress* progress = nullptr);

}  // namespace headstart

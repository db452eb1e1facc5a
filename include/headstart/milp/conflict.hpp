// Why an instance has no feasible schedule: a conflict, a smallest set of tasks (none of them
// can be dropped) that cannot all be done as the instance asks, found by a deletion filter
// over exact proofs (bound propagation, then the MILP). `headstart explain`, Python
// `hs.explain`.
#pragma once

#include <string>
#include <vector>

#include "headstart/world/instance.hpp"

namespace headstart {

struct ConflictOptions {
  double timeLimitSeconds = 60.0;  ///< the whole search, every proof in it
  /// The MILP engine of the proofs: "" chooses HiGHS where installed, else CBC (both exact;
  /// CP-SAT's rounded model proves nothing about the instance's own numbers).
  std::string solver;
  int threads = 1;
};

struct ConflictResult {
  enum class Outcome {
    Conflict,  ///< `tasks` cannot all be done; each one dropped leaves a feasible rest
    Feasible,  ///< the instance has a schedule: nothing to explain
    Unknown,   ///< no proof either way within the time limit
  };
  Outcome outcome = Outcome::Unknown;
  /// The conflict's tasks (indices, in the instance's order). Minimal (dropping any one
  /// makes the others feasible) when `minimal`; a conflict still, but perhaps larger, when
  /// the time ran out first.
  std::vector<int> tasks;
  bool minimal = false;
  int proofs = 0;  ///< sub-instances decided
  double seconds = 0.0;
  std::string engine;       ///< the proofs' MILP engine
  std::string explanation;  ///< bound propagation's words for the conflict, where it sees one
};

/// "conflict", "feasible" or "unknown" (the CLI's --json and Python's `outcome`).
const char* toString(ConflictResult::Outcome outcome);

/// The conflict of an infeasible instance (needs travel). Monotone: dropping tasks only drops
/// constraints, so every task the filter keeps is needed in the end.
ConflictResult findConflict(const Instance& instance, const ConflictOptions& options = {});

}  // namespace headstart

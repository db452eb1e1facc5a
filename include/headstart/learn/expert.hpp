// Expert data for behaviour cloning: the exact solver's best schedule for many instances,
// with its status and gap, or the best schedule of a search method (long LNS runs, where the
// full MILP finds nothing in reasonable time). Resumable (solved instances are skipped),
// parallel over worker processes and MPI ranks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "headstart/milp/scheduling_solver.hpp"

namespace headstart {

struct ExpertOptions {
  std::vector<std::string> instancePaths;
  std::string outDir;  ///< gets instances/NAME.json (copies) and solutions/NAME.json
  /// Its solver, formulation, seed and time limit (per instance: the whole method's budget
  /// when `method` is not milp).
  MilpSolveOptions milp;
  /// "milp" (the full MILP), or a search method or pipeline of the registry (lns, repair,
  /// lns+milp, ...), run from `startMethod` (a constructive method; empty: the method's
  /// default, cedf) with LNS seed `seed`. Only feasible schedules become expert data.
  std::string method = "milp";
  std::string startMethod;
  std::uint64_t seed = 1;
  int jobs = 1;  ///< worker processes on this machine (each solver has one thread)
};

struct ExpertSummary {
  int instances = 0, solvedNow = 0, skipped = 0, proven = 0, withSchedule = 0, failed = 0;
};

/// Solves what `outDir/solutions` does not hold yet and writes `outDir/expert.json` (one
/// entry per instance: status, objective, bound, gap, seconds). Under MPI the instances are
/// shared out over ranks and rank 0 writes the summary.
ExpertSummary runExpert(const ExpertOptions& options);

/// The pairs (instance file, solution file) of an expert folder, sorted by name. Throws
/// InputError when the folder holds none.
struct ExpertPair {
  std::string name, instancePath, solutionPath;
};
std::vector<ExpertPair> readExpertFolder(const std::string& dir);

}  // namespace headstart

// Expert data for behaviour cloning: the exact solver's best schedule for many instances,
// with its status and gap. Resumable (solved instances are skipped), parallel over worker
// processes and MPI ranks.
#pragma once

#include <string>
#include <vector>

#include "headstart/milp/scheduling_solver.hpp"

namespace headstart {

struct ExpertOptions {
  std::vector<std::string> instancePaths;
  std::string outDir;  ///< gets instances/NAME.json (copies) and solutions/NAME.json
  MilpSolveOptions milp;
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

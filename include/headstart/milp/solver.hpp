// One interface for every MILP solver backend (CBC, GLPK, HiGHS): options in, a status and
// statistics out. Outcomes a user must handle are statuses, never exceptions.
#pragma once

#include "headstart/core/names.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "headstart/milp/model.hpp"
#include "headstart/milp/solve_types.hpp"

namespace headstart {

class MilpSolver {
 public:
  virtual ~MilpSolver() = default;
  virtual std::string name() const = 0;
  /// Solves `model`; `start` (may be partial) is a warm start.
  virtual SolveResult solve(const MilpModel& model, const SolverOptions& options,
                            const MilpStart* start) = 0;
};

/// "cbc", "glpk" or "highs"; nullptr for other names ("cpsat" is no MILP engine: it solves a
/// scheduling model of its own, solveSchedulingMilp hands it over). Isolated (the default), each
/// CBC or GLPK solve runs in a child process, so that a crash inside the solver library is reported
/// as an Error status (CBC 2.10.8 has been seen to segfault in its post-processing at 20 x 100).
/// HiGHS always runs in a process of its own: native HiGHS in headstart's worker program
/// (headstart-highs, docs/milp.md).
std::unique_ptr<MilpSolver> makeSolver(const std::string& name, bool isolate = true);

/// The solver names makeSolver knows, in the order the documentation lists them.
inline const std::vector<std::string>& solverNames() {
  static const std::vector<std::string> names = {"cbc", "glpk", "highs", "cpsat"};
  return names;
}

/// Why `--solver highs` cannot run here (the build left native HiGHS out, with what to
/// install), or "" when it can.
std::string highsUnavailable();
/// The HiGHS version of the installed worker ("1.15.1"), "" when it is not installed. The
/// first call starts the worker once (a few milliseconds).
std::string highsVersion();
/// The worker programs the engines would run now ("" when not found): headstart-highs and
/// headstart-cpsat, from HEADSTART_HIGHS_WORKER / HEADSTART_CPSAT_WORKER, the install or the build.
std::string highsWorkerPath();
std::string cpsatWorkerPath();
/// Why `--solver cpsat` cannot run here (the build left OR-Tools out, with what to install),
/// or "" when it can.
std::string cpsatUnavailable();
/// The OR-Tools version of CP-SAT's worker ("9.15.6755"), "" when it is not installed.
std::string cpsatVersion();

/// "CBC 2.10.8, GLPK 5.0, HiGHS 1.15.1, CP-SAT (OR-Tools 9.15.6755)": the engines this build
/// uses.
std::string solverVersions();

/// Writes the model as MPS (.mps) or LP (.lp) with its column and row names.
void writeModelFile(const MilpModel& model, const std::string& path);

}  // namespace headstart

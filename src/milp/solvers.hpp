// Internal: the backends and what they share.
#pragma once

#include <memory>

#include "headstart/milp/solver.hpp"

class OsiClpSolverInterface;

namespace headstart::detail {

std::unique_ptr<MilpSolver> makeCbcSolver();
std::unique_ptr<MilpSolver> makeGlpkSolver();
/// HiGHS in a Node worker process of its own (src/milp/highs_solver.cpp): never isolated again.
std::unique_ptr<MilpSolver> makeHighsSolver();
/// The backend run in a child process per solve: a crash there is an Error status.
std::unique_ptr<MilpSolver> isolated(std::unique_ptr<MilpSolver> inner);

/// Loads the model (bounds, matrix, integrality, names) into a Clp interface: CBC solves it,
/// the MPS and LP writers write it.
void loadIntoClp(const MilpModel& model, OsiClpSolverInterface& osi);

/// Fills secondsToFirst / secondsToBest from the trajectory.
void finishTimes(SolveResult& result);

/// For a solver process silent for a whole progress interval (CBC in its root cuts, HiGHS in
/// its root): reports the last figures heard at the time `now`, and remembers when.
void reportWhileSilent(const SolverOptions& options, const ProgressEvent& last, double now,
                       double& lastReport);

}  // namespace headstart::detail

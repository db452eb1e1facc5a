// Internal: the backends and what they share.
#pragma once

#include <memory>

#include "headstart/milp/solver.hpp"

namespace headstart::detail {

std::unique_ptr<MilpSolver> makeCbcSolver();
std::unique_ptr<MilpSolver> makeGlpkSolver();

/// Fills secondsToFirst / secondsToBest from the trajectory.
void finishTimes(SolveResult& result);

}  // namespace headstart::detail

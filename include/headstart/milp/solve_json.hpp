// The full MILP's result as JSON: the `solve` member of schedule files (docs/formats.md).
#pragma once

#include <nlohmann/json.hpp>

#include "headstart/milp/scheduling_solver.hpp"

namespace headstart {

/// The solver statistics of a result as written in schedule files (`solve` member): status,
/// objective, bound, gap, nodes, times, incumbent trajectory, options, model size, and the
/// warm start's fate.
nlohmann::json solveStatsToJson(const MilpScheduleResult& result, const MilpSolveOptions& options);

}  // namespace headstart

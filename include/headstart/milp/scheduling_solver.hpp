// The exact method: build the scheduling MILP, hand it a warm start if any, solve it with a
// backend, read the schedule back through the timing engine and check it with the validator.
#pragma once

#include <optional>
#include <string>

#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solve_types.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/schedule.hpp"

namespace headstart {

class Instance;

/// Adds each row over assignment cells to `model` (a copy of milp.model()), cells the model
/// fixed to zero counting 0. Throws std::invalid_argument for a cell out of range.
void addAssignmentRows(const SchedulingMilp& milp,
                       const std::vector<MilpSolveOptions::AssignmentRow>& rows, MilpModel& model);

/// Throws InputError when the instance's MILP would be over kMaxMilpSequencingColumns.
void requireMilpSize(const Instance& instance);

/// Throws InputError for an unknown solver name or an instance too large for the MILP.
MilpScheduleResult solveSchedulingMilp(const Instance& instance, const MilpSolveOptions& options,
                                       const WarmStart* start = nullptr);

}  // namespace headstart

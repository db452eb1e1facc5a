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
/// options.solver "cpsat" goes to solveSchedulingCpSat.
MilpScheduleResult solveSchedulingMilp(const Instance& instance, const MilpSolveOptions& options,
                                       const WarmStart* start = nullptr);

/// CP-SAT on a scheduling model of its own (src/milp/cpsat_solver.cpp: optional presences per
/// (task, agent), a circuit per agent over the arcs the windows allow, windows, order, the
/// three objectives), in headstart's CP-SAT worker process. The start, if any, is a hint (its
/// assignment only with WarmStartMode::Assignment). The schedule is the solution's assignment
/// and order timed by the engine, and validated; numColumns and numRows count CP-SAT's
/// variables and constraints. An Error status where CP-SAT is not installed.
MilpScheduleResult solveSchedulingCpSat(const Instance& instance, const MilpSolveOptions& options,
                                        const WarmStart* start = nullptr);

}  // namespace headstart

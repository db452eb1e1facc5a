// The exact method: build the scheduling MILP, hand it a warm start if any, solve it with a
// backend, read the schedule back through the timing engine and check it with the validator.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solve_types.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/world/schedule.hpp"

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

/// The variables of CP-SAT's model of the instance (makespan objective), after the windows
/// prune its presences and arcs; cap + 1 once it passes `cap` (the count stops there, so it
/// is cheap at any size). A tight site's model is small where the MILP's is not.
long long cpsatModelVariables(const Instance& instance, long long cap);

/// A sub-problem for CP-SAT (repair and LNS on CP-SAT): the tasks in `base` stay on their
/// agent in that order (other tasks may come between them), every other task is free to go
/// to any agent able to do it. lateWeight 0: deadlines hard, the makespan minimised.
/// lateWeight > 0: deadlines soft, the objective lateWeight x the total lateness (seconds)
/// plus the makespan, no task finishing past its `latestFinish` entry (one per task; empty:
/// the horizon).
struct CpSatSubproblem {
  std::vector<std::vector<int>> base;
  std::vector<double> latestFinish;
  double lateWeight = 0.0;
  /// CP-SAT's probing in presolve: off by default (on a 20 x 100 sub-problem with every task
  /// free it took 5.5 s of the 7.7 s before CP-SAT took its complete hint), on for a
  /// whole model with hard deadlines, where it pays.
  bool probing = false;
};

/// Solves a CP-SAT sub-problem in the worker, `hint` (a schedule whose sequences keep the
/// fixed tasks in their order) its hint. The schedule is the solution's assignment and order
/// timed by the engine; with hard deadlines only a feasible one is returned, with soft ones
/// whatever it found (the caller judges its lateness). numColumns counts CP-SAT's variables.
MilpScheduleResult solveCpSatSubproblem(const Instance& instance, const CpSatSubproblem& sub,
                                        const SolverOptions& options,
                                        const Schedule* hint = nullptr);

}  // namespace headstart

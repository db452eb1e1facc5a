#include "headstart/milp/scheduling_solver.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "headstart/core/error.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

void requireMilpSize(const Instance& instance) {
  // The model has about A * T^2 sequencing columns; beyond a few million no solver here gets
  // anywhere, and building it alone takes gigabytes.
  const double estimate =
      static_cast<double>(instance.numAgents()) * instance.numTasks() * instance.numTasks();
  if (estimate > kMaxMilpSequencingColumns)
    throw InputError(
        fmt::format("instance {}: the MILP would have about {:.0f} sequencing columns ({} agents x "
                    "{} tasks^2), "
                    "over the limit of {:.0f}; use a heuristic (--method cedf)",
                    instance.name(), estimate, instance.numAgents(), instance.numTasks(),
                    kMaxMilpSequencingColumns));
}

void addAssignmentRows(const SchedulingMilp& milp,
                       const std::vector<MilpSolveOptions::AssignmentRow>& rows, MilpModel& model) {
  const int A = milp.numAgents(), T = milp.numTasks();
  for (const auto& row : rows) {
    std::vector<std::pair<int, double>> terms;
    for (const auto& [agent, task] : row.cells) {
      if (agent < 0 || agent >= A || task < 0 || task >= T)
        throw std::invalid_argument("assignment row cell out of range");
      if (const int c = milp.assignmentColumn(agent, task); c >= 0) terms.emplace_back(c, 1.0);
    }
    model.addRow(row.name, std::move(terms), row.lower, row.upper);
  }
}

MilpScheduleResult solveSchedulingMilp(const Instance& instance, const MilpSolveOptions& options,
                                       const WarmStart* start) {
  if (options.solver == "cpsat") return solveSchedulingCpSat(instance, options, start);
  const auto t0 = std::chrono::steady_clock::now();
  auto solver = makeSolver(options.solver);
  if (!solver)
    throw InputError(fmt::format("--solver: unknown solver \"{}\" ({})", options.solver,
                                 fmt::join(solverNames(), ", ")));
  requireMilpSize(instance);
  const SchedulingMilp milp(instance, options.formulation, options.objective,
                            options.makespanBound);
  MilpScheduleResult out;
  out.numColumns = static_cast<int>(milp.model().columns.size());
  out.numRows = static_cast<int>(milp.model().rows.size());
  out.numIntegers = milp.model().numIntegers();
  MilpStart startValues;
  if (start) {
    out.startGiven = true;
    const ValidationReport report = validateSchedule(instance, start->schedule);
    out.startFeasible = report.feasible;
    const auto values = milp.valuesOf(start->schedule);
    if (!report.feasible)
      out.startNote = fmt::format("the warm start from {} is infeasible ({} of {} tasks feasible)",
                                  start->source, report.numFeasible, instance.numTasks());
    else if (!values.problem.empty())
      out.startNote = "the warm start does not fit the formulation: " + values.problem;
    startValues = milp.startFrom(start->schedule, start->mode);
  }
  if (milp.provenInfeasible()) {
    out.solve.status = SolveStatus::Infeasible;
    out.solve.message = "bound propagation: " + milp.infeasibility();
    return out;
  }
  SolverOptions so = options.solverOptions;
  for (const auto& h : options.assignmentHints) {
    if (h.agent < 0 || h.agent >= instance.numAgents() || h.task < 0 ||
        h.task >= instance.numTasks())
      throw std::invalid_argument("assignment hint out of range");
    const int c = milp.assignmentColumn(h.agent, h.task);
    if (c >= 0) so.branching.push_back({c, h.priority, h.direction});
  }
  // Building the model counts against the time limit: the solver gets what is left.
  out.timeLimitSeconds = options.solverOptions.timeLimitSeconds;
  out.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  so.timeLimitSeconds = std::max(0.01, so.timeLimitSeconds - out.buildSeconds);
  out.numBranchingHints = static_cast<int>(so.branching.size()) -
                          static_cast<int>(options.solverOptions.branching.size());
  std::optional<MilpModel> extended;
  if (!options.assignmentRows.empty()) {
    extended = milp.model();
    addAssignmentRows(milp, options.assignmentRows, *extended);
    out.numRows = static_cast<int>(extended->rows.size());
  }
  out.solve =
      solver->solve(extended ? *extended : milp.model(), so, start ? &startValues : nullptr);
  if (!out.solve.solution.empty()) {
    auto back = milp.scheduleFrom(out.solve.solution);
    if (back.problem.empty())
      out.schedule = std::move(back.schedule);
    else
      out.readBackProblem = back.problem;
  }
  return out;
}

}  // namespace headstart

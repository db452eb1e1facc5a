// Why a method or a search ended: one enum for every stage and method, its names written once
// (the records' `stop_reason`).
#pragma once

#include <array>
#include <iosfwd>
#include <utility>

#include "headstart/core/names.hpp"

namespace headstart {

enum class StopReason {
  None,           ///< not ended yet (or never set)
  Done,           ///< a constructive method, or a search that finished its work
  Optimal,        ///< the MILP proved its schedule optimal
  Infeasible,     ///< the instance was proven infeasible
  TimeLimit,      ///< the budget ran out
  NodeLimit,      ///< the MILP's node limit
  Gap,            ///< within the relative gap of a proven bound
  FirstFeasible,  ///< the first feasible schedule (MethodContext::firstFeasible)
  NoSolution,     ///< no feasible schedule
  Stall,          ///< LNS: too many iterations in a row without improvement
  Iterations,     ///< LNS: its iteration limit
  Target,         ///< LNS: reached its target makespan (a method reports bound or gap)
  Bound,          ///< a schedule at the makespan lower bound: optimal without a proof
  Callback,       ///< the incumbent callback asked to stop
  Interrupted,    ///< Ctrl-C or SIGTERM
  Error,          ///< a solver failed
  ProofFailed,    ///< a pipeline's proof failed (e.g. its solver process died, its model was
                  ///< too large): the head start's schedule is the result
};

template <>
struct EnumNames<StopReason> {
  static constexpr std::array table = {std::pair{StopReason::None, ""},
                                       std::pair{StopReason::Done, "done"},
                                       std::pair{StopReason::Optimal, "optimal"},
                                       std::pair{StopReason::Infeasible, "infeasible"},
                                       std::pair{StopReason::TimeLimit, "time-limit"},
                                       std::pair{StopReason::NodeLimit, "node-limit"},
                                       std::pair{StopReason::Gap, "gap"},
                                       std::pair{StopReason::FirstFeasible, "first-feasible"},
                                       std::pair{StopReason::NoSolution, "no-solution"},
                                       std::pair{StopReason::Stall, "stall"},
                                       std::pair{StopReason::Iterations, "iterations"},
                                       std::pair{StopReason::Target, "target"},
                                       std::pair{StopReason::Bound, "bound"},
                                       std::pair{StopReason::Callback, "callback"},
                                       std::pair{StopReason::Interrupted, "interrupted"},
                                       std::pair{StopReason::Error, "error"},
                                       std::pair{StopReason::ProofFailed, "proof-failed"}};
};

/// The reason's name ("time-limit"; "" for None).
inline const char* toString(StopReason reason) {
  return enumName(reason);
}
/// For test output and logs.
std::ostream& operator<<(std::ostream& out, StopReason reason);

}  // namespace headstart

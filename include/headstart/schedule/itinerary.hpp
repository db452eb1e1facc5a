// A schedule as a person reads it: each agent's stops in order, with the travel to each, the
// arrival, the wait, the start, the finish, the deadline and how late it is. The schedule
// file's `routes`, `headstart info SCHEDULE`, `solve --out FILE.csv` and Python's
// `Result.to_rows()` all come from here (docs/formats.md, "itinerary").
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;
struct ValidationReport;

/// One stop of an agent (times in seconds from the start of the plan). An agent leaves a
/// stop when it finishes there; `travel` is from the previous stop, or from its start.
struct ItineraryStop {
  std::string agent, task;
  int order = 0;  ///< 1 for the agent's first stop
  double travel = 0.0, arrival = 0.0, wait = 0.0, start = 0.0, finish = 0.0;
  double deadline = 0.0;
  double late = 0.0;     ///< finish - deadline when positive, else 0
  bool feasible = true;  ///< the validator's verdict on the task
  std::string problem;   ///< the validator's first reason when it is not feasible
};

/// Every assigned task's stop, agent by agent (the instance's order), each agent's in order
/// of start; a task without an agent (-1) comes last, with an empty agent. Travel, arrival
/// and wait are infinite where no path exists.
std::vector<ItineraryStop> itinerary(const Instance& instance, const Schedule& schedule);
/// The same with the validator's report on the schedule already made.
std::vector<ItineraryStop> itinerary(const Instance& instance, const Schedule& schedule,
                                     const ValidationReport& report);

/// The stops as CSV: a header, then one line per stop (agent, order, task, travel, arrival,
/// wait, start, finish, deadline, late, feasible, problem); numbers as the shortest text
/// that reads back as the same double; fields quoted where they hold a comma or a quote.
/// A moment as the user's clock shows it ("08:15:30"): for instances imported with clock times
/// (io/import.hpp, importedClockText). Empty: no clock.
using MomentText = std::function<std::string(double seconds)>;

/// With `clock`, four more columns at the end: arrival_clock, start_clock, finish_clock and
/// deadline_clock.
std::string itineraryCsv(const std::vector<ItineraryStop>& stops, const MomentText& clock = {});

/// The unit a table shows lengths (and moments without a clock) in: the import's (io/import.hpp).
struct TableUnit {
  double seconds = 1.0;    ///< one unit in seconds (60: minutes)
  std::string name = "s";  ///< "s", "min", "h"
};

/// The stops as a table for a terminal, agent by agent, times in `unit` rounded to 0.1; with
/// `clock`, arrivals, starts, finishes and deadlines as clock times.
std::string itineraryTable(const std::vector<ItineraryStop>& stops, const MomentText& clock = {},
                           const TableUnit& unit = {});

}  // namespace headstart

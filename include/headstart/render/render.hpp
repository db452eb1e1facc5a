// Pictures of a site (obstacles, agents, tasks with their windows, order constraints, a
// legend, a scale bar) and, when a schedule is given, each agent's route and a Gantt chart
// (travel, waiting and work told apart, windows, the makespan, violations marked by shape and
// colour; the validator decides what is violated). Cairo draws SVG, PNG or PDF, chosen by the
// file extension.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "headstart/core/names.hpp"
#include "headstart/world/instance.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

/// How the Gantt chart and the labels show times: Auto is the clock time where the instance
/// was imported with clock times (a time origin other than 00:00), the import's unit where it
/// was read in minutes or hours, seconds otherwise.
enum class TimeAxis { Auto, Seconds, Minutes, Hours, Clock };
template <>
struct EnumNames<TimeAxis> {
  static constexpr std::array table = {
      std::pair{TimeAxis::Auto, "auto"}, std::pair{TimeAxis::Seconds, "s"},
      std::pair{TimeAxis::Minutes, "min"}, std::pair{TimeAxis::Hours, "h"},
      std::pair{TimeAxis::Clock, "clock"}};
};

/// Times as a picture or the viewer shows them: lengths and moments in a unit, or moments as
/// clock times from the import's origin (lengths then in the import's unit).
struct TimeScale {
  double unitSeconds = 1.0;    ///< lengths (and moments without a clock) in this unit
  std::string unitName = "s";  ///< "s", "min" or "h"
  bool clock = false;          ///< moments as HH:MM from originSeconds
  double originSeconds = 0.0;  ///< with clock: the time of day of second 0

  /// The scale `axis` asks for, for this instance (Auto: see TimeAxis).
  static TimeScale of(const Instance& instance, TimeAxis axis);
  /// A moment: "08:15" (clock; "08:15:30" where the seconds are not 0) or "12.5" in the unit.
  std::string moment(double seconds) const;
  /// A length with its unit: "12.5 min".
  std::string length(double seconds) const;
  /// The axis's title: "time (s)", "time (min)", "clock time".
  std::string axisTitle() const;
  /// A round step for about eight ticks over [0, horizonSeconds], in seconds.
  double tickStep(double horizonSeconds) const;
  /// The first tick at or after second 0: 0, or with a clock the first round clock time.
  double firstTick(double step) const;
};

struct RenderOptions {
  int widthPixels = 1100;  ///< picture width; the height follows the site's aspect
  /// With a schedule: draw its routes along the planned paths.
  bool showPaths = true;
  /// Without a schedule: draw every planned task-to-task path, faintly (the roadmap's view).
  bool allPaths = false;
  const Schedule* schedule = nullptr;
  std::string method;      ///< names the schedule in the Gantt chart's title
  bool ganttOnly = false;  ///< only the Gantt chart (needs a schedule)
  std::string title;       ///< default: the instance's name and sizes
  TimeAxis timeAxis = TimeAxis::Auto;
};

/// Writes the picture atomically. Throws InputError for an unknown extension, and
/// std::invalid_argument for ganttOnly without a schedule or a schedule of the wrong size.
void renderInstance(const Instance& instance, const std::string& path,
                    const RenderOptions& options);

/// Where the Gantt chart of a picture puts each task's label: inside its box where the id
/// fits, else just right of the box where the row is free until the next box, else in the
/// list under the chart (task, agent, start), which `listLines` holds as drawn.
enum class GanttLabelPlace { Inside, Beside, Listed };
struct GanttLabelPlan {
  std::vector<GanttLabelPlace> place;  ///< per task; Listed for a task without an agent too
  std::vector<std::string> listLines;
};
/// The labels' places in the picture `options` asks for (it needs a schedule).
GanttLabelPlan ganttLabelPlan(const Instance& instance, const RenderOptions& options);

}  // namespace headstart

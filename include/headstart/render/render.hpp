// Pictures of a site (obstacles, agents, tasks with their windows, order constraints, a
// legend, a scale bar) and, when a schedule is given, each agent's route and a Gantt chart
// (travel, waiting and work told apart, windows, the makespan, violations marked by shape and
// colour; the validator decides what is violated). Cairo draws SVG, PNG or PDF, chosen by the
// file extension.
#pragma once

#include <string>

#include "headstart/schedule/schedule.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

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
};

/// Writes the picture atomically. Throws InputError for an unknown extension, and
/// std::invalid_argument for ganttOnly without a schedule or a schedule of the wrong size.
void renderInstance(const Instance& instance, const std::string& path,
                    const RenderOptions& options);

}  // namespace headstart

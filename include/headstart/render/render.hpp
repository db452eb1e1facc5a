// Pictures of a site (obstacles, agents, tasks with their windows, order constraints, planned
// paths) and, when a schedule is given, each agent's route and a Gantt chart. Cairo draws
// SVG, PNG or PDF, chosen by the file extension.
#pragma once

#include <string>

#include "headstart/schedule/schedule.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

struct RenderOptions {
  int widthPixels = 1100;  ///< picture width; the height follows the site's aspect
  bool showPaths = true;   ///< draw planned paths (routes when a schedule is given)
  const Schedule* schedule = nullptr;
  /// Per task: violations to mark in the Gantt chart (empty = none); same order as tasks.
  const std::vector<std::string>* violations = nullptr;
  std::string title;
};

/// Writes the picture atomically. Throws InputError for an unknown extension.
void renderInstance(const Instance& instance, const std::string& path,
                    const RenderOptions& options);

}  // namespace headstart

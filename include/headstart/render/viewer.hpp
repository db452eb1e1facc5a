// The interactive viewer: one self-contained HTML page (inline script and data, no network)
// with the site, each schedule's routes and Gantt chart, a time slider that moves the agents,
// hover details per task and a switch between schedules. docs/formats.md describes the page's
// embedded data ("headstart-view").
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headstart/render/render.hpp"
#include "headstart/world/instance.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

inline constexpr const char* kViewFormat = "headstart-view";
inline constexpr int kViewFormatVersion = 1;

struct ViewedSchedule {
  std::string label;  ///< shown in the switch (a method name, a file name)
  Schedule schedule;
};

/// The page's data: the site, agents, tasks, order constraints, and per schedule its tasks
/// with the validator's violations and each agent's legs (departure, arrival, path). Throws
/// std::invalid_argument for a schedule of the wrong size.
nlohmann::json viewerData(const Instance& instance, const std::vector<ViewedSchedule>& schedules,
                          const std::string& title = "", TimeAxis axis = TimeAxis::Auto);

/// Text for HTML: <, >, & and " as entities (the viewer and the bench report).
std::string escapeHtml(const std::string& text);

/// The whole page. The script marks the body `data-ready="yes"` (and sets the title to
/// "headstart view: NAME") once everything is drawn, or `data-error` with the message.
std::string viewerPage(const Instance& instance, const std::vector<ViewedSchedule>& schedules,
                       const std::string& title = "", TimeAxis axis = TimeAxis::Auto);

}  // namespace headstart

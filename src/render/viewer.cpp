#include "headstart/render/viewer.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "headstart/motion/planner.hpp"
#include "headstart/schedule/validator.hpp"

namespace headstart {

// The page's style and script: src/render/viewer.css and viewer.js, embedded at build time
// (cmake/embed.cmake). The data comes in a <script type="application/json"> element; the
// script draws everything from it, so the page needs nothing from outside.
namespace embedded {
extern const char* const kViewerStyle;
extern const char* const kViewerScript;
}  // namespace embedded

using nlohmann::json;

namespace {

json point(Point p) {
  return json::array({p.x, p.y});
}

json legsOf(const Instance& inst, const Schedule& s, int agent, const std::vector<int>& seq) {
  json legs = json::array();
  double freeAt = 0.0;
  int prev = -1;
  Point at = inst.agent(agent).start;
  for (const int k : seq) {
    const ScheduledTask& st = s.tasks[k];
    double travel = kUnreachable;
    std::vector<Point> path;
    if (inst.hasTravel()) {
      travel = prev < 0 ? inst.travelFromStart(agent, k) : inst.travelBetween(agent, prev, k);
      path = prev < 0 ? startPath(inst, agent, k) : travelPath(inst, agent, prev, k);
    }
    const bool reachable = std::isfinite(travel) && travel < kUnreachable;
    if (path.empty()) path = {at, inst.task(k).location};  // drawn straight, marked unreachable
    json p = json::array();
    for (const Point& q : path) p.push_back(point(q));
    // An agent that cannot get there in time is drawn arriving at its start (the validator
    // names the violation); the path is still its planned one.
    const double arrive = reachable ? freeAt + travel : std::max(freeAt, st.start);
    legs.push_back({{"task", k},
                    {"depart", freeAt},
                    {"arrive", arrive},
                    {"travel", reachable ? json(travel) : json(nullptr)},
                    {"path", p}});
    freeAt = std::max(freeAt, st.finish);
    prev = k;
    at = inst.task(k).location;
  }
  return legs;
}

}  // namespace

json viewerData(const Instance& given, const std::vector<ViewedSchedule>& schedules,
                const std::string& title, TimeAxis axis) {
  const Instance inst =
      given.hasTravel() && !given.travel().pathsStored ? withStoredPaths(given) : given;
  const auto& d = inst.data();
  json doc;
  doc["format"] = kViewFormat;
  doc["version"] = kViewFormatVersion;
  doc["title"] = title.empty() ? d.name : title;
  doc["instance"] = {{"name", d.name},
                     {"fingerprint", inst.fingerprint()},
                     {"width", d.siteWidthMeters},
                     {"height", d.siteHeightMeters},
                     {"travel", inst.hasTravel() ? json(inst.travel().planner) : json(nullptr)},
                     // false: positions laid out from a user's travel times (no metres)
                     {"to_scale", inst.positionsToScale()}};
  const TimeScale time = TimeScale::of(inst, axis);
  doc["time"] = {{"unit", time.unitName},
                 {"unit_seconds", time.unitSeconds},
                 {"clock", time.clock},
                 {"origin", time.originSeconds}};
  json obstacles = json::array();
  for (const Obstacle& ob : d.obstacles) {
    json poly = json::array();
    for (const Point& p : ob.polygon) poly.push_back(point(p));
    obstacles.push_back({{"id", ob.id}, {"kind", toString(ob.kind)}, {"polygon", poly}});
  }
  doc["obstacles"] = obstacles;
  json agents = json::array();
  for (const Agent& a : d.agents)
    agents.push_back({{"id", a.id},
                      {"start", point(a.start)},
                      {"speed", a.speedMps},
                      {"radius", a.radiusMeters}});
  doc["agents"] = agents;
  json tasks = json::array();
  for (int k = 0; k < inst.numTasks(); ++k) {
    const Task& t = inst.task(k);
    json durations = json::array();
    for (int i = 0; i < inst.numAgents(); ++i)
      durations.push_back(inst.canDo(i, k) ? json(inst.duration(i, k)) : json(nullptr));
    tasks.push_back({{"id", t.id},
                     {"location", point(t.location)},
                     {"release", t.releaseSeconds},
                     {"deadline", t.deadlineSeconds},
                     {"durations", durations}});
  }
  doc["tasks"] = tasks;
  json order = json::array();
  for (const OrderConstraint& oc : d.order)
    order.push_back({{"before", oc.before}, {"after", oc.after}, {"wait", oc.waitSeconds}});
  doc["order"] = order;

  json out = json::array();
  for (const ViewedSchedule& vs : schedules) {
    const Schedule& s = vs.schedule;
    if (static_cast<int>(s.tasks.size()) != inst.numTasks())
      throw std::invalid_argument(
          fmt::format("viewer: schedule \"{}\" has {} tasks, the instance {}", vs.label,
                      s.tasks.size(), inst.numTasks()));
    const ValidationReport v = validateSchedule(inst, s);
    json st = json::array();
    for (int k = 0; k < inst.numTasks(); ++k) {
      const ScheduledTask& t = s.tasks[k];
      st.push_back({{"agent", t.agent},
                    {"start", std::isfinite(t.start) ? json(t.start) : json(nullptr)},
                    {"finish", std::isfinite(t.finish) ? json(t.finish) : json(nullptr)},
                    {"violations", v.tasks[k].reasons}});
    }
    const auto seqs = agentSequences(s, inst.numAgents());
    json routes = json::array();
    for (int i = 0; i < inst.numAgents(); ++i) routes.push_back(legsOf(inst, s, i, seqs[i]));
    out.push_back({{"label", vs.label},
                   {"feasible", v.feasible},
                   {"feasible_tasks", v.numFeasible},
                   {"makespan", std::isfinite(v.makespan) ? json(v.makespan) : json(nullptr)},
                   {"score", qualityScore(inst, v).raw},
                   {"tasks", st},
                   {"routes", routes}});
  }
  doc["schedules"] = out;
  return doc;
}

std::string escapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string viewerPage(const Instance& instance, const std::vector<ViewedSchedule>& schedules,
                       const std::string& title, TimeAxis axis) {
  std::string data = viewerData(instance, schedules, title, axis).dump();
  // Inside <script>, "</script", "<!--" and "<script" change how the HTML parser reads the
  // element ("<!--<script>" makes it swallow the rest of the page): no '<' (nor '>', '&')
  // is left in the data at all. JSON reads \u003c as the same character, and '<' occurs
  // only inside strings. U+2028 and U+2029 are escaped too (line terminators in old JS).
  {
    std::string safe;
    safe.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) {
      const char c = data[i];
      if (c == '<')
        safe += "\\u003c";
      else if (c == '>')
        safe += "\\u003e";
      else if (c == '&')
        safe += "\\u0026";
      else if (c == '\xE2' && i + 2 < data.size() && data[i + 1] == '\x80' &&
               (data[i + 2] == '\xA8' || data[i + 2] == '\xA9')) {
        safe += data[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";
        i += 2;
      } else
        safe += c;
    }
    data = std::move(safe);
  }
  const std::string heading = title.empty() ? instance.name() : title;
  std::string page;
  page += "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  page += "<meta name=\"generator\" content=\"headstart view\">\n";
  page += "<title>headstart view: " + escapeHtml(heading) + " (loading)</title>\n";
  page += std::string("<style>") + embedded::kViewerStyle + "</style>\n</head><body>\n";
  page +=
      "<h1 id=\"title\"></h1><div id=\"summary\"></div>\n"
      "<div id=\"error\" style=\"display:none;color:#b00;font-weight:bold\"></div>\n"
      "<noscript>The viewer draws with JavaScript; the data is in the page's "
      "headstart-data element.</noscript>\n"
      "<table><thead><tr><th>schedule</th><th>feasible</th><th>tasks on time</th>"
      "<th>makespan</th><th>score</th><th>violating tasks</th></tr></thead>"
      "<tbody id=\"schedules\"></tbody></table>\n"
      "<div id=\"controls\"><label>schedule <select id=\"pick\"></select></label>"
      "<button id=\"play\">play</button><input id=\"slider\" type=\"range\" min=\"0\" value=\"0\">"
      "<span id=\"now\"></span></div>\n"
      "<div class=\"legend\"><span><i class=\"sw\" style=\"background:#737884\"></i>building</span>"
      "<span><i class=\"sw\" style=\"background:#cca96b\"></i>stockpile</span>"
      "<span><i class=\"sw\" style=\"background:#fff\"></i>task (coloured by its agent; red "
      "edge: violated)</span><span style=\"color:#d9541a\">&rarr; order constraint</span>"
      "<span>&#9679; agent at the slider's time (dashed ring: its start)</span><span>Gantt: box = "
      "work, line = travel, "
      "dashes = waiting, bar below = window, &#9650; = violation</span></div>\n"
      "<div id=\"main\"><svg id=\"map\" xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"640\"></svg>\n"
      "<div id=\"side\"><ul id=\"states\"></ul></div></div>\n"
      "<svg id=\"gantt\" xmlns=\"http://www.w3.org/2000/svg\"></svg>\n"
      "<div id=\"tip\"></div>\n";
  page += "<script type=\"application/json\" id=\"headstart-data\">" + data + "</script>\n";
  page += std::string("<script>") + embedded::kViewerScript + "</script>\n</body></html>\n";
  return page;
}

}  // namespace headstart

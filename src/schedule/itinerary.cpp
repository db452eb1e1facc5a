#include "headstart/schedule/itinerary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {
constexpr double kNoPath = std::numeric_limits<double>::infinity();
}  // namespace

std::vector<ItineraryStop> itinerary(const Instance& instance, const Schedule& schedule) {
  if (static_cast<int>(schedule.tasks.size()) != instance.numTasks()) return {};
  return itinerary(instance, schedule, validateSchedule(instance, schedule));
}

std::vector<ItineraryStop> itinerary(const Instance& instance, const Schedule& schedule,
                                     const ValidationReport& report) {
  const int A = instance.numAgents(), T = instance.numTasks();
  std::vector<ItineraryStop> out;
  if (static_cast<int>(schedule.tasks.size()) != T) return out;
  auto stop = [&](int agent, int k) {
    const ScheduledTask& s = schedule.tasks[k];
    ItineraryStop st;
    st.agent = agent >= 0 ? instance.agent(agent).id : std::string();
    st.task = instance.task(k).id;
    st.start = s.start;
    st.finish = s.finish;
    st.deadline = instance.task(k).deadlineSeconds;
    st.late = std::max(0.0, s.finish - st.deadline);
    st.feasible = report.tasks[k].feasible;
    if (!st.feasible && !report.tasks[k].reasons.empty()) st.problem = report.tasks[k].reasons[0];
    return st;
  };
  const auto seqs = agentSequences(schedule, A);
  for (int i = 0; i < A; ++i) {
    double freeAt = 0.0;
    int prev = -1, order = 0;
    for (const int k : seqs[i]) {
      ItineraryStop st = stop(i, k);
      st.order = ++order;
      st.travel = prev < 0 ? instance.travelFromStart(i, k) : instance.travelBetween(i, prev, k);
      st.arrival = freeAt + st.travel;
      st.wait = std::isfinite(st.arrival) ? std::max(0.0, st.start - st.arrival) : kNoPath;
      out.push_back(std::move(st));
      freeAt = std::max(freeAt, schedule.tasks[k].finish);
      prev = k;
    }
  }
  for (int k = 0; k < T; ++k)
    if (schedule.tasks[k].agent < 0 || schedule.tasks[k].agent >= A) {
      ItineraryStop st = stop(-1, k);
      st.travel = st.arrival = st.wait = kNoPath;
      out.push_back(std::move(st));
    }
  return out;
}

namespace {

// A text cell; quoted where it holds a comma, a quote or a line end. A cell a spreadsheet
// would take for a formula (its first character =, +, -, @, a tab or a carriage return: an
// id such as "=HYPERLINK(...)") gets a leading apostrophe, which spreadsheets show as text.
std::string csvField(const std::string& raw) {
  const bool formula =
      !raw.empty() && std::string_view("=+-@\t\r").find(raw[0]) != std::string_view::npos;
  const std::string s = formula ? "'" + raw : raw;
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csvNumber(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "";
}

std::string clock(double v) {
  return std::isfinite(v) ? fmt::format("{:.1f}", v) : "-";
}

}  // namespace

std::string itineraryCsv(const std::vector<ItineraryStop>& stops, const MomentText& clock) {
  std::string out =
      "agent,order,task,travel,arrival,wait,start,finish,deadline,late,feasible,problem";
  out += clock ? ",arrival_clock,start_clock,finish_clock,deadline_clock\n" : "\n";
  auto moment = [&](double v) { return std::isfinite(v) ? clock(v) : std::string(); };
  for (const ItineraryStop& s : stops) {
    out +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", csvField(s.agent), s.order,
                    csvField(s.task), csvNumber(s.travel), csvNumber(s.arrival), csvNumber(s.wait),
                    csvNumber(s.start), csvNumber(s.finish), csvNumber(s.deadline),
                    csvNumber(s.late), s.feasible ? "yes" : "no", csvField(s.problem));
    if (clock)
      out += fmt::format(",{},{},{},{}", moment(s.arrival), moment(s.start), moment(s.finish),
                         moment(s.deadline));
    out += "\n";
  }
  return out;
}

std::string itineraryTable(const std::vector<ItineraryStop>& stops, const MomentText& clockText,
                           const TableUnit& unit) {
  const auto clock = [&unit](double v) { return headstart::clock(v / unit.seconds); };
  std::size_t wa = 5, wt = 4;
  for (const ItineraryStop& s : stops) {
    wa = std::max(wa, s.agent.size());
    wt = std::max(wt, s.task.size());
  }
  auto moment = [&](double v) { return clockText && std::isfinite(v) ? clockText(v) : clock(v); };
  std::string out = fmt::format(
      "{:<{}}  {:>3}  {:<{}}  {:>8}  {:>8}  {:>7}  {:>8}  {:>8}  {:>8}  {}\n", "agent", wa, "#",
      "task", wt, "travel", "arrive", "wait", "start", "finish", "deadline", "late");
  for (const ItineraryStop& s : stops)
    out += fmt::format(
        "{:<{}}  {:>3}  {:<{}}  {:>8}  {:>8}  {:>7}  {:>8}  {:>8}  {:>8}  {}\n",
        s.agent.empty() ? std::string("(none)") : s.agent, wa,
        s.order > 0 ? std::to_string(s.order) : std::string("-"), s.task, wt, clock(s.travel),
        moment(s.arrival), clock(s.wait), moment(s.start), moment(s.finish), moment(s.deadline),
        s.feasible ? std::string()
                   : (s.late > 0 ? fmt::format("{:.1f} {} late", s.late / unit.seconds, unit.name)
                                 : std::string("no")) +
                         (s.problem.empty() ? "" : ": " + s.problem));
  const std::string unitWords = unit.name == "s"     ? "seconds"
                                : unit.name == "min" ? "minutes"
                                : unit.name == "h"   ? "hours"
                                                     : unit.name;
  if (clockText)
    out += "(travel and wait in " + unitWords + "; the other times by the clock)\n";
  else if (unit.name != "s")
    out += "(times in " + unitWords + ")\n";
  return out;
}

}  // namespace headstart

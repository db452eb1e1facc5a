#include "info.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "headstart/core/error.hpp"
#include "headstart/io/import.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/schedule/itinerary.hpp"
#include "headstart/schedule/validator.hpp"

namespace headstart::cli {

std::string describeInstance(const Instance& inst, const Schedule* witness) {
  const auto& d = inst.data();
  std::string out;
  out += fmt::format("instance {} (fingerprint {})\n", d.name.empty() ? "(unnamed)" : d.name,
                     inst.fingerprint());
  if (d.provenance.seed)
    out += fmt::format("  seed         {}\n", *d.provenance.seed);
  else if (const auto s = d.provenance.other.find("seed"); s != d.provenance.other.end())
    out += fmt::format("  seed         {}\n", s->second);
  // A user's travel-time matrix: the positions are a layout made from the times, and the
  // speeds are not used.
  const bool given = inst.travelGiven();
  if (inst.positionsToScale())
    out += fmt::format("  site         {} x {} m, {} obstacles\n", d.siteWidthMeters,
                       d.siteHeightMeters, d.obstacles.size());
  else
    out += "  site         a layout from your travel times (not to scale; for pictures)\n";
  double smin = INFINITY, smax = 0;
  for (const auto& a : d.agents)
    smin = std::min(smin, a.speedMps), smax = std::max(smax, a.speedMps);
  if (given)
    out += fmt::format("  agents       {} (travel times from your matrix)\n", inst.numAgents());
  else
    out += fmt::format("  agents       {} (speeds {:.2f} to {:.2f} m/s)\n", inst.numAgents(), smin,
                       smax);
  if (const auto clock = importedTime(d.provenance))
    out += fmt::format("  times        seconds from {} (the import's numbers in {})\n",
                       clockText(clock->originSeconds), enumName(clock->unit));
  int capable = 0;
  for (int i = 0; i < inst.numAgents(); ++i)
    for (int k = 0; k < inst.numTasks(); ++k) capable += inst.canDo(i, k);
  out += fmt::format("  tasks        {} ({:.0f}% of agent-task pairs possible)\n", inst.numTasks(),
                     100.0 * capable / (inst.numAgents() * inst.numTasks()));
  double wmin = INFINITY, wmax = 0, wsum = 0;
  for (const auto& t : d.tasks) {
    const double w = t.deadlineSeconds - t.releaseSeconds;
    wmin = std::min(wmin, w), wmax = std::max(wmax, w), wsum += w;
  }
  const Provenance& units = d.provenance;
  out += fmt::format("  windows      {} to {} wide (mean {}), latest deadline {}\n",
                     userLength(units, wmin), userLength(units, wmax),
                     userLength(units, wsum / inst.numTasks()),
                     userMoment(units, inst.latestDeadline()));

  out += fmt::format("  order        {} constraints\n", d.order.size());
  if (inst.hasTravel()) {
    const auto& tr = inst.travel();
    out += fmt::format("  travel       {} planner, {} footprints, {} bending paths\n", tr.planner,
                       tr.footprintRadiiMeters.size(), tr.paths.size());
  } else {
    out += "  travel       none (a site file: run `headstart plan` to add it)\n";
  }
  if (witness && inst.hasTravel()) {
    const ValidationReport r = validateSchedule(inst, *witness);
    out += fmt::format("  witness      makespan {}, {}\n", userLength(d.provenance, r.makespan),
                       r.feasible ? "feasible" : "INFEASIBLE");
  }
  return out;
}

nlohmann::json instanceSummary(const Instance& inst, const Schedule* witness) {
  const auto& d = inst.data();
  int capable = 0;
  for (int i = 0; i < inst.numAgents(); ++i)
    for (int k = 0; k < inst.numTasks(); ++k) capable += inst.canDo(i, k);
  double wmin = INFINITY, wmax = 0, wsum = 0;
  for (const auto& t : d.tasks) {
    const double w = t.deadlineSeconds - t.releaseSeconds;
    wmin = std::min(wmin, w), wmax = std::max(wmax, w), wsum += w;
  }
  double smin = INFINITY, smax = 0;
  for (const auto& a : d.agents)
    smin = std::min(smin, a.speedMps), smax = std::max(smax, a.speedMps);
  nlohmann::json j = {
      {"kind", "instance"},
      {"name", d.name},
      {"fingerprint", inst.fingerprint()},
      {"site",
       {{"width", d.siteWidthMeters},
        {"height", d.siteHeightMeters},
        {"obstacles", d.obstacles.size()}}},
      {"agents", inst.numAgents()},
      {"speeds", {smin, smax}},
      {"tasks", inst.numTasks()},
      {"possible_pairs_share", static_cast<double>(capable) / (inst.numAgents() * inst.numTasks())},
      {"windows", {{"min", wmin}, {"max", wmax}, {"mean", wsum / inst.numTasks()}}},
      {"latest_deadline", inst.latestDeadline()},
      {"order_constraints", d.order.size()},
      {"provenance", provenanceToJson(d.provenance)}};
  if (inst.hasTravel()) {
    const auto& tr = inst.travel();
    j["travel"] = {{"planner", tr.planner},
                   {"footprints", tr.footprintRadiiMeters.size()},
                   {"bending_paths", tr.paths.size()}};
  } else {
    j["travel"] = nullptr;
  }
  if (witness && inst.hasTravel()) {
    const ValidationReport r = validateSchedule(inst, *witness);
    j["witness"] = {{"makespan", r.makespan}, {"feasible", r.feasible}};
  }
  return j;
}

std::string describeModel(const std::string& path, const std::string& name,
                          const nlohmann::json& training) {
  auto num = [](const nlohmann::json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
  };
  auto base = [](const nlohmann::json& j, const char* key) {
    if (!j.contains(key) || !j[key].is_string()) return std::string("?");
    const std::string s = j[key].get<std::string>();
    const auto p = std::filesystem::path(s).lexically_normal();
    return p.filename().empty() ? p.parent_path().filename().string() : p.filename().string();
  };
  std::string out = fmt::format("model {} ({})\n", name, path);
  // Stages nest the one they started from (bc_training); print them oldest first.
  std::vector<const nlohmann::json*> stages;
  for (const nlohmann::json* st = &training; st && st->is_object();
       st = st->contains("bc_training") ? &(*st)["bc_training"] : nullptr)
    stages.push_back(st);
  for (std::size_t n = stages.size(); n-- > 0;) {
    const nlohmann::json& stage = *stages[n];
    const int number = static_cast<int>(stages.size() - n);
    const std::string kind = stage.value("kind", std::string("?"));
    if (kind == "rl") {
      // The pipeline's terms, when a stage had them (older records have neither).
      std::string pipeline;
      if (num(stage, "feasible_weight") > 0)
        pipeline += fmt::format(", feasible weight {}", num(stage, "feasible_weight"));
      if (num(stage, "violation_weight") > 0)
        pipeline += fmt::format(", violation weight {}", num(stage, "violation_weight"));
      if (num(stage, "pipeline_weight") > 0)
        pipeline +=
            fmt::format(", pipeline weight {} ({} LNS sub-MILPs)", num(stage, "pipeline_weight"),
                        stage.value("pipeline_iterations", 0LL));
      out += fmt::format(
          "  stage {}      REINFORCE fine-tuning of {}: {} iterations (best {}), {} samples, "
          "validation score {:.4f}, solver weight {}{}\n",
          number, base(stage, "init"), stage.value("iterations", 0),
          stage.value("best_iteration", 0), stage.value("samples", 0),
          num(stage, "validation_score"), num(stage, "solver_weight"), pipeline);
    } else if (kind == "neighbourhood selector") {
      out += fmt::format(
          "  stage {}      neighbourhood selector (predicts neighbourhood-scores): best epoch {}, "
          "{} training and {} held-out rounds, held-out top-1 {:.3f} (uniform choice {:.3f}); "
          "hidden {}, layers {}\n",
          number, stage.value("best_epoch", 0), stage.value("train_rounds", 0),
          stage.value("validation_rounds", 0), num(stage, "validation_top1"),
          num(stage, "chance_top1"), stage.value("hidden", 0), stage.value("layers", 0));
    } else if (kind == "bc")
      out += fmt::format(
          "  stage {}      behaviour cloning: {} epochs (best {}), validation accuracy {:.3f}, "
          "{:.0f}% feasible, score {:.4f}; hidden {}, layers {}\n",
          number, stage.value("epochs", 0), stage.value("best_epoch", 0),
          num(stage, "validation_accuracy"), 100 * num(stage, "validation_feasible"),
          num(stage, "validation_score"), stage.value("hidden", 0), stage.value("layers", 0));
    else
      out += fmt::format("  stage {}      {}\n", number, stage.dump());
  }
  out += fmt::format(
      "  data         {} instances from \"{}\"{}, validation share {}\n",
      training.value("instances", 0),
      training.contains("samples") ? base(training, "samples") : base(training, "expert"),
      training.contains("expert_fingerprint")
          ? " (fingerprint " + training["expert_fingerprint"].get<std::string>() + ")"
          : std::string(),
      num(training, "validation_fraction"));
  if (training.contains("provenance"))
    out += fmt::format("  trained      commit {}, {}\n",
                       training["provenance"].value("commit", std::string("?")),
                       training["provenance"].value("cpu", std::string("?")));
  out += "  (info --json prints the whole record)\n";
  return out;
}

// A schedule file for a person: its method, status, makespan and verdict, then each agent's
// stops from its routes (the file alone: deadlines are the instance's, so they show as "-"),
// then the tasks the validator found late or out of order.
ScheduleSummary describeScheduleDocument(const nlohmann::json& document, const std::string& path) {
  const JsonNode root(document, "");
  ScheduleSummary out;
  std::map<std::string, std::string> problems;
  const JsonNode validation = root.at("validation");
  const JsonNode violations = validation.at("violations");
  for (std::size_t n = 0; n < violations.arraySize(); ++n) {
    const JsonNode v = violations.at(n);
    const JsonNode reasons = v.at("reasons");
    problems[v.at("task").string()] = reasons.arraySize() > 0 ? reasons.at(0).string() : "";
  }
  const JsonNode routes = root.at("routes");
  for (std::size_t a = 0; a < routes.arraySize(); ++a) {
    const JsonNode route = routes.at(a);
    const std::string agent = route.at("agent").string();
    const JsonNode stops = route.at("stops");
    for (std::size_t n = 0; n < stops.arraySize(); ++n) {
      const JsonNode st = stops.at(n);
      ItineraryStop s;
      s.agent = agent;
      s.order = static_cast<int>(n) + 1;
      s.task = st.at("task").string();
      s.travel = st.at("travel").numberOrNullAsInfinity();
      s.arrival = st.at("arrival").numberOrNullAsInfinity();
      s.wait = st.at("wait").numberOrNullAsInfinity();
      s.start = st.at("start").number();
      s.finish = st.at("finish").number();
      s.deadline = NAN;  // the instance's
      if (const auto p = problems.find(s.task); p != problems.end()) {
        s.feasible = false;
        s.problem = p->second;
      }
      out.stops.push_back(std::move(s));
    }
  }
  const long long feasibleTasks = validation.at("feasible_tasks").integer();
  const long long tasks = validation.at("tasks").integer();
  // The unit the instance was imported in, as solve recorded it (seconds otherwise).
  TableUnit unit;
  if (root.has("time_unit")) {
    const std::string u = root.at("time_unit").string();
    if (u == "min") unit = {60.0, "min"};
    if (u == "h") unit = {3600.0, "h"};
  }
  const auto length = [&unit](double seconds) {
    return fmt::format("{:.2f} {}", seconds / unit.seconds, unit.name);
  };
  // The clock time of second 0 where the instance had clock times: moments as clock times.
  MomentText clock;
  std::string finishedAt;
  if (root.has("time_origin")) {
    const std::string text = root.at("time_origin").string();
    const auto origin = clockSeconds(text);
    if (!origin)
      throw InputError(
          fmt::format("{}: time_origin: \"{}\" is not a clock time (HH:MM:SS)", path, text));
    clock = [o = *origin](double seconds) { return clockText(o + seconds); };
    finishedAt = ", at " + clock(root.at("makespan").number());
  }
  out.text = fmt::format(
      "schedule     {}\n  instance     {}\n  method       {}{}\n  makespan     {} "
      "(the last finish{})\n  feasible     {} of {} tasks{}\n",
      path, root.has("instance") ? root.at("instance").at("name").string() : std::string("?"),
      root.at("method").string(),
      root.has("status") ? fmt::format(" ({})", root.at("status").string()) : std::string(),
      length(root.at("makespan").number()), finishedAt, feasibleTasks, tasks,
      validation.at("feasible").boolean() ? " (the schedule is feasible)" : "");
  // The result contract (files written since issue 44): the bound, its kind and the gap.
  if (root.has("bound_kind")) {
    const double bound = root.at("bound").numberOrNullAsInfinity();
    const double gap = root.has("gap") ? root.at("gap").numberOrNullAsInfinity() : INFINITY;
    std::string kind = root.at("bound_kind").string();
    if (root.has("bound_engine"))
      kind = fmt::format("{} {}", kind, root.at("bound_engine").string());
    out.text += fmt::format(
        "  bound        {}{}\n",
        std::isfinite(bound) ? fmt::format("{} ({})", length(bound), kind) : std::string("none"),
        std::isfinite(gap) ? fmt::format(", gap {:.2f}%", 100 * gap) : std::string());
    if (root.has("bound_note"))
      out.text += "  note         " + root.at("bound_note").string() + "\n";
  }
  out.text += "\n";
  out.text += itineraryTable(out.stops, clock, unit);
  if (!problems.empty()) {
    out.text += fmt::format("\n{} tasks not as the instance asks:\n", problems.size());
    for (const auto& [task, why] : problems) out.text += fmt::format("  {}: {}\n", task, why);
  }
  return out;
}

}  // namespace headstart::cli

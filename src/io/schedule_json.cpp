#include "headstart/io/schedule_json.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/schedule/itinerary.hpp"
#include "headstart/schedule/validator.hpp"

namespace headstart {

using nlohmann::json;

namespace {

json validationJson(const Instance& instance, const ValidationReport& report) {
  const QualityScore score = qualityScore(instance, report);
  json violations = json::array();
  for (int k = 0; k < instance.numTasks(); ++k)
    if (!report.tasks[k].feasible) {
      json details = json::array();
      for (const Violation& v : report.tasks[k].violations) {
        json d = {{"kind", v.kind}, {"amount", v.amount}};
        if (!v.other.empty()) d["other"] = v.other;
        details.push_back(d);
      }
      violations.push_back({{"task", instance.task(k).id},
                            {"reasons", report.tasks[k].reasons},
                            {"details", details}});
    }
  return {{"feasible", report.feasible},
          {"feasible_tasks", report.numFeasible},
          {"tasks", instance.numTasks()},
          {"makespan", report.makespan},
          {"score", {{"raw", score.raw}, {"normalized", score.normalized}}},
          {"violations", violations}};
}

json routesJson(const Instance& instance, const std::vector<ItineraryStop>& stops) {
  json routes = json::array();
  auto numberOrNull = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  std::size_t n = 0;
  for (int i = 0; i < instance.numAgents(); ++i) {
    json agentStops = json::array();
    for (; n < stops.size() && stops[n].agent == instance.agent(i).id; ++n)
      agentStops.push_back({{"task", stops[n].task},
                            {"travel", numberOrNull(stops[n].travel)},
                            {"arrival", numberOrNull(stops[n].arrival)},
                            {"wait", numberOrNull(stops[n].wait)},
                            {"start", stops[n].start},
                            {"finish", stops[n].finish}});
    routes.push_back({{"agent", instance.agent(i).id}, {"stops", agentStops}});
  }
  return routes;
}

}  // namespace

json validationToJson(const Instance& instance, const Schedule& schedule) {
  return validationJson(instance, validateSchedule(instance, schedule));
}

json routesToJson(const Instance& instance, const Schedule& schedule) {
  if (static_cast<int>(schedule.tasks.size()) != instance.numTasks()) return json::array();
  return routesJson(instance, itinerary(instance, schedule));
}

json scheduleDocument(const Instance& instance, const Schedule& schedule, const std::string& method,
                      const json& extra) {
  json doc;
  doc["format"] = kScheduleFormat;
  doc["version"] = kScheduleFormatVersion;
  doc["instance"] = {{"name", instance.name()}, {"fingerprint", instance.fingerprint()}};
  doc["method"] = method;
  doc["tasks"] = scheduleTasksToJson(instance, schedule);
  // One validation for the routes' verdicts and the file's.
  const ValidationReport report = validateSchedule(instance, schedule);
  doc["routes"] = static_cast<int>(schedule.tasks.size()) == instance.numTasks()
                      ? routesJson(instance, itinerary(instance, schedule, report))
                      : json::array();
  const json verdict = validationJson(instance, report);
  doc["validation"] = verdict;
  doc["makespan"] = verdict["makespan"];
  doc["score"] = verdict["score"];
  for (auto it = extra.begin(); it != extra.end(); ++it) doc[it.key()] = it.value();
  return doc;
}

void writeSchedule(const std::string& path, const Instance& instance, const Schedule& schedule,
                   const std::string& method, const json& extra) {
  writeFileAtomic(path, prettyJson(scheduleDocument(instance, schedule, method, extra)));
}

ScheduleFile readSchedule(const std::string& path, const Instance& instance,
                          bool ignoreFingerprint) {
  const json doc = parseJson(readFile(path), path);
  try {
    const JsonNode root(doc, "");
    root.requireObject();
    const std::string format = root.at("format").string();
    if (format != kScheduleFormat)
      root.at("format").fail("expected \"" + std::string(kScheduleFormat) + "\", got \"" + format +
                             "\"");
    const long long version = root.at("version").integer();
    if (version != kScheduleFormatVersion)
      root.at("version").fail(fmt::format("version {} is not supported", version));
    const auto inst = root.find("instance");
    if (!inst || !inst->find("fingerprint"))
      spdlog::warn(
          "{}: names no instance fingerprint, so it cannot be matched to {}: checking "
          "it anyway",
          path, instance.name().empty() ? "the instance" : "\"" + instance.name() + "\"");
    if (inst) {
      if (auto fp = inst->find("fingerprint")) {
        const std::string f = fp->string();
        const bool sameName = inst->find("name") && inst->at("name").value().is_string() &&
                              inst->at("name").string() == instance.name();
        if (f != instance.fingerprint() && ignoreFingerprint)
          spdlog::warn(
              "{}: fingerprint {} is not the instance's ({}): checking it anyway "
              "(--ignore-fingerprint)",
              path, f, instance.fingerprint());
        else if (f != instance.fingerprint() && sameName)
          fp->fail(fmt::format(
              "fingerprint {} is not that of instance \"{}\" ({}): the schedule names this "
              "instance, so either the instance changed since, or the file predates "
              "fingerprints that cover the travel data (headstart before December 2026); "
              "check it anyway with `headstart validate INSTANCE SCHEDULE "
              "--ignore-fingerprint`, or solve again",
              f, instance.name(), instance.fingerprint()));
        else if (f != instance.fingerprint())
          fp->fail(
              fmt::format("this schedule belongs to another instance (fingerprint {}, the "
                          "instance given has {}); if it was written for this one by an older "
                          "headstart, `headstart validate INSTANCE SCHEDULE "
                          "--ignore-fingerprint` checks it anyway",
                          f, instance.fingerprint()));
      }
    }
    ScheduleFile file;
    file.method = root.has("method") ? root.at("method").string() : "";
    file.schedule = scheduleTasksFromJson(root.at("tasks").value(), instance, "tasks");
    file.document = doc;
    return file;
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace headstart

// The schedule file format (JSON, versioned): see docs/formats.md. A schedule names the
// instance it belongs to by fingerprint, so one for another instance is refused.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "headstart/world/instance.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

inline constexpr const char* kScheduleFormat = "headstart-schedule";
inline constexpr int kScheduleFormatVersion = 1;

struct ScheduleFile {
  Schedule schedule;
  std::string method;
  nlohmann::json document;  ///< the whole file, for fields other commands added
};

/// Reads a schedule for `instance`; errors name the file, the field and the value.
ScheduleFile readSchedule(const std::string& path, const Instance& instance,
                          bool ignoreFingerprint = false);

/// The document: format, instance fingerprint, method, tasks, the validator's verdict,
/// makespan, score, plus `extra` members (solver statistics and the like).
nlohmann::json scheduleDocument(const Instance& instance, const Schedule& schedule,
                                const std::string& method, const nlohmann::json& extra);
void writeSchedule(const std::string& path, const Instance& instance, const Schedule& schedule,
                   const std::string& method,
                   const nlohmann::json& extra = nlohmann::json::object());

/// Each agent's stops in order: task, travel from the previous stop (or the start), arrival,
/// wait before the start, start, finish (seconds). The agent leaves a stop when it finishes.
nlohmann::json routesToJson(const Instance& instance, const Schedule& schedule);

/// The validator's report as JSON (used in schedule files and by `validate --json`).
nlohmann::json validationToJson(const Instance& instance, const Schedule& schedule);

}  // namespace headstart

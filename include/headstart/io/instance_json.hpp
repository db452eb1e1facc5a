// The instance file format (JSON, versioned): see docs/formats.md.
// A site file is an instance without "travel"; `headstart plan` adds it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "headstart/world/instance.hpp"

namespace headstart {

inline constexpr const char* kInstanceFormat = "headstart-instance";
inline constexpr int kInstanceFormatVersion = 1;

/// An instance's provenance as its file holds it ({"seed", "generator", ...} and every
/// other entry as read), and back: a known entry of another type is kept among the others.
nlohmann::json provenanceToJson(const Provenance& provenance);
Provenance provenanceFromJson(const nlohmann::json& object);

nlohmann::json instanceToJson(const Instance& instance);
/// Reads and validates; errors name `source`, the field path and the value. `bestEffort`
/// accepts tasks that can never be on time (InstanceData::bestEffort: the on-time objective).
Instance instanceFromJson(const nlohmann::json& document, const std::string& source,
                          bool bestEffort = false);

Instance readInstance(const std::string& path, bool bestEffort = false);
/// Atomic write (temporary file, then rename).
void writeInstance(const std::string& path, const Instance& instance);
std::string instanceToText(const Instance& instance);

nlohmann::json scheduleTasksToJson(const Instance& instance, const Schedule& schedule);
/// Reads [{"task": id, "agent": id, "start": s, "finish": f}, ...] against `instance`.
Schedule scheduleTasksFromJson(const nlohmann::json& tasks, const Instance& instance,
                               const std::string& path);

}  // namespace headstart

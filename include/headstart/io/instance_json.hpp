// The instance file format (JSON, versioned): see docs/formats.md.
// A site file is an instance without "travel"; `headstart plan` adds it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include <optional>

#include "headstart/world/instance.hpp"

namespace headstart {

inline constexpr const char* kInstanceFormat = "headstart-instance";
inline constexpr int kInstanceFormatVersion = 1;

/// An instance's provenance as its file holds it ({"seed", "generator", ...} and every
/// other entry as read), and back: a known entry of another type is kept among the others.
nlohmann::json provenanceToJson(const Provenance& provenance);
Provenance provenanceFromJson(const nlohmann::json& object);

/// An instance file: the instance and, where the file holds one, its `witness`, a schedule
/// known to be feasible (the generator's), read against the instance. Not part of the
/// instance or its fingerprint: the bench's and evaluate's reference of last resort.
struct InstanceFile {
  Instance instance;
  std::optional<Schedule> witness;
};

/// The file's JSON; with `witness`, its member of that name.
nlohmann::json instanceToJson(const Instance& instance, const Schedule* witness = nullptr);
/// Reads and validates; errors name `source`, the field path and the value. `bestEffort`
/// accepts tasks that can never be on time (InstanceData::bestEffort: the on-time objective).
InstanceFile instanceFileFromJson(const nlohmann::json& document, const std::string& source,
                                  bool bestEffort = false);
/// The same without the witness.
Instance instanceFromJson(const nlohmann::json& document, const std::string& source,
                          bool bestEffort = false);

InstanceFile readInstanceFile(const std::string& path, bool bestEffort = false);
Instance readInstance(const std::string& path, bool bestEffort = false);
/// Atomic write (temporary file, then rename), with the witness where one is given.
void writeInstance(const std::string& path, const Instance& instance,
                   const Schedule* witness = nullptr);
std::string instanceToText(const Instance& instance, const Schedule* witness = nullptr);

nlohmann::json scheduleTasksToJson(const Instance& instance, const Schedule& schedule);
/// Reads [{"task": id, "agent": id, "start": s, "finish": f}, ...] against `instance`.
Schedule scheduleTasksFromJson(const nlohmann::json& tasks, const Instance& instance,
                               const std::string& path);

}  // namespace headstart

// Human summaries of instances.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headstart/schedule/itinerary.hpp"
#include "headstart/world/instance.hpp"

namespace headstart::cli {

/// An instance's summary for a person (`info`); with the file's witness, its makespan.
std::string describeInstance(const Instance& instance, const Schedule* witness = nullptr);
/// The summary as JSON (`info --json`).
nlohmann::json instanceSummary(const Instance& instance, const Schedule* witness = nullptr);
/// A model file's training record, stage by stage (latest first), readable.
std::string describeModel(const std::string& path, const std::string& name,
                          const nlohmann::json& training);

/// A schedule file (`info SCHEDULE`): its summary and itinerary as text, and the stops.
struct ScheduleSummary {
  std::string text;
  std::vector<ItineraryStop> stops;
};
/// From the file alone (its routes and the validator's verdict); InputError naming the field
/// of a document that lacks one.
ScheduleSummary describeScheduleDocument(const nlohmann::json& document, const std::string& path);

}  // namespace headstart::cli

// Human summaries of instances.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "headstart/world/instance.hpp"

namespace headstart::cli {

std::string describeInstance(const Instance& instance);
/// The summary as JSON (`info --json`).
nlohmann::json instanceSummary(const Instance& instance);
/// A model file's training record, stage by stage (latest first), readable.
std::string describeModel(const std::string& path, const std::string& name,
                          const nlohmann::json& training);

}  // namespace headstart::cli

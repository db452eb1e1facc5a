// The methods' typed reports (headstart/methods/reports.hpp) and auto's plan as JSON: the
// `head_start`, `rollouts` and `plan` members of schedule files, and what Python's Result
// gives as dicts (docs/formats.md names every field).
#pragma once

#include <nlohmann/json.hpp>

#include "headstart/methods/method.hpp"
#include "headstart/methods/reports.hpp"

namespace headstart {

nlohmann::json toJson(const RolloutReport& report);
/// Only the stages that ran; an empty report is null.
nlohmann::json toJson(const HeadStartReport& report);
/// {"method", "start", "policy_rollouts", "sequencing_columns", "threshold", "solver",
/// "reason", "model" (a learned start's file name)}.
nlohmann::json toJson(const AutoPlan& plan);

}  // namespace headstart

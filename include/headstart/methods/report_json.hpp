// The methods' typed reports (headstart/methods/reports.hpp) and auto's plan as JSON: the
// `head_start`, `rollouts`, `escalation` and `plan` members of schedule files, and what Python's
// Result gives as dicts (docs/formats.md names every field).
#pragma once

#include <nlohmann/json.hpp>

#include "headstart/methods/method.hpp"
#include "headstart/methods/reports.hpp"

namespace headstart {

nlohmann::json toJson(const RolloutReport& report);
/// Only the stages that ran; an empty report is null.
nlohmann::json toJson(const HeadStartReport& report);
/// {"from", "to", "at", "first": {"status", "objective", "bound", "nodes"}, "status",
/// "objective", "bound", "nodes", "start_makespan", "cutoff", "improved", "seconds"}: the
/// second engine's solve and how the first's ended (the `escalation` member of schedule files).
nlohmann::json toJson(const EscalationReport& report);
/// {"method", "start", "policy_rollouts", "sequencing_columns", "threshold", "solver",
/// "reason", "model" (a learned start's file name)}.
nlohmann::json toJson(const AutoPlan& plan);

}  // namespace headstart

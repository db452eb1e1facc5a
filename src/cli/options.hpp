// Option groups shared by several commands, so that each option has one name, one default
// and one description everywhere.
#pragma once

#include <CLI/CLI.hpp>

#include "headstart/gen/generator.hpp"

namespace headstart::cli {

void addGeneratorOptions(CLI::App* cmd, GeneratorParams& params);
void addPlannerOptions(CLI::App* cmd, PlannerOptions& options, std::string& plannerName);
/// Applies --planner NAME after parsing.
void applyPlannerName(PlannerOptions& options, const std::string& plannerName);

}  // namespace headstart::cli

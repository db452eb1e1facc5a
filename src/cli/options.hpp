// Option groups shared by several commands, so that each option has one name, one default
// and one description everywhere.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "headstart/gen/generator.hpp"

namespace headstart::cli {

void addGeneratorOptions(CLI::App* cmd, GeneratorParams& params);
void addPlannerOptions(CLI::App* cmd, PlannerOptions& options, std::string& plannerName);
/// Applies --planner NAME after parsing.
void applyPlannerName(PlannerOptions& options, const std::string& plannerName);

/// Where a command's instances come from: a folder of instance files, or N generated ones
/// (seeds seed .. seed + N - 1) written into OUT/instances.
struct InstanceSource {
  std::string dir;
  int generate = 0;
  std::uint64_t seed = 1;
  GeneratorParams params;
};
/// --instances DIR | --generate N, --seed and the generator options.
void addInstanceSourceOptions(CLI::App* cmd, InstanceSource& source);
/// The instance files, sorted; generates the missing ones into outDir/instances.
std::vector<std::string> resolveInstances(InstanceSource& source, const std::string& outDir);
/// --model NAME=FILE options (NAME a learned policy: bc, bcrl) as a map; throws InputError.
std::map<std::string, std::string> parseModelOptions(const std::vector<std::string>& options);
/// Throws InputError when seeds seed .. seed + count - 1 would wrap past 2^64 - 1.
void requireSeedRange(std::uint64_t seed, int count);
/// Throws InputError for NaN or an infinity given to any floating-point option of the app or
/// its subcommands (CLI11's ranges let NaN through), and for a negative unsigned option.
void refuseBadNumbers(const CLI::App& app);
/// Reads an instance file; a site without travel data is planned first (the visibility
/// planner, deterministic, so the same site always gives the same instance and fingerprint),
/// saying so on the log.
Instance readPlannedInstance(const std::string& path);
/// Splits "a,b,c" (empty items dropped).
std::vector<std::string> splitList(const std::string& text);
/// The names joined by `separator` (for help texts and default lists).
std::string joinNames(const std::vector<std::string>& names, const std::string& separator = ", ");

}  // namespace headstart::cli

// Option groups shared by several commands, so that each option has one name, one default
// and one description everywhere.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "headstart/core/error.hpp"
#include "headstart/core/option_registry.hpp"
#include "headstart/core/option_set.hpp"
#include "headstart/gen/generator.hpp"

namespace headstart::cli {

/// The spec of a registered option: the core registry's, else the method options'.
const OptionSpec& registeredSpec(const std::string& name);

/// An option of the registry (headstart/core/option_registry.hpp): its name, its help (with
/// `note` appended for what it means in this command), its range or choices, the default
/// shown. `alias` is a second name (e.g. solve's --seed for --solver-seed).
template <class T>
CLI::Option* addRegistered(CLI::App* cmd, const std::string& name, T& target,
                           const std::string& note = "", const std::string& alias = "") {
  const OptionSpec& s = registeredSpec(name);
  const std::string flags = "--" + name + (alias.empty() ? "" : ",--" + alias);
  CLI::Option* o = cmd->add_option(flags, target, note.empty() ? s.help : s.help + "; " + note);
  if (s.type == OptionType::Choice)
    o->check(CLI::IsMember(s.choices));
  else if (s.type == OptionType::Integer)
    o->check(CLI::Range(static_cast<long long>(s.min), static_cast<long long>(s.max)));
  else
    o->check(CLI::Range(s.min, s.max));
  return o->capture_default_str();
}

/// Every option of a bound set as a flag of the command (--NAME), writing into `target` (whose
/// values are the defaults shown), checked as it is parsed; `notes` adds a line to an option's
/// help by name, `only` (when not empty) keeps those names.
template <class T>
void addOptionSet(CLI::App* cmd, const OptionSet<T>& set, T& target,
                  const std::map<std::string, std::string>& notes = {},
                  const std::vector<std::string>& only = {}) {
  for (const BoundOption<T>& o : set.options()) {
    const OptionSpec& s = o.spec;
    if (!only.empty() && std::find(only.begin(), only.end(), s.name) == only.end()) continue;
    const auto note = notes.find(s.name);
    const std::string help = note == notes.end() ? s.help : s.help + "; " + note->second;
    const BoundOption<T>* bound = &o;
    if (s.type == OptionType::Flag) {
      cmd->add_flag_callback(
          "--" + s.name, [bound, &target] { bound->set(target, true); }, help);
      continue;
    }
    CLI::Option* opt = cmd->add_option_function<std::string>(
        "--" + s.name,
        [bound, &target](const std::string& text) {
          try {
            bound->set(target, parseOptionText(bound->spec, text, "--" + bound->spec.name));
          } catch (const InputError& e) {
            throw CLI::ValidationError(e.what());
          }
        },
        help);
    const std::string shown = optionValueText(o.get(target));
    opt->default_str(shown.empty() ? "\"\"" : shown);
    if (s.type == OptionType::Choice) {
      std::string names;
      for (const std::string& c : s.choices)
        if (!c.empty()) names += (names.empty() ? "" : "|") + c;
      opt->type_name(names);
    } else {
      opt->type_name(s.type == OptionType::Integer ? "INT"
                     : s.type == OptionType::Real  ? "FLOAT"
                                                   : "TEXT");
    }
  }
}

/// docs/options.md: the method options (solve's flags, Python's solve keywords, schedule
/// files' settings) with their defaults, bench's different defaults, then the other shared
/// options.
std::string optionsPage();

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
Instance readPlannedInstance(const std::string& path, bool bestEffort = false);
/// Splits "a,b,c" (empty items dropped).
std::vector<std::string> splitList(const std::string& text);
/// The names joined by `separator` (for help texts and default lists).
std::string joinNames(const std::vector<std::string>& names, const std::string& separator = ", ");

}  // namespace headstart::cli

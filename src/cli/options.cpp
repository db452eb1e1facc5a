#include "options.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>

#include <spdlog/spdlog.h>

#include "headstart/bench/bench.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/motion/planner.hpp"

namespace headstart::cli {

const OptionSpec& registeredSpec(const std::string& name) {
  for (const OptionSpec& s : optionRegistry())
    if (s.name == name) return s;
  if (const auto* o = methodOptions().find(name)) return o->spec;
  return optionSpec(name);  // throws: a programming error
}

std::string optionsPage() {
  std::vector<OptionSpec> specs;
  std::vector<std::string> defaults;
  for (const auto& o : methodOptions().options()) {
    specs.push_back(o.spec);
    defaults.push_back(optionValueText(o.defaultValue));
  }
  std::string benchDefaults;
  for (const auto& o : benchOptionSet().options())
    if (const auto* m = methodOptions().find(o.spec.name);
        m && optionValueText(m->defaultValue) != optionValueText(o.defaultValue))
      benchDefaults +=
          fmt::format("- `--{}`: {} (solve: {})\n", o.spec.name, optionValueText(o.defaultValue),
                      optionValueText(m->defaultValue));
  std::vector<OptionSpec> others;
  for (const OptionSpec& s : optionRegistry())
    if (!methodOptions().find(s.name)) others.push_back(s);
  return "# Options\n\nEvery option is defined once, bound to the field it sets "
         "(`headstart/core/option_set.hpp`; each stage's options in its own source file, "
         "docs/architecture.md): the command line, Python's keywords, the JSON records and this "
         "page are built from those definitions, with the same names, defaults, ranges and "
         "choices. This page is the output of `headstart help options`.\n\n"
         "## Method options\n\n`headstart solve` takes each as `--NAME`; Python's "
         "`headstart.solve` as the keyword FIELD; schedule files record them under "
         "`settings`.\n\n" +
         optionsMarkdown(specs, defaults) +
         "\n## bench\n\n`headstart bench` takes the stages' options (start, lns, proof, "
         "prediction, trust region, escalation) and the time limit as folder settings, kept in "
         "OUT/settings.json. Its defaults differ here:\n\n" +
         benchDefaults + "\n## Other shared options\n\n" + optionsMarkdown(others);
}

void addPlannerOptions(CLI::App* cmd, PlannerOptions& options, std::string& plannerName) {
  addRegistered(cmd, "planner", plannerName);
  cmd->add_option("--planner-seed", options.seed, "seed of the roadmap planner's sampler")
      ->capture_default_str();
  addRegistered(cmd, "milestones", options.roadmapMilestones);
}

void applyPlannerName(PlannerOptions& options, const std::string& plannerName) {
  options.kind = *plannerKindFromString(plannerName);
}

Instance readPlannedInstance(const std::string& path, bool bestEffort) {
  Instance inst = readInstance(path, bestEffort);
  if (inst.hasTravel()) return inst;
  spdlog::info(
      "{}: a site without travel data: planning it first (visibility planner; "
      "`headstart plan {} --out FILE` saves the planned instance)",
      path, path);
  try {
    return planInstance(inst, PlannerOptions{});
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

void addGeneratorOptions(CLI::App* cmd, GeneratorParams& p) {
  // --family sets four knobs; any of them given on the command line wins over it.
  auto family = std::make_shared<std::string>();
  std::string names;
  std::vector<std::string> known;
  for (const SiteFamily& f : siteFamilies()) {
    names += (names.empty() ? "" : "|") + f.name;
    known.push_back(f.name);
  }
  cmd->add_option("--family", *family,
                  "a named family of sites (" + names +
                      "; docs/guide.md, \"Families of sites\"): its release and deadline slack, "
                      "precedence density "
                      "and skill probability, each overridden where given")
      ->check(CLI::IsMember(known));
  cmd->parse_complete_callback([cmd, family, &p] {
    if (family->empty()) return;
    const GeneratorParams given = p;
    // An unknown name is left to --family's own check (a parse error, exit 2).
    const auto& all = siteFamilies();
    if (std::none_of(all.begin(), all.end(),
                     [&](const SiteFamily& f) { return f.name == *family; }))
      return;
    applySiteFamily(p, *family);
    if (cmd->count("--release-slack")) p.releaseSlack = given.releaseSlack;
    if (cmd->count("--deadline-slack")) p.deadlineSlack = given.deadlineSlack;
    if (cmd->count("--precedence-density")) p.precedenceDensity = given.precedenceDensity;
    if (cmd->count("--skill-probability")) p.skillProbability = given.skillProbability;
  });
  addRegistered(cmd, "agents", p.numAgents);
  addRegistered(cmd, "tasks", p.numTasks);
  addRegistered(cmd, "obstacles", p.numObstacles);
  addRegistered(cmd, "release-slack", p.releaseSlack);
  addRegistered(cmd, "deadline-slack", p.deadlineSlack);
  addRegistered(cmd, "precedence-density", p.precedenceDensity);
  addRegistered(cmd, "skill-probability", p.skillProbability);
  addRegistered(cmd, "site-width", p.siteWidthMeters);
  addRegistered(cmd, "site-height", p.siteHeightMeters);
}

void addInstanceSourceOptions(CLI::App* cmd, InstanceSource& src) {
  auto* group = cmd->add_option_group("instances", "where the instances come from");
  group->add_option("--instances", src.dir, "folder of instance files (*.json)");
  group->add_option("--generate", src.generate, "generate this many instances into OUT/instances")
      ->check(CLI::Range(1, 100000));
  group->require_option(0, 1);
  addGeneratorOptions(cmd, src.params);
  cmd->add_option("--seed", src.seed, "seed of the first generated instance")
      ->capture_default_str();
}

void requireSeedRange(std::uint64_t seed, int count) {
  if (count > 0 && seed > std::numeric_limits<std::uint64_t>::max() - (count - 1))
    throw InputError(fmt::format("--seed: {} with {} instances runs past the largest seed {}", seed,
                                 count, std::numeric_limits<std::uint64_t>::max()));
}

void refuseBadNumbers(const CLI::App& app) {
  for (const CLI::Option* opt : app.get_options()) {
    const std::string type = opt->get_type_name();
    // CLI11 reads "-1" into an unsigned option as 2^64 - 1.
    // CLI11 reads "-1" into an unsigned option as 2^64 - 1, and a number past 2^64 - 1 as
    // 2^64 - 1 too (strtoull saturates); the same goes for the signed integers' ends.
    const bool isUnsigned = type.rfind("UINT", 0) == 0;
    if (isUnsigned)
      for (const std::string& text : opt->results())
        if (text.find('-') != std::string::npos)
          throw InputError(opt->get_name() + ": " + text + " must not be negative");
    if (isUnsigned || type.rfind("INT", 0) == 0)
      for (const std::string& text : opt->results()) {
        const char* b = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
        const char* e = text.data() + text.size();
        if (b == e || (*b != '-' && !std::isdigit(static_cast<unsigned char>(*b)))) continue;
        bool overflow = false;
        if (isUnsigned) {
          std::uint64_t v = 0;
          overflow = std::from_chars(b, e, v).ec == std::errc::result_out_of_range;
        } else {
          long long v = 0;
          overflow = std::from_chars(b, e, v).ec == std::errc::result_out_of_range;
        }
        if (overflow)
          throw InputError(
              fmt::format("{}: {} is out of range (at most {})", opt->get_name(), text,
                          isUnsigned ? std::to_string(std::numeric_limits<std::uint64_t>::max())
                                     : std::to_string(std::numeric_limits<long long>::max())));
      }
    if (type.rfind("FLOAT", 0) != 0) continue;
    for (const std::string& text : opt->results()) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end != text.c_str() && *end == '\0' && !std::isfinite(v))
        throw InputError(opt->get_name() + ": " + text + " is not a finite number");
    }
  }
  for (const CLI::App* sub : app.get_subcommands()) refuseBadNumbers(*sub);
}

std::vector<std::string> resolveInstances(InstanceSource& src, const std::string& outDir) {
  namespace fs = std::filesystem;
  std::vector<std::string> paths;
  if (src.generate > 0) {
    src.params.validate();
    requireSeedRange(src.seed, src.generate);
    const fs::path dir = fs::path(outDir) / "instances";
    for (int n = 0; n < src.generate; ++n) {
      const std::uint64_t seed = src.seed + static_cast<std::uint64_t>(n);
      const std::string path = (dir / fmt::format("site-{}.json", seed)).string();
      if (!fs::exists(path)) {
        const GeneratedInstance g = generateWithWitness(src.params, seed);
        writeInstance(path, g.instance, &g.witness);
      }
      paths.push_back(path);
    }
    return paths;
  }
  if (!fs::is_directory(src.dir)) throw InputError("--instances: " + src.dir + " is not a folder");
  requireOutputNotInput(outDir, {src.dir});
  for (const auto& e : fs::directory_iterator(src.dir))
    if (e.path().extension() == ".json") paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) throw InputError("--instances: no .json files in " + src.dir);
  return paths;
}

std::map<std::string, std::string> parseModelOptions(const std::vector<std::string>& options) {
  std::map<std::string, std::string> models;
  for (const auto& m : options) {
    const auto eq = m.find('=');
    if (eq == std::string::npos || !isLearnedPolicy(m.substr(0, eq)))
      throw InputError("--model: \"" + m + "\" (expected bc=FILE or bcrl=FILE)");
    models[m.substr(0, eq)] = m.substr(eq + 1);
  }
  return models;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace headstart::cli

namespace headstart::cli {

std::string joinNames(const std::vector<std::string>& names, const std::string& separator) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : separator) + n;
  return out;
}

}  // namespace headstart::cli

#include "headstart/core/option_registry.hpp"

#include <charconv>
#include <cstdlib>
#include "headstart/core/option_set.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "headstart/core/error.hpp"

namespace headstart {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

OptionSpec integer(std::string name, std::string field, double lo, double hi, std::string help,
                   std::string group) {
  return {std::move(name), std::move(field), OptionType::Integer, lo, hi, {},
          std::move(help), std::move(group)};
}
OptionSpec real(std::string name, std::string field, double lo, double hi, std::string help,
                std::string group) {
  return {std::move(name), std::move(field), OptionType::Real, lo, hi, {},
          std::move(help), std::move(group)};
}
OptionSpec choice(std::string name, std::string field, std::vector<std::string> choices,
                  std::string help, std::string group) {
  return {std::move(name),    std::move(field), OptionType::Choice, -kInf, kInf,
          std::move(choices), std::move(help),  std::move(group)};
}

std::vector<OptionSpec> build() {
  std::vector<OptionSpec> r = {
      // The MILP and its solver.
      choice("solver", "solver", {"cbc", "glpk", "highs", "cpsat"},
             "engine: a MILP solver, or CP-SAT's scheduling model (--method milp)", "solver"),
      choice("formulation", "formulation", {"paper", "strong"},
             "the MILP: paper (C1-C10 as printed) or strong (tightened big-M constants and "
             "bounds, the same optimum)",
             "solver"),
      choice("objective", "objective", {"makespan", "total-completion", "on-time"},
             "makespan, total-completion, or on-time (best effort for an over-constrained site: "
             "as many tasks on time as possible, then the makespan; the MILP)",
             "solver"),
      real("time-limit", "time_limit", 0.01, 1e7, "time limit, seconds", "solver"),
      integer("solver-seed", "solver_seed", 0, 1 << 30, "the solver's random seed", "solver"),
      integer("solver-log", "solver_log", 0, 1, "0 quiet, 1 the solver's log on stderr", "solver"),
      real("head-start-time", "head_start_time", 0, 1e6,
           "lns+milp: seconds of LNS before the proof (within the time limit)", "solver"),
      real("repair-time", "repair_time", 0.01, 1e6, "repair's own time limit, seconds", "solver"),
      integer("threads", "threads", 1, 256,
              "threads: CBC's; worker processes of the LNS and of the sampled rollouts "
              "(--policy-rollouts); torch's for training",
              "solver"),
      real("gap", "gap", 0, 1,
           "stop when the best schedule is within this relative gap of a proven bound, "
           "(makespan - bound) / makespan (0: prove optimality)",
           "solver"),
      integer("node-limit", "node_limit", 0, 1125899906842624.0,
              "stop the MILP after this many branch-and-bound nodes (0: none)", "solver"),
      real("progress-every", "progress_every", 0, 1e6,
           "a progress line this often while a MILP or LNS runs, seconds (0: none)", "solver"),
      integer("jobs", "jobs", 1, 1024, "worker processes", "runs"),
      // The generator.
      integer("agents", "agents", 1, 500, "number of agents", "generator"),
      integer("tasks", "tasks", 1, 2000, "number of tasks", "generator"),
      integer("obstacles", "obstacles", 0, 200, "buildings and stockpiles to place", "generator"),
      real("release-slack", "release_slack", 0, 100,
           "releases: witness start minus U * slack * witness makespan", "generator"),
      real("deadline-slack", "deadline_slack", 0, 100,
           "deadlines: witness finish plus U * slack * witness makespan", "generator"),
      real("precedence-density", "precedence_density", 0, 1,
           "chance that a task gets a predecessor", "generator"),
      real("skill-probability", "skill_probability", 0, 1,
           "chance that an agent can do a given task", "generator"),
      real("site-width", "site_width", 30, 1e5, "site width, metres", "generator"),
      real("site-height", "site_height", 30, 1e5, "site height, metres", "generator"),
      // Planning.
      choice("planner", "planner", {"visibility", "roadmap"},
             "motion planner for travel times: visibility (exact shortest paths) or roadmap "
             "(OMPL PRM*, sampling-based)",
             "planner"),
      integer("milestones", "roadmap_milestones", 10, 1e6, "roadmap size (roadmap planner)",
              "planner"),
      // The learned policies.
      integer("hidden", "hidden", 4, 512, "hidden width of the network", "training"),
      integer("layers", "layers", 0, 8, "graph attention layers", "training"),
      integer("epochs", "epochs", 1, 100000, "most epochs", "training"),
      integer("patience", "patience", 0, 100000, "stop after this many epochs without improvement",
              "training"),
      integer("batch", "batch", 1, 4096, "instances per gradient step", "training"),
      real("lr", "learning_rate", 1e-8, 1.0, "Adam learning rate", "training"),
      real("weight-decay", "weight_decay", 0, 1, "Adam weight decay", "training"),
      real("validation", "validation_fraction", 0, 0.9,
           "share of instances held out for validation", "training"),
      integer("policy-rollouts", "policy_rollouts", 1, 10000,
              "the learned policies (bc, bcrl) and cedf: the best of the greedy schedule and "
              "N - 1 sampled ones by the validator (feasible and shortest first, else least "
              "violated; their time counts); 1: the greedy one",
              "policies"),
      real("heuristic-temperature", "heuristic_temperature", 0.01, 100,
           "cedf's sampled rollouts of --policy-rollouts: tasks and agents drawn with weight "
           "exp(-(deadline or finish - the smallest) / (T x mean fastest duration))",
           "policies"),
      real("policy-temperature", "policy_temperature", 0.01, 100,
           "learned policies: the softmax temperature of the sampled rollouts of "
           "--policy-rollouts",
           "policies"),
      // Pictures.
      integer("width", "width", 200, 10000, "picture width in pixels (labels scale with it)",
              "pictures"),
  };
  std::stable_sort(r.begin(), r.end(), [](const OptionSpec& a, const OptionSpec& b) {
    return a.group != b.group ? a.group < b.group : a.name < b.name;
  });
  return r;
}

std::string label(const OptionSpec& s, const std::string& where) {
  return where.empty() ? s.field : where + ": " + s.field;
}

std::string rangeText(const OptionSpec& s) {
  if (s.type == OptionType::Choice) {
    std::vector<std::string> shown;
    for (const std::string& c : s.choices) shown.push_back(c.empty() ? "\"\" (none)" : c);
    return fmt::format("{}", fmt::join(shown, ", "));
  }
  return fmt::format("{} .. {}", formatNumber(s.min), formatNumber(s.max));
}

}  // namespace

const std::vector<OptionSpec>& optionRegistry() {
  static const std::vector<OptionSpec> registry = build();
  return registry;
}

const OptionSpec& optionSpec(const std::string& key) {
  for (const OptionSpec& s : optionRegistry())
    if (s.name == key || s.field == key) return s;
  throw std::out_of_range("optionSpec: no registered option \"" + key + "\"");
}

void requireInRange(const std::string& key, double value, const std::string& where) {
  const OptionSpec& s = optionSpec(key);
  const bool integral = s.type != OptionType::Integer || std::floor(value) == value;
  if (!std::isfinite(value) || value < s.min || value > s.max || !integral)
    throw InputError(fmt::format("{} must be {}in [{}, {}], not {}", label(s, where),
                                 s.type == OptionType::Integer ? "an integer " : "",
                                 formatNumber(s.min), formatNumber(s.max), formatNumber(value)));
}

void requireChoice(const std::string& key, const std::string& value, const std::string& where) {
  const OptionSpec& s = optionSpec(key);
  if (std::find(s.choices.begin(), s.choices.end(), value) == s.choices.end())
    throw InputError(fmt::format("{} must be one of {}, not \"{}\"", label(s, where),
                                 fmt::join(s.choices, ", "), value));
}

std::string optionsMarkdown() {
  return optionsMarkdown(optionRegistry());
}

std::string optionsMarkdown(const std::vector<OptionSpec>& specs,
                            const std::vector<std::string>& defaults) {
  const bool withDefaults = !defaults.empty();
  std::string out = withDefaults ? "| option | JSON field | type | default | range or choices | "
                                   "what it is |\n|---|---|---|---|---|---|\n"
                                 : "| option | JSON field | type | range or choices | what it "
                                   "is |\n|---|---|---|---|---|\n";
  std::string group;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const OptionSpec& s = specs[i];
    if (s.group != group) {
      group = s.group;
      out += fmt::format("| **{}** | | | |{} |\n", group, withDefaults ? " |" : "");
    }
    const char* type = s.type == OptionType::Integer ? "integer"
                       : s.type == OptionType::Real  ? "number"
                       : s.type == OptionType::Flag  ? "flag"
                       : s.type == OptionType::Text  ? "text"
                                                     : "choice";
    const std::string range =
        s.type == OptionType::Flag || s.type == OptionType::Text ? std::string() : rangeText(s);
    if (withDefaults)
      out += fmt::format("| `--{}` | `{}` | {} | `{}` | {} | {} |\n", s.name, s.field, type,
                         defaults[i].empty() ? "\"\"" : defaults[i], range, s.help);
    else
      out +=
          fmt::format("| `--{}` | `{}` | {} | {} | {} |\n", s.name, s.field, type, range, s.help);
  }
  return out;
}

std::string optionValueText(const OptionValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const long long* i = std::get_if<long long>(&v)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&v)) return formatNumber(*d);
  return std::get<std::string>(v);
}

void checkOptionValue(const OptionSpec& s, const OptionValue& v, const std::string& label) {
  const std::string who = label.empty() ? s.field : label;
  auto wrongType = [&](const char* what) {
    throw InputError(fmt::format("{} must be {}, not {}", who, what, optionValueText(v)));
  };
  switch (s.type) {
    case OptionType::Flag:
      if (!std::holds_alternative<bool>(v)) wrongType("true or false");
      return;
    case OptionType::Text:
      if (!std::holds_alternative<std::string>(v)) wrongType("a string");
      return;
    case OptionType::Choice: {
      const std::string* text = std::get_if<std::string>(&v);
      if (!text)
        throw InputError(
            fmt::format("{} must be one of {}, not {}", who, rangeText(s), optionValueText(v)));
      if (std::find(s.choices.begin(), s.choices.end(), *text) == s.choices.end())
        throw InputError(fmt::format("{} must be one of {}, not \"{}\"{}", who, rangeText(s), *text,
                                     didYouMean(*text, s.choices)));
      return;
    }
    case OptionType::Integer:
    case OptionType::Real: {
      double x = 0;
      if (const long long* i = std::get_if<long long>(&v))
        x = static_cast<double>(*i);
      else if (const double* d = std::get_if<double>(&v))
        x = *d;
      else
        wrongType(s.type == OptionType::Integer ? "an integer" : "a number");
      const bool integral = s.type != OptionType::Integer || std::holds_alternative<long long>(v);
      if (!std::isfinite(x))
        throw InputError(fmt::format("{}: {} is not a finite number (it must be in [{}, {}])", who,
                                     optionValueText(v), formatNumber(s.min), formatNumber(s.max)));
      if (x < s.min || x > s.max || !integral)
        throw InputError(fmt::format("{} must be {}in [{}, {}], not {}", who,
                                     s.type == OptionType::Integer ? "an integer " : "",
                                     formatNumber(s.min), formatNumber(s.max), optionValueText(v)));
      return;
    }
  }
}

OptionValue parseOptionText(const OptionSpec& s, const std::string& text,
                            const std::string& label) {
  const std::string who = label.empty() ? s.field : label;
  OptionValue v;
  switch (s.type) {
    case OptionType::Flag:
      if (text == "true" || text == "1" || text == "on")
        v = true;
      else if (text == "false" || text == "0" || text == "off")
        v = false;
      else
        throw InputError(fmt::format("{} must be true or false, not \"{}\"", who, text));
      break;
    case OptionType::Integer: {
      long long i = 0;
      const char* b = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
      const char* e = text.data() + text.size();
      const auto [end, ec] = std::from_chars(b, e, i);
      if (ec == std::errc::result_out_of_range)
        throw InputError(fmt::format("{} must be an integer in [{}, {}], not {}", who,
                                     formatNumber(s.min), formatNumber(s.max), text));
      if (ec != std::errc() || end != e || b == e)
        throw InputError(fmt::format("{} must be an integer, not \"{}\"", who, text));
      v = i;
      break;
    }
    case OptionType::Real: {
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size())
        throw InputError(fmt::format("{} must be a number, not \"{}\"", who, text));
      v = d;
      break;
    }
    default:
      v = text;
  }
  checkOptionValue(s, v, label);
  return v;
}

}  // namespace headstart

// generate, plan, render, info: making sites, planning travel, looking at them.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include "commands.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/progress.hpp"
#include "headstart/io/import.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/learn/hood_selector.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/render/render.hpp"
#include "headstart/render/viewer.hpp"
#include "headstart/schedule/validator.hpp"
#include "info.hpp"
#include "options.hpp"

namespace headstart::cli {

Command addGenerate(CLI::App& app) {
  auto* cmd = app.add_subcommand("generate", "generate seeded construction-like instances");
  struct Opts {
    GeneratorParams params;
    std::string planner = "visibility";
    std::uint64_t seed = 0;
    int count = 1;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  addGeneratorOptions(cmd, o->params);
  addPlannerOptions(cmd, o->params.planner, o->planner);
  cmd->add_option("--seed", o->seed, "seed of the first instance (instance n uses seed + n)")
      ->required();
  cmd->add_option("--count", o->count, "number of instances")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "output: a .json file for one instance, else a folder of site-SEED.json files")
      ->required();
  return [o] {
    applyPlannerName(o->params.planner, o->planner);
    o->params.validate();
    requireSeedRange(o->seed, o->count);
    const bool single =
        o->count == 1 && (o->out == "-" || std::filesystem::path(o->out).extension() == ".json");
    std::optional<Progress> progress;
    if (!single) progress.emplace("generate", o->count);
    for (int n = 0; n < o->count; ++n) {
      const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(n);
      const std::string path =
          single ? o->out
                 : (std::filesystem::path(o->out) / fmt::format("site-{}.json", seed)).string();
      const GeneratedInstance g = generateWithWitness(o->params, seed);
      writeInstance(path, g.instance, &g.witness);
      if (progress) progress->update(n + 1);
      if (single) spdlog::info("wrote {}", path);
    }
    if (!single) spdlog::info("wrote {} instances to {}", o->count, o->out);
    return 0;
  };
}

Command addPlan(CLI::App& app) {
  auto* cmd = app.add_subcommand("plan", "add collision-free travel data to a hand-written site");
  struct Opts {
    std::string site, out, planner = "visibility";
    PlannerOptions options;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("SITE", o->site, "site file (an instance without travel)")->required();
  cmd->add_option("--out", o->out, "instance file to write")->required();
  addPlannerOptions(cmd, o->options, o->planner);
  return [o] {
    applyPlannerName(o->options, o->planner);
    requireOutputNotInput(o->out, {o->site});
    const Instance site = readInstance(o->site);
    std::vector<Unreachable> unreachable;
    Instance planned = [&] {
      try {
        return planInstance(site, o->options, &unreachable);
      } catch (const InputError& e) {
        throw InputError(o->site + ": " + e.what());
      }
    }();
    for (const auto& u : unreachable)
      if (site.task(u.task).durationSeconds[u.agent] != kCannotDo)
        spdlog::warn("agent \"{}\" (radius {} m) has no collision-free path to task \"{}\"",
                     site.agent(u.agent).id, site.agent(u.agent).radiusMeters,
                     site.task(u.task).id);
    writeInstance(o->out, planned);
    spdlog::info("wrote {} ({} planner, {} footprints)", o->out, o->planner,
                 planned.travel().footprintRadiiMeters.size());
    return 0;
  };
}

Command addImport(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import",
      "make an instance from your own data: a folder of CSV files (agents.csv, tasks.csv, "
      "order.csv, site.json, travel.csv or travel.TYPE.csv) or one JSON document; with a "
      "travel-time matrix it is used as given, else the site is planned (docs/formats.md, "
      "\"Import\")");
  struct Opts {
    std::string source, out, name, planner = "visibility";
    ImportOptions options;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("SOURCE", o->source, "folder of CSV files, or an import .json")->required();
  cmd->add_option("--out", o->out, "instance file to write")->required();
  cmd->add_option("--name", o->name, "the instance's name (default: the folder's or file's)");
  addPlannerOptions(cmd, o->options.planner, o->planner);
  cmd->add_option("--time-unit", o->options.timeUnit,
                  "CSV folders: the unit of plain numbers in time cells (releases, deadlines, "
                  "durations, waits, travel times); a clock time HH:MM[:SS] is read as such")
      ->transform(CLI::CheckedTransformer(std::map<std::string, TimeUnit>{
          {"s", TimeUnit::Seconds}, {"min", TimeUnit::Minutes}, {"h", TimeUnit::Hours}}))
      ->default_str("s");
  cmd->add_option("--time-origin", o->options.timeOrigin,
                  "CSV folders: the clock time (HH:MM[:SS]) that is second 0 of the plan "
                  "(default: the earliest clock time among the releases and deadlines)");
  return [o] {
    applyPlannerName(o->options.planner, o->planner);
    requireOutputNotInput(o->out, {o->source});
    o->options.name = o->name;
    o->options.bestEffort = true;  // said below; solve refuses them but with --objective on-time
    const Instance inst = importInstance(o->source, o->options);
    writeInstance(o->out, inst);
    if (!inst.neverOnTime().empty()) {
      std::vector<std::string> ids;
      for (const int k : inst.neverOnTime()) ids.push_back(inst.task(k).id);
      spdlog::warn(
          "{} of {} tasks can never be on time (a window shorter than the fastest duration): "
          "{}; solve schedules this instance only with --objective on-time, those tasks late",
          ids.size(), inst.numTasks(), fmt::join(ids, ", "));
    }
    if (const std::string& how = inst.data().provenance.travel;
        how.find("not metric as given") != std::string::npos)
      spdlog::warn("{}: the travel matrix breaks the triangle inequality; {}", o->source,
                   how.substr(how.find("not metric as given: ") + 21));
    const TravelData& tr = inst.travel();
    const auto clock = importedTime(inst.data().provenance);
    const std::string time =
        clock ? fmt::format("; times in seconds from {} (numbers read in {})",
                            clockText(clock->originSeconds), enumName(clock->unit))
              : "";
    std::cout << fmt::format(
        "imported {}: {} agents, {} tasks, {} order constraints; travel {}{}\nwrote {}\n",
        inst.name(), inst.numAgents(), inst.numTasks(), inst.order().size(),
        inst.travelGiven() ? std::string("as given (the matrix's seconds; speeds unused)")
                           : fmt::format("planned ({} planner)", tr.planner),
        time, o->out);
    return 0;
  };
}

// --time-axis for render and view: how the Gantt chart and the labels show times.
static void addTimeAxisOption(CLI::App* cmd, TimeAxis& axis) {
  cmd->add_option_function<std::string>(
         "--time-axis", [&axis](const std::string& v) { axis = *enumFromName<TimeAxis>(v); },
         "times in s, min, h, or clock (HH:MM from an import's time origin); auto: the "
         "import's clock or unit where it had one, else s")
      ->check(CLI::IsMember(enumChoices<TimeAxis>()))
      ->default_str("auto");
}

Command addRender(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render",
      "draw a site (legend, scale bar) and optionally a schedule's routes and Gantt chart");
  struct Opts {
    std::string instance, schedule, out, title;
    int width = 1100;
    bool noPaths = false, allPaths = false, ganttOnly = false;
    TimeAxis timeAxis = TimeAxis::Auto;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("INSTANCE", o->instance, "instance file")->required();
  cmd->add_option("--schedule", o->schedule, "schedule file: adds routes and a Gantt chart");
  cmd->add_option("--out", o->out, "picture: .svg, .png or .pdf")->required();
  addRegistered(cmd, "width", o->width);
  cmd->add_option("--title", o->title, "title (default: the instance's name and sizes)");
  cmd->add_flag("--no-paths", o->noPaths, "with --schedule: leave out the routes");
  cmd->add_flag("--all-paths", o->allPaths,
                "without --schedule: draw every planned task-to-task path, faintly");
  cmd->add_flag("--gantt-only", o->ganttOnly, "with --schedule: only the Gantt chart");
  addTimeAxisOption(cmd, o->timeAxis);
  return [o] {
    const Instance instance = readInstance(o->instance, true);  // late tasks are drawn late
    RenderOptions options;
    options.widthPixels = o->width;
    options.showPaths = !o->noPaths;
    options.allPaths = o->allPaths;
    options.title = o->title;
    std::optional<ScheduleFile> schedule;
    if (!o->schedule.empty()) {
      schedule = readSchedule(o->schedule, instance);
      options.schedule = &schedule->schedule;
      options.method = schedule->method;
    }
    if (o->ganttOnly && !schedule) throw InputError("render: --gantt-only needs --schedule FILE");
    options.ganttOnly = o->ganttOnly;
    options.timeAxis = o->timeAxis;
    renderInstance(instance, o->out, options);
    std::cout << "wrote " << o->out << "\n";
    return 0;
  };
}

Command addView(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "view",
      "write an interactive page (one self-contained HTML file) with the site, the routes and "
      "the Gantt charts of one or more schedules, a time slider and hover details");
  struct Opts {
    std::string instance, out, title;
    std::vector<std::string> schedules;
    std::vector<std::string> models;
    TimeAxis timeAxis = TimeAxis::Auto;
  };
  auto o = std::make_shared<Opts>();
  addTimeAxisOption(cmd, o->timeAxis);
  cmd->add_option("INSTANCE", o->instance, "instance file (a site without travel is planned first)")
      ->required();
  cmd->add_option("SCHEDULE", o->schedules,
                  "schedule files, or names of constructive methods to run here (" +
                      joinNames(methodNames(MethodKind::Constructive)) + ")")
      ->required();
  cmd->add_option("--out", o->out, "the page (.html; - for standard output)")->required();
  cmd->add_option("--title", o->title, "heading of the page (default: the instance's name)");
  cmd->add_option("--model", o->models, "NAME=FILE: the model of a learned method given by name");
  return [o] {
    if (o->out != "-") {
      std::string ext = std::filesystem::path(o->out).extension().string();
      for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".html" && ext != ".htm")
        throw InputError("--out: " + o->out +
                         ": the page is HTML: name it .html (or - for "
                         "standard output), not \"" +
                         ext + "\"");
    }
    requireOutputNotInput(o->out, [&] {
      std::vector<std::string> in = o->schedules;
      in.push_back(o->instance);
      return in;
    }());
    const Instance instance = readPlannedInstance(o->instance, true);
    const auto models = parseModelOptions(o->models);
    std::vector<ViewedSchedule> schedules;
    std::map<std::string, int> seen;
    for (const std::string& arg : o->schedules) {
      ViewedSchedule v;
      const auto method = findMethod(arg);
      if (arg != "-" && !std::filesystem::exists(arg) && method &&
          method->kind == MethodKind::Constructive) {
        v.schedule =
            constructivePolicy(arg, models.count(arg) ? models.at(arg) : "")->schedule(instance);
        v.label = arg;
      } else {
        if (arg != "-" && !std::filesystem::exists(arg))
          throw InputError(
              fmt::format("{}: no such schedule file, and not a constructive method ({})", arg,
                          joinNames(methodNames(MethodKind::Constructive))));
        ScheduleFile file = readSchedule(arg, instance);
        v.schedule = std::move(file.schedule);
        v.label = file.method.empty() ? std::filesystem::path(arg).stem().string() : file.method;
      }
      // Two schedules of one method keep apart by their file names.
      if (seen[v.label]++ > 0) v.label += fmt::format(" ({})", arg);
      schedules.push_back(std::move(v));
    }
    writeFileAtomic(o->out, viewerPage(instance, schedules, o->title, o->timeAxis));
    resultStream(o->out) << fmt::format("wrote {} ({} schedule{} of {})\n", o->out,
                                        schedules.size(), schedules.size() == 1 ? "" : "s",
                                        instance.name());
    return 0;
  };
}

Command addInfo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "info",
      "print a summary of an instance, a schedule (its itinerary: each agent's stops with "
      "travel, arrival, wait, start and finish) or how a model file (.pt) was trained");
  struct Opts {
    std::string instance;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("FILE", o->instance, "instance file, schedule file, or model file (.pt)")
      ->required();
  cmd->add_flag("--json", o->json, "print the summary as JSON");
  return [o] {
    if (std::filesystem::path(o->instance).extension() == ".pt") {
      // A policy's model, else a neighbourhood selector's (each loader names the other kind).
      std::string name, text;
      try {
        const auto policy = GnnPolicy::load(o->instance);
        name = policy->name();
        text = policy->trainingJson();
      } catch (const InputError& e) {
        if (std::string(e.what()).find(kHoodModelPredicts) == std::string::npos) throw;
        const auto selector = HoodSelector::load(o->instance);
        name = selector->name();
        text = selector->trainingJson();
      }
      const auto training = nlohmann::json::parse(text, nullptr, false);
      if (o->json || training.is_discarded() || !training.is_object())
        std::cout << (training.is_discarded() ? nlohmann::json(text)
                                              : nlohmann::json{{"kind", "model"},
                                                               {"name", name},
                                                               {"training", training}})
                         .dump(2)
                  << "\n";
      else
        std::cout << describeModel(o->instance, name, training);
      return 0;
    }
    const nlohmann::json doc = parseJson(readFile(o->instance), o->instance);
    if (doc.is_object() && doc.contains("format") && doc["format"] == kScheduleFormat) {
      ScheduleSummary summary;
      try {
        summary = describeScheduleDocument(doc, o->instance);
      } catch (const InputError& e) {
        throw InputError(o->instance + ": " + e.what());
      }
      if (!o->json) {
        std::cout << summary.text;
        return 0;
      }
      nlohmann::json stops = nlohmann::json::array();
      for (const ItineraryStop& st : summary.stops)
        stops.push_back(
            {{"agent", st.agent},
             {"order", st.order},
             {"task", st.task},
             {"travel", std::isfinite(st.travel) ? nlohmann::json(st.travel) : nullptr},
             {"arrival", std::isfinite(st.arrival) ? nlohmann::json(st.arrival) : nullptr},
             {"wait", std::isfinite(st.wait) ? nlohmann::json(st.wait) : nullptr},
             {"start", st.start},
             {"finish", st.finish},
             {"feasible", st.feasible},
             {"problem", st.problem}});
      std::cout << nlohmann::json{{"kind", "schedule"},
                                  {"method", doc.value("method", "")},
                                  {"makespan", doc.value("makespan", 0.0)},
                                  {"validation", doc["validation"]},
                                  {"itinerary", stops}}
                       .dump(2)
                << "\n";
      return 0;
    }
    const InstanceFile file = instanceFileFromJson(doc, o->instance);
    const Schedule* witness = file.witness ? &*file.witness : nullptr;
    if (o->json)
      std::cout << instanceSummary(file.instance, witness).dump(2) << "\n";
    else
      std::cout << describeInstance(file.instance, witness);
    return 0;
  };
}

}  // namespace headstart::cli

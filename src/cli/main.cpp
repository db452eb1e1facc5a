// headstart: multi-robot task allocation and scheduling with warm-started MILP solvers.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "commands.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/names.hpp"
#include "headstart/core/option_registry.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/milp/solver.hpp"
#include "options.hpp"

namespace {

// For a command line CLI11 refused: the nearest known command or option to each unknown
// word ("did you mean --time-limit?").
void suggest(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
  const CLI::App* chosen = nullptr;
  for (const CLI::App* sub : app.get_subcommands({}))
    for (int i = 1; i < argc; ++i)
      if (sub->get_name() == argv[i]) chosen = chosen ? chosen : sub;
  std::vector<std::string> options;
  auto addOptions = [&](const CLI::App* a) {
    for (const CLI::Option* o : a->get_options())
      for (const std::string& n : o->get_lnames()) options.push_back("--" + n);
  };
  addOptions(&app);
  if (chosen) addOptions(chosen);
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) == 0) {
      word = word.substr(0, word.find('='));
      if (std::find(options.begin(), options.end(), word) != options.end()) continue;
      if (const std::string s = headstart::nearestName(word, options); !s.empty())
        std::fprintf(stderr, "headstart: did you mean %s (not %s)?\n", s.c_str(), word.c_str());
    } else if (!chosen && i == 1 && word[0] != '-') {
      if (const std::string s = headstart::nearestName(word, commands); !s.empty())
        std::fprintf(stderr, "headstart: did you mean `headstart %s`?\n", s.c_str());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "headstart: schedules teams of heterogeneous robots on construction-like sites and gives "
      "MILP solvers a head start.\nRun `headstart COMMAND --help` for each command."};
  app.require_subcommand(1);
  // Global options (--log-level, --quiet) anywhere on the line, after the command too.
  app.fallthrough(true);
  app.set_version_flag("--version", [] {
    return fmt::format("headstart 0.1.0 (commit {})\n{}, {}", headstart::runProvenance().commit,
                       headstart::solverVersions(), headstart::torchVersion());
  });
  std::string logLevel = "info";
  app.add_option("--log-level", logLevel, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  bool quiet = false;
  app.add_flag("--quiet", quiet, "only warnings and errors on stderr (--log-level warn)");

  std::map<CLI::App*, headstart::cli::Command> commands;
  auto add = [&](headstart::cli::Command (*adder)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    headstart::cli::Command run = adder(app);
    commands[app.get_subcommands({})[before]] = std::move(run);
  };
  add(headstart::cli::addGenerate);
  add(headstart::cli::addPlan);
  add(headstart::cli::addImport);
  add(headstart::cli::addRender);
  add(headstart::cli::addView);
  add(headstart::cli::addInfo);
  add(headstart::cli::addSolve);
  add(headstart::cli::addValidate);
  add(headstart::cli::addExplain);
  add(headstart::cli::addExportMilp);
  add(headstart::cli::addBench);
  add(headstart::cli::addExpert);
  add(headstart::cli::addHoodSamples);
  add(headstart::cli::addTrain);
  add(headstart::cli::addEvaluate);
  add(headstart::cli::addDemo);

  // No arguments, or `headstart help [COMMAND]`: the help screen, not an error.
  std::vector<char*> args(argv, argv + argc);
  static char helpFlag[] = "--help";
  if (argc == 1 || (argc <= 3 && std::string(argv[1]) == "help")) {
    if (argc == 3 && std::string(argv[2]) == "options") {
      // The option registry (docs/options.md is this output).
      std::fputs(headstart::cli::optionsPage().c_str(), stdout);
      return 0;
    }
    if (argc == 3) {
      bool known = false;
      for (const CLI::App* sub : app.get_subcommands({}))
        known = known || sub->get_name() == argv[2];
      if (!known) {
        std::fprintf(stderr, "headstart: error: help: no command \"%s\" (run `headstart help`)\n",
                     argv[2]);
        return 2;
      }
      args = {argv[0], argv[2], helpFlag};
    } else {
      app.name("headstart");
      std::fputs(app.help().c_str(), stdout);
      return 0;
    }
  }
  argc = static_cast<int>(args.size());
  argv = args.data();
  headstart::initParallel(&argc, &argv);
  struct Finalize {
    ~Finalize() { headstart::finalizeParallel(); }
  } finalize;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    suggest(app, argc, argv);
    return 2;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("headstart"));
  spdlog::set_pattern("[%l] %v");
  spdlog::set_level(spdlog::level::from_str(quiet && logLevel == "info" ? "warn" : logLevel));
  // One intra-op thread for the learned policies: their work is small, and bench and expert
  // fork worker processes (training commands take --threads).
  headstart::setTorchThreads(1);

  try {
    headstart::cli::refuseBadNumbers(app);
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
    return 2;
  } catch (const headstart::InputError& e) {
    std::fprintf(stderr, "headstart: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "headstart: failed: %s\n", e.what());
    return 1;
  }
}

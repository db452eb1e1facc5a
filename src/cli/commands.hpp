// The subcommands of the `headstart` program. Each adds itself to the app and returns the
// function that runs it (its exit status: 0 success, 1 a negative answer, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <string>

namespace headstart::cli {

using Command = std::function<int()>;

/// Where a command prints its results: standard output, unless the output file itself goes
/// there (`--out -`), in which case the words go to standard error.
inline std::ostream& resultStream(const std::string& out) {
  return out == "-" ? std::cerr : std::cout;
}

Command addGenerate(CLI::App& app);
Command addPlan(CLI::App& app);
Command addImport(CLI::App& app);
Command addRender(CLI::App& app);
Command addView(CLI::App& app);
Command addInfo(CLI::App& app);
Command addDemo(CLI::App& app);
Command addSolve(CLI::App& app);
Command addValidate(CLI::App& app);
Command addExplain(CLI::App& app);
Command addExportMilp(CLI::App& app);
Command addBench(CLI::App& app);
Command addExpert(CLI::App& app);
Command addTrain(CLI::App& app);
Command addHoodSamples(CLI::App& app);
Command addEvaluate(CLI::App& app);

}  // namespace headstart::cli

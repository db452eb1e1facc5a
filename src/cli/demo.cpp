// demo: the main job on an embedded default, end to end.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/render/render.hpp"
#include "info.hpp"

namespace headstart::cli {

Command addDemo(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("demo", "generate a 10 x 20 site, plan it, render it, summarise it");
  struct Opts {
    std::string out = "out/demo";
    std::uint64_t seed = 1;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--seed", o->seed, "instance seed")->capture_default_str();
  return [o] {
    namespace fs = std::filesystem;
    GeneratorParams params;  // the paper's size: 10 agents x 20 tasks
    const Instance instance = generateInstance(params, o->seed);
    const std::string instancePath = (fs::path(o->out) / "instance.json").string();
    writeInstance(instancePath, instance);
    std::cout << describeInstance(instance);
    const std::string png = (fs::path(o->out) / "site.png").string();
    const std::string svg = (fs::path(o->out) / "site.svg").string();
    renderInstance(instance, png, {});
    renderInstance(instance, svg, {});
    std::cout << fmt::format("\ninstance: {}\npicture:  {} (and {})\n", instancePath, png, svg);
    return 0;
  };
}

}  // namespace headstart::cli

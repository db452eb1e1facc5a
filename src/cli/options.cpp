#include "options.hpp"

namespace headstart::cli {

void addPlannerOptions(CLI::App* cmd, PlannerOptions& options, std::string& plannerName) {
  cmd->add_option("--planner", plannerName,
                  "motion planner for travel times: visibility (exact shortest paths, default) or "
                  "roadmap (OMPL PRM*, sampling-based)")
      ->check(CLI::IsMember({"visibility", "roadmap"}))
      ->capture_default_str();
  cmd->add_option("--planner-seed", options.seed, "seed of the roadmap planner's sampler")
      ->capture_default_str();
  cmd->add_option("--milestones", options.roadmapMilestones, "roadmap size (roadmap planner)")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
}

void applyPlannerName(PlannerOptions& options, const std::string& plannerName) {
  options.kind = *plannerKindFromString(plannerName);
}

void addGeneratorOptions(CLI::App* cmd, GeneratorParams& p) {
  cmd->add_option("--agents", p.numAgents, "number of agents")
      ->check(CLI::Range(1, 500))
      ->capture_default_str();
  cmd->add_option("--tasks", p.numTasks, "number of tasks")
      ->check(CLI::Range(1, 2000))
      ->capture_default_str();
  cmd->add_option("--obstacles", p.numObstacles, "buildings and stockpiles to place")
      ->check(CLI::Range(0, 200))
      ->capture_default_str();
  cmd->add_option("--release-slack", p.releaseSlack,
                  "releases: witness start minus U * slack * witness makespan")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--deadline-slack", p.deadlineSlack,
                  "deadlines: witness finish plus U * slack * witness makespan")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--precedence-density", p.precedenceDensity,
                  "chance that a task gets a predecessor")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--skill-probability", p.skillProbability,
                  "chance that an agent can do a given task")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--site-width", p.siteWidthMeters, "site width, metres")
      ->check(CLI::Range(10.0, 1e5))
      ->capture_default_str();
  cmd->add_option("--site-height", p.siteHeightMeters, "site height, metres")
      ->check(CLI::Range(10.0, 1e5))
      ->capture_default_str();
}

}  // namespace headstart::cli

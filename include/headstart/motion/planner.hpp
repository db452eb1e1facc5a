// Collision-free travel for every pair of locations: the exact visibility-graph planner and a
// sampling-based roadmap (OMPL's PRM*), both answering all pairs at once.
#pragma once

#include "headstart/core/names.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "headstart/core/geometry.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

class FreeSpace;

enum class PlannerKind {
  Visibility,  ///< shortest paths on the visibility graph of the grown obstacles (exact)
  Roadmap,     ///< PRM* roadmap on OMPL, queried for all pairs, paths shortcut exactly
};
template <>
struct EnumNames<PlannerKind> {
  static constexpr std::array table = {std::pair{PlannerKind::Visibility, "visibility"},
                                       std::pair{PlannerKind::Roadmap, "roadmap"}};
};
const char* toString(PlannerKind kind);
std::optional<PlannerKind> plannerKindFromString(const std::string& name);

struct PlannerOptions {
  PlannerKind kind = PlannerKind::Visibility;
  std::uint64_t seed = 0;        ///< roadmap sampling seed
  int roadmapMilestones = 1500;  ///< roadmap size before the query points are added
  int pointsPerCircle = 16;      ///< vertices per full turn when growing obstacles
  /// Store the bending paths in the travel data: always, never, or (auto) up to 40 tasks.
  enum class StorePaths { Auto, Always, Never } storePaths = StorePaths::Auto;
};

/// Distances and path corners are rounded to this resolution (metres) when planned, so that
/// an instance in memory and the same instance read back from its file are identical.
inline constexpr double kPlanResolutionMeters = 1e-6;

/// Shortest collision-free paths between every pair of query points.
struct AllPairsPaths {
  int size = 0;
  std::vector<double> lengthMeters;  ///< row-major size x size; kUnreachable when none
  /// Row-major; the intermediate corners of each path. Empty (no rows at all) where the
  /// planner was asked not to keep paths (`StorePaths::Never`).
  std::vector<std::vector<Point>> via;

  double length(int from, int to) const { return lengthMeters[from * size + to]; }
  /// The whole path from `from` to `to`, endpoints included (empty when unreachable).
  /// Throws std::logic_error where the paths were not kept.
  std::vector<Point> path(const std::vector<Point>& queries, int from, int to) const;
};

/// All-pairs paths among `queries` in one footprint's free space.
AllPairsPaths planAllPairs(const FreeSpace& space, const std::vector<Point>& queries,
                           const PlannerOptions& options);

/// One location an agent cannot reach from its start.
struct Unreachable {
  int agent;
  int task;
};

/// The instance with travel data computed by the chosen planner. Unreachable (agent, task)
/// pairs are stored as such and listed in `unreachable` when given.
Instance planInstance(const Instance& site, const PlannerOptions& options,
                      std::vector<Unreachable>* unreachable = nullptr);

/// The same instance with its paths stored (planned again when the file left them out).
Instance withStoredPaths(const Instance& instance);

/// The full path that the travel data of `instance` implies (endpoints included). Needs
/// stored paths (see withStoredPaths).
std::vector<Point> travelPath(const Instance& instance, int agent, int fromTask, int toTask);
std::vector<Point> startPath(const Instance& instance, int agent, int toTask);

}  // namespace headstart

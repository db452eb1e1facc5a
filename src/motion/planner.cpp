#include "headstart/motion/planner.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "headstart/motion/free_space.hpp"

namespace headstart {

namespace detail {
AllPairsPaths planVisibility(const FreeSpace& space, const std::vector<Point>& queries,
                             bool keepVia);
AllPairsPaths planRoadmap(const FreeSpace& space, const std::vector<Point>& queries,
                          std::uint64_t seed, int milestones);
}  // namespace detail

const char* toString(PlannerKind kind) {
  return enumName(kind);
}

std::optional<PlannerKind> plannerKindFromString(const std::string& name) {
  return enumFromName<PlannerKind>(name);
}

std::vector<Point> AllPairsPaths::path(const std::vector<Point>& queries, int from, int to) const {
  if (length(from, to) == kUnreachable) return {};
  if (via.empty()) throw std::logic_error("AllPairsPaths::path: the paths were not kept");
  std::vector<Point> out{queries[from]};
  const auto& v = via[from * size + to];
  out.insert(out.end(), v.begin(), v.end());
  if (from != to) out.push_back(queries[to]);
  return out;
}

AllPairsPaths planAllPairs(const FreeSpace& space, const std::vector<Point>& queries,
                           const PlannerOptions& options) {
  if (options.kind == PlannerKind::Visibility)
    return detail::planVisibility(space, queries,
                                  options.storePaths != PlannerOptions::StorePaths::Never);
  return detail::planRoadmap(space, queries, options.seed, options.roadmapMilestones);
}

namespace {
double roundToResolution(double v) {
  if (v == kUnreachable) return v;
  return std::round(v / kPlanResolutionMeters) / (1.0 / kPlanResolutionMeters);
}
std::vector<Point> rounded(std::vector<Point> pts) {
  for (Point& p : pts) p = {roundToResolution(p.x), roundToResolution(p.y)};
  return pts;
}
}  // namespace

Instance planInstance(const Instance& site, const PlannerOptions& options,
                      std::vector<Unreachable>* unreachable) {
  const int A = site.numAgents(), T = site.numTasks();
  TravelData travel;
  const bool store = options.storePaths == PlannerOptions::StorePaths::Always ||
                     (options.storePaths == PlannerOptions::StorePaths::Auto && T <= 40);
  travel.pathsStored = store;
  travel.planner = toString(options.kind);
  travel.plannerSeed = options.kind == PlannerKind::Roadmap ? options.seed : 0;
  travel.plannerMilestones = options.kind == PlannerKind::Roadmap ? options.roadmapMilestones : 0;
  travel.agentFootprint.assign(A, -1);
  travel.startDistanceMeters.assign(static_cast<std::size_t>(A) * T, kUnreachable);
  for (int i = 0; i < A; ++i) {
    const double r = site.agent(i).radiusMeters;
    auto it = std::find(travel.footprintRadiiMeters.begin(), travel.footprintRadiiMeters.end(), r);
    if (it == travel.footprintRadiiMeters.end()) {
      travel.footprintRadiiMeters.push_back(r);
      it = travel.footprintRadiiMeters.end() - 1;
    }
    travel.agentFootprint[i] = static_cast<int>(it - travel.footprintRadiiMeters.begin());
  }
  for (int f = 0; f < static_cast<int>(travel.footprintRadiiMeters.size()); ++f) {
    const FreeSpace space(site, travel.footprintRadiiMeters[f], options.pointsPerCircle);
    std::vector<Point> queries;
    for (int k = 0; k < T; ++k) queries.push_back(site.task(k).location);
    std::vector<int> agentsHere;
    for (int i = 0; i < A; ++i)
      if (travel.agentFootprint[i] == f) {
        agentsHere.push_back(i);
        queries.push_back(site.agent(i).start);
      }
    PlannerOptions perFootprint = options;
    perFootprint.seed = options.seed + static_cast<std::uint64_t>(f);
    perFootprint.storePaths =
        store ? PlannerOptions::StorePaths::Always : PlannerOptions::StorePaths::Never;
    const AllPairsPaths all = planAllPairs(space, queries, perFootprint);
    std::vector<double> m(static_cast<std::size_t>(T) * T);
    for (int j = 0; j < T; ++j)
      for (int k = 0; k < T; ++k) {
        m[j * T + k] = roundToResolution(all.length(j, k));
        // Paths are symmetric: store j < k only.
        if (store && j < k && !all.via[j * all.size + k].empty())
          travel.paths.push_back({f, -1, j, k, rounded(all.via[j * all.size + k])});
      }
    travel.taskDistanceMeters.push_back(std::move(m));
    for (std::size_t a = 0; a < agentsHere.size(); ++a) {
      const int i = agentsHere[a];
      const int qi = T + static_cast<int>(a);
      for (int k = 0; k < T; ++k) {
        travel.startDistanceMeters[i * T + k] = roundToResolution(all.length(qi, k));
        if (store && !all.via[qi * all.size + k].empty())
          travel.paths.push_back({f, i, -1, k, rounded(all.via[qi * all.size + k])});
      }
    }
  }
  if (unreachable) {
    unreachable->clear();
    for (int i = 0; i < A; ++i)
      for (int k = 0; k < T; ++k)
        if (travel.startDistanceMeters[i * T + k] == kUnreachable) unreachable->push_back({i, k});
  }
  return site.withTravel(std::move(travel));
}

Instance withStoredPaths(const Instance& instance) {
  if (instance.travel().pathsStored) return instance;
  const TravelData& tr = instance.travel();
  PlannerOptions options;
  options.kind = plannerKindFromString(tr.planner).value_or(PlannerKind::Visibility);
  options.seed = tr.plannerSeed;
  options.storePaths = PlannerOptions::StorePaths::Always;
  if (tr.plannerMilestones > 0) options.roadmapMilestones = tr.plannerMilestones;
  // Plan the bare site again, then keep this instance's own distances (and windows).
  InstanceData site = instance.data();
  site.travel.reset();
  TravelData replanned = planInstance(Instance(site), options).travel();
  TravelData merged = tr;
  merged.paths = std::move(replanned.paths);
  merged.pathsStored = true;
  return instance.withTravel(std::move(merged));
}

namespace {
const std::vector<Point>* findVia(const Instance& instance, int footprint, int fromAgent,
                                  int fromTask, int toTask) {
  for (const PlannedPath& p : instance.travel().paths)
    if (p.footprint == footprint && p.fromAgent == fromAgent && p.toTask == toTask &&
        (fromAgent >= 0 || p.fromTask == fromTask))
      return &p.via;
  return nullptr;
}
}  // namespace

std::vector<Point> travelPath(const Instance& instance, int agent, int fromTask, int toTask) {
  const int f = instance.travel().agentFootprint[agent];
  if (instance.travelDistanceBetween(agent, fromTask, toTask) == kUnreachable) return {};
  std::vector<Point> out{instance.task(fromTask).location};
  if (fromTask < toTask) {
    if (const auto* via = findVia(instance, f, -1, fromTask, toTask))
      out.insert(out.end(), via->begin(), via->end());
  } else if (const auto* via = findVia(instance, f, -1, toTask, fromTask)) {
    out.insert(out.end(), via->rbegin(), via->rend());
  }
  out.push_back(instance.task(toTask).location);
  return out;
}

std::vector<Point> startPath(const Instance& instance, int agent, int toTask) {
  const int f = instance.travel().agentFootprint[agent];
  if (instance.travelFromStart(agent, toTask) == kUnreachable) return {};
  std::vector<Point> out{instance.agent(agent).start};
  if (const auto* via = findVia(instance, f, agent, -1, toTask))
    out.insert(out.end(), via->begin(), via->end());
  out.push_back(instance.task(toTask).location);
  return out;
}

}  // namespace headstart

#include "headstart/gen/generator.hpp"

#include "headstart/core/option_registry.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "headstart/core/error.hpp"
#include "headstart/schedule/timing.hpp"

namespace headstart {

void GeneratorParams::validate() const {
  auto range = [](const char* name, double v, double lo, double hi) {
    if (!std::isfinite(v) || v < lo || v > hi)
      failField(name, fmt::format("{} is outside [{}, {}]", formatNumber(v), formatNumber(lo),
                                  formatNumber(hi)));
  };
  // The ranges of the options a user sets come from the option registry (the CLI's too).
  auto registered = [&](const char* field, double v) {
    const OptionSpec& s = optionSpec(field);
    range(field, v, s.min, s.max);
  };
  registered("agents", numAgents);
  registered("tasks", numTasks);
  registered("obstacles", numObstacles);
  range("building_share", buildingShare, 0, 1);
  // 30 m: the default footprints (radii up to 1.5 m) may be at most 5% of the shorter side.
  registered("site_width", siteWidthMeters);
  registered("site_height", siteHeightMeters);
  range("speed_min", speedMinMps, 1e-6, 1e6);
  range("speed_max", speedMaxMps, speedMinMps, 1e6);
  if (radiiMeters.empty()) failField("radii", "needs at least one radius");
  for (double r : radiiMeters)
    range("radii", r, 0, 0.05 * std::min(siteWidthMeters, siteHeightMeters));
  registered("skill_probability", skillProbability);
  range("base_duration_min", baseDurationMinSeconds, 1e-6, 1e7);
  range("base_duration_max", baseDurationMaxSeconds, baseDurationMinSeconds, 1e7);
  range("duration_spread_min", durationSpreadMin, 1e-3, 100);
  range("duration_spread_max", durationSpreadMax, durationSpreadMin, 100);
  registered("precedence_density", precedenceDensity);
  range("wait_max", waitMaxSeconds, 0, 1e7);
  registered("release_slack", releaseSlack);
  registered("deadline_slack", deadlineSlack);
  registered("roadmap_milestones", planner.roadmapMilestones);
}

const std::vector<SiteFamily>& siteFamilies() {
  static const std::vector<SiteFamily> families = {
      {"default", 0.3, 0.3, 0.2, 0.8,
       "the paper's sites: windows at 30% of the witness's makespan, a fifth of the tasks "
       "ordered, most agents able to do most tasks"},
      {"tight", 0.05, 0.05, 0.4, 0.5,
       "narrow delivery slots (5% slack each side), a dense build order (40%), each robot "
       "able to do half the kinds of work"},
      {"ordered", 0.15, 0.15, 0.8, 0.8,
       "a long build order: most tasks wait on another (80%), windows at 15%"},
      {"specialists", 0.15, 0.15, 0.2, 0.3,
       "robots of few skills: each can do a task with probability 0.3, windows at 15%"},
      {"rush", 0.3, 0.05, 0.2, 0.8,
       "work released early (30% slack) and due at once (5%): deadlines bind, releases do "
       "not"},
  };
  return families;
}

void applySiteFamily(GeneratorParams& params, const std::string& family) {
  for (const SiteFamily& f : siteFamilies())
    if (f.name == family) {
      params.releaseSlack = f.releaseSlack;
      params.deadlineSlack = f.deadlineSlack;
      params.precedenceDensity = f.precedenceDensity;
      params.skillProbability = f.skillProbability;
      params.family = f.name;
      return;
    }
  std::string names;
  for (const SiteFamily& f : siteFamilies()) names += (names.empty() ? "" : ", ") + f.name;
  throw InputError(fmt::format("family: unknown family \"{}\" (one of {})", family, names));
}

nlohmann::json GeneratorParams::toJson() const {
  return {{"family", family},
          {"agents", numAgents},
          {"tasks", numTasks},
          {"obstacles", numObstacles},
          {"building_share", buildingShare},
          {"site_width", siteWidthMeters},
          {"site_height", siteHeightMeters},
          {"speed_min", speedMinMps},
          {"speed_max", speedMaxMps},
          {"radii", radiiMeters},
          {"skill_probability", skillProbability},
          {"base_duration_min", baseDurationMinSeconds},
          {"base_duration_max", baseDurationMaxSeconds},
          {"duration_spread_min", durationSpreadMin},
          {"duration_spread_max", durationSpreadMax},
          {"precedence_density", precedenceDensity},
          {"wait_max", waitMaxSeconds},
          {"release_slack", releaseSlack},
          {"deadline_slack", deadlineSlack},
          {"planner", toString(planner.kind)},
          {"planner_seed", planner.seed},
          {"roadmap_milestones", planner.roadmapMilestones}};
}

namespace {

Polygon building(Rng& rng, Point c) {
  const double w = rng.uniform(8.0, 22.0), h = rng.uniform(8.0, 22.0);
  const double angle = rng.bernoulli(0.5) ? 0.0 : rng.uniform(0.0, std::numbers::pi / 2);
  const double ca = std::cos(angle), sa = std::sin(angle);
  Polygon p;
  for (auto [dx, dy] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}})
    p.push_back({c.x + ca * dx * w - sa * dy * h, c.y + sa * dx * w + ca * dy * h});
  return p;
}

Polygon stockpile(Rng& rng, Point c) {
  // A convex blob: vertices at evenly spaced angles, jittered, on an ellipse.
  const double rx = rng.uniform(3.0, 7.0), ry = rx * rng.uniform(0.6, 1.0);
  const double turn = rng.uniform(0.0, 2 * std::numbers::pi);
  const int n = 8;
  Polygon p;
  for (int v = 0; v < n; ++v) {
    const double a = turn + 2 * std::numbers::pi * (v + rng.uniform(-0.2, 0.2)) / n;
    p.push_back({c.x + rx * std::cos(a), c.y + ry * std::sin(a)});
  }
  return p;
}

double clearanceTo(const std::vector<Obstacle>& obstacles, Point p) {
  double best = INFINITY;
  for (const auto& ob : obstacles) {
    if (strictlyInside(p, ob.polygon)) return 0.0;
    best = std::min(best, pointPolygonDistance(p, ob.polygon));
  }
  return best;
}

Point freePoint(Rng& rng, const GeneratorParams& params, const std::vector<Obstacle>& obstacles,
                double clearance) {
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const Point p{rng.uniform(clearance, params.siteWidthMeters - clearance),
                  rng.uniform(clearance, params.siteHeightMeters - clearance)};
    if (clearanceTo(obstacles, p) >= clearance) return p;
  }
  throw InputError(fmt::format(
      "generator: no free location with clearance {} m after 10000 tries: the site is too full "
      "(fewer obstacles or a larger site)",
      formatNumber(clearance)));
}

}  // namespace

GeneratedInstance generateWithWitness(const GeneratorParams& params, Rng& rng,
                                      const std::string& name) {
  params.validate();
  const double maxRadius = *std::max_element(params.radiiMeters.begin(), params.radiiMeters.end());
  // Gaps between obstacles (and to the boundary) let the widest agent pass, so the free space
  // of every footprint is connected and every task reachable.
  const double gap = 2.0 * maxRadius + 1.0;
  InstanceData d;
  d.name = name;
  d.siteWidthMeters = params.siteWidthMeters;
  d.siteHeightMeters = params.siteHeightMeters;

  int buildings = 0, stockpiles = 0;
  for (int o = 0; o < params.numObstacles; ++o) {
    const bool isBuilding = rng.bernoulli(params.buildingShare);
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Point c{rng.uniform(0.0, params.siteWidthMeters),
                    rng.uniform(0.0, params.siteHeightMeters)};
      Polygon poly = isBuilding ? building(rng, c) : stockpile(rng, c);
      const Box b = boundingBox(poly);
      if (b.minX < gap || b.minY < gap || b.maxX > params.siteWidthMeters - gap ||
          b.maxY > params.siteHeightMeters - gap)
        continue;
      bool clear = true;
      for (const auto& other : d.obstacles)
        if (polygonDistance(poly, other.polygon) < gap) {
          clear = false;
          break;
        }
      if (!clear) continue;
      Obstacle ob;
      ob.kind = isBuilding ? ObstacleKind::Building : ObstacleKind::Stockpile;
      ob.id = isBuilding ? fmt::format("B{}", buildings++) : fmt::format("S{}", stockpiles++);
      ob.polygon = std::move(poly);
      d.obstacles.push_back(std::move(ob));
      break;
    }
  }

  for (int i = 0; i < params.numAgents; ++i) {
    Agent a;
    a.id = fmt::format("a{}", i);
    a.speedMps = rng.uniform(params.speedMinMps, params.speedMaxMps);
    a.radiusMeters = params.radiiMeters[rng.below(params.radiiMeters.size())];
    a.start = freePoint(rng, params, d.obstacles, maxRadius + 0.5);
    d.agents.push_back(a);
  }
  for (int k = 0; k < params.numTasks; ++k) {
    Task t;
    t.id = fmt::format("t{}", k);
    t.location = freePoint(rng, params, d.obstacles, maxRadius + 0.5);
    const double base = rng.uniform(params.baseDurationMinSeconds, params.baseDurationMaxSeconds);
    bool any = false;
    for (int i = 0; i < params.numAgents; ++i) {
      const bool skilled = rng.bernoulli(params.skillProbability);
      const double spread = rng.uniform(params.durationSpreadMin, params.durationSpreadMax);
      t.durationSeconds.push_back(skilled ? base * spread : kCannotDo);
      any = any || skilled;
    }
    if (!any) {
      const auto i = rng.below(static_cast<std::uint64_t>(params.numAgents));
      t.durationSeconds[i] = base * rng.uniform(params.durationSpreadMin, params.durationSpreadMax);
    }
    t.releaseSeconds = 0.0;
    t.deadlineSeconds = kMaxTimeSeconds;  // provisional, until the witness sets the windows
    d.tasks.push_back(std::move(t));
  }
  // Order constraints: a random topological order; each task may depend on an earlier one.
  std::vector<int> perm(params.numTasks);
  for (int k = 0; k < params.numTasks; ++k) perm[k] = k;
  for (int k = params.numTasks - 1; k > 0; --k)
    std::swap(perm[k], perm[rng.below(static_cast<std::uint64_t>(k) + 1)]);
  for (int pos = 1; pos < params.numTasks; ++pos)
    if (rng.bernoulli(params.precedenceDensity)) {
      const int before = perm[rng.below(static_cast<std::uint64_t>(pos))];
      d.order.push_back({before, perm[pos], rng.uniform(0.0, params.waitMaxSeconds)});
    }

  const Instance planned = planInstance(Instance(d), params.planner);

  // Witness: a randomised list schedule that respects the order constraints.
  TimingEngine engine(planned, OrderHandling::Respect);
  while (engine.numScheduled() < params.numTasks) {
    std::vector<int> eligible;
    for (int k = 0; k < params.numTasks; ++k)
      if (!engine.scheduled(k) && engine.ready(k)) eligible.push_back(k);
    const int k = eligible[rng.below(eligible.size())];
    int bestAgent = -1;
    double bestFinish = INFINITY;
    for (int i = 0; i < params.numAgents; ++i)
      if (engine.canAppend(i, k) && engine.earliestFinish(i, k) < bestFinish) {
        bestFinish = engine.earliestFinish(i, k);
        bestAgent = i;
      }
    engine.append(bestAgent, k);
  }
  const Schedule witness = engine.schedule();
  const double cw = makespan(witness);

  InstanceData out = planned.data();
  for (int k = 0; k < params.numTasks; ++k) {
    const ScheduledTask& w = witness.tasks[k];
    out.tasks[k].releaseSeconds = std::max(0.0, w.start - rng.uniform() * params.releaseSlack * cw);
    out.tasks[k].deadlineSeconds = w.finish + rng.uniform() * params.deadlineSlack * cw;
  }
  out.provenance.generator = params.toJson().dump();
  out.provenance.obstaclesPlaced = static_cast<int>(d.obstacles.size());
  return {Instance(std::move(out)), witness};
}

GeneratedInstance generateWithWitness(const GeneratorParams& params, std::uint64_t seed) {
  Rng rng(seed);
  GeneratedInstance g = generateWithWitness(params, rng, fmt::format("site-{}", seed));
  InstanceData d = g.instance.data();
  d.provenance.seed = seed;
  return {Instance(std::move(d)), std::move(g.witness)};
}

Instance generateInstance(const GeneratorParams& params, Rng& rng, const std::string& name) {
  return generateWithWitness(params, rng, name).instance;
}

Instance generateInstance(const GeneratorParams& params, std::uint64_t seed) {
  return generateWithWitness(params, seed).instance;
}

}  // namespace headstart

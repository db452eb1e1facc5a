#include "headstart/world/instance.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "headstart/core/error.hpp"

namespace headstart {

const char* toString(ObstacleKind kind) {
  return enumName(kind);
}

std::optional<ObstacleKind> obstacleKindFromString(const std::string& name) {
  return enumFromName<ObstacleKind>(name);
}

namespace {

std::string num(double v) {
  return formatNumber(v);
}

void requireFinite(const std::string& field, double v) {
  if (!std::isfinite(v)) failField(field, num(v) + " is not a finite number");
}

void requirePositive(const std::string& field, double v) {
  requireFinite(field, v);
  if (v <= 0.0) failField(field, num(v) + " must be greater than 0");
}

void requireNonNegative(const std::string& field, double v) {
  requireFinite(field, v);
  if (v < 0.0) failField(field, num(v) + " must not be negative");
}

std::string taskField(const InstanceData& d, int k) {
  return fmt::format("tasks[{}] (\"{}\")", k, d.tasks[k].id);
}
std::string agentField(const InstanceData& d, int i) {
  return fmt::format("agents[{}] (\"{}\")", i, d.agents[i].id);
}

void requireAtMost(const std::string& field, double v, double limit, const char* unit) {
  if (std::abs(v) > limit)
    failField(field, fmt::format("{} exceeds the limit of {} {} (docs/limits.md)", num(v),
                                 num(limit), unit));
}

void requireTime(const std::string& field, double v) {
  requireFinite(field, v);
  requireAtMost(field, v, kMaxTimeSeconds, "s");
}

void requireInSite(const InstanceData& d, const std::string& field, Point p) {
  requireFinite(field + ".x", p.x);
  requireFinite(field + ".y", p.y);
  if (p.x < 0 || p.x > d.siteWidthMeters || p.y < 0 || p.y > d.siteHeightMeters)
    failField(field, fmt::format("({}, {}) lies outside the site [0, {}] x [0, {}]", num(p.x),
                                 num(p.y), num(d.siteWidthMeters), num(d.siteHeightMeters)));
}

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  }
  void value(double v) { bytes(&v, sizeof v); }
  void value(int v) { bytes(&v, sizeof v); }
  void value(const std::string& s) {
    value(static_cast<int>(s.size()));
    bytes(s.data(), s.size());
  }
};

}  // namespace

Instance::Instance(InstanceData data) : data_(std::move(data)) {
  validate();
}

Instance Instance::withTravel(TravelData travel) const {
  InstanceData d = data_;
  d.travel = std::move(travel);
  return Instance(std::move(d));
}

namespace {

// The site's size and the counts' limits (docs/limits.md).
void checkLimits(const InstanceData& d) {
  if (d.agents.size() > static_cast<std::size_t>(kMaxAgents))
    failField("agents",
              fmt::format("{} agents exceed the limit of {}", d.agents.size(), kMaxAgents));
  if (d.tasks.size() > static_cast<std::size_t>(kMaxTasks))
    failField("tasks", fmt::format("{} tasks exceed the limit of {}", d.tasks.size(), kMaxTasks));
  if (d.obstacles.size() > static_cast<std::size_t>(kMaxObstacles))
    failField("obstacles", fmt::format("{} obstacles exceed the limit of {}", d.obstacles.size(),
                                       kMaxObstacles));
  requirePositive("site.width", d.siteWidthMeters);
  requirePositive("site.height", d.siteHeightMeters);
  requireAtMost("site.width", d.siteWidthMeters, kMaxSiteMeters, "m");
  requireAtMost("site.height", d.siteHeightMeters, kMaxSiteMeters, "m");
}

// Obstacles: ids, simple polygons inside the site; each turned counter-clockwise.
void checkObstacles(InstanceData& d) {
  std::set<std::string> ids;
  for (std::size_t o = 0; o < d.obstacles.size(); ++o) {
    Obstacle& ob = d.obstacles[o];
    const std::string field = fmt::format("obstacles[{}] (\"{}\")", o, ob.id);
    if (ob.id.empty()) failField(fmt::format("obstacles[{}].id", o), "must not be empty");
    if (!ids.insert(ob.id).second)
      failField(field + ".id", "duplicate obstacle id \"" + ob.id + "\"");
    if (ob.polygon.size() < 3)
      failField(field + ".polygon",
                fmt::format("needs at least 3 vertices, has {}", ob.polygon.size()));
    for (std::size_t v = 0; v < ob.polygon.size(); ++v)
      requireInSite(d, fmt::format("{}.polygon[{}]", field, v), ob.polygon[v]);
    if (!isSimplePolygon(ob.polygon))
      failField(field + ".polygon", "is not a simple polygon (it crosses itself or has no area)");
    if (signedArea(ob.polygon) < 0) std::reverse(ob.polygon.begin(), ob.polygon.end());
  }
}

// Agents: ids, speeds and radii in range, starts in the site and clear of obstacles.
void checkAgents(const InstanceData& d) {
  const int A = static_cast<int>(d.agents.size());
  if (d.agents.empty()) failField("agents", "an instance needs at least one agent");
  std::set<std::string> ids;
  for (int i = 0; i < A; ++i) {
    const Agent& a = d.agents[i];
    const std::string field = agentField(d, i);
    if (a.id.empty()) failField(fmt::format("agents[{}].id", i), "must not be empty");
    if (!ids.insert(a.id).second) failField(field + ".id", "duplicate agent id \"" + a.id + "\"");
    requirePositive(field + ".speed", a.speedMps);
    // A denormal speed passes "> 0" yet turns every finite distance into infinite travel.
    if (a.speedMps < kMinSpeedMps || a.speedMps > kMaxSpeedMps)
      failField(field + ".speed",
                fmt::format("{} is outside [{}, {}] m/s (docs/limits.md)", num(a.speedMps),
                            num(kMinSpeedMps), num(kMaxSpeedMps)));
    requireNonNegative(field + ".radius", a.radiusMeters);
    requireAtMost(field + ".radius", a.radiusMeters, kMaxSiteMeters, "m");
    requireInSite(d, field + ".start", a.start);
    for (const Obstacle& ob : d.obstacles) {
      if (strictlyInside(a.start, ob.polygon) ||
          pointPolygonDistance(a.start, ob.polygon) < a.radiusMeters - 1e-9)
        failField(field + ".start",
                  fmt::format("({}, {}) with radius {} overlaps obstacle \"{}\"", num(a.start.x),
                              num(a.start.y), num(a.radiusMeters), ob.id));
    }
  }
}

// Tasks: ids, locations, windows and durations; returns the latest deadline.
double checkTasks(const InstanceData& d, std::vector<int>& neverOnTime) {
  const int A = static_cast<int>(d.agents.size()), T = static_cast<int>(d.tasks.size());
  if (d.tasks.empty()) failField("tasks", "an instance needs at least one task");
  std::set<std::string> ids;
  double latest = 0.0;
  for (int k = 0; k < T; ++k) {
    const Task& t = d.tasks[k];
    const std::string field = taskField(d, k);
    if (t.id.empty()) failField(fmt::format("tasks[{}].id", k), "must not be empty");
    if (!ids.insert(t.id).second) failField(field + ".id", "duplicate task id \"" + t.id + "\"");
    requireInSite(d, field + ".location", t.location);
    for (const Obstacle& ob : d.obstacles)
      if (strictlyInside(t.location, ob.polygon))
        failField(field + ".location", fmt::format("({}, {}) lies inside obstacle \"{}\"",
                                                   num(t.location.x), num(t.location.y), ob.id));
    requireNonNegative(field + ".release", t.releaseSeconds);
    requireTime(field + ".release", t.releaseSeconds);
    requireTime(field + ".deadline", t.deadlineSeconds);
    if (t.durationSeconds.size() != d.agents.size())
      failField(field + ".durations", fmt::format("has {} entries but there are {} agents",
                                                  t.durationSeconds.size(), d.agents.size()));
    double fastest = kCannotDo;
    for (int i = 0; i < A; ++i) {
      const double dur = t.durationSeconds[i];
      if (dur == kCannotDo) continue;
      requirePositive(fmt::format("{}.durations[{}]", field, i), dur);
      requireTime(fmt::format("{}.durations[{}]", field, i), dur);
      fastest = std::min(fastest, dur);
    }
    if (fastest == kCannotDo)
      failField(field + ".durations", "no agent can do this task (every duration is null)");
    if (t.deadlineSeconds < t.releaseSeconds + fastest) {
      if (d.bestEffort)
        neverOnTime.push_back(k);
      else
        failField(field + ".deadline",
                  fmt::format("{} is earlier than release {} plus the fastest duration {}: the "
                              "task can never be on time (the on-time objective accepts it and "
                              "schedules it late: solve --objective on-time)",
                              num(t.deadlineSeconds), num(t.releaseSeconds), num(fastest)));
    }
    latest = std::max(latest, t.deadlineSeconds);
  }

  return latest;
}

// Order constraints: valid indices, no duplicates, acyclic; fills each task's incoming and
// outgoing constraints and a topological order.
void checkOrder(const InstanceData& d, std::vector<std::vector<int>>& incoming,
                std::vector<std::vector<int>>& outgoing, std::vector<int>& topo) {
  const int T = static_cast<int>(d.tasks.size());
  incoming.assign(T, {});
  outgoing.assign(T, {});
  std::set<std::pair<int, int>> pairs;
  for (int c = 0; c < static_cast<int>(d.order.size()); ++c) {
    const OrderConstraint& oc = d.order[c];
    const std::string field = fmt::format("order[{}]", c);
    if (oc.before < 0 || oc.before >= T)
      failField(field + ".before", fmt::format("task index {} does not exist", oc.before));
    if (oc.after < 0 || oc.after >= T)
      failField(field + ".after", fmt::format("task index {} does not exist", oc.after));
    if (oc.before == oc.after)
      failField(field, "task \"" + d.tasks[oc.before].id + "\" cannot be ordered before itself");
    requireNonNegative(field + ".wait", oc.waitSeconds);
    requireTime(field + ".wait", oc.waitSeconds);
    if (!pairs.insert({oc.before, oc.after}).second)
      failField(field, "duplicate constraint \"" + d.tasks[oc.before].id + "\" before \"" +
                           d.tasks[oc.after].id + "\"");
    incoming[oc.after].push_back(c);
    outgoing[oc.before].push_back(c);
  }
  {
    // Kahn's algorithm; on failure, walk back along remaining edges to name a cycle.
    std::vector<int> indeg(T, 0);
    for (const auto& oc : d.order) ++indeg[oc.after];
    topo.clear();
    std::vector<int> ready;
    for (int k = T - 1; k >= 0; --k)
      if (indeg[k] == 0) ready.push_back(k);
    while (!ready.empty()) {
      const int k = ready.back();
      ready.pop_back();
      topo.push_back(k);
      for (int c : outgoing[k])
        if (--indeg[d.order[c].after] == 0) ready.push_back(d.order[c].after);
    }
    if (static_cast<int>(topo.size()) != T) {
      int k = 0;
      while (indeg[k] == 0) ++k;
      std::vector<int> path;
      std::vector<int> seen(T, -1);
      while (seen[k] < 0) {
        seen[k] = static_cast<int>(path.size());
        path.push_back(k);
        for (int c : incoming[k])
          if (indeg[d.order[c].before] > 0) {
            k = d.order[c].before;
            break;
          }
      }
      // path[p + 1] is a predecessor of path[p], and k of path.back(): read it forwards.
      std::string cycle = "\"" + d.tasks[k].id + "\"";
      for (std::size_t p = path.size(); p-- > static_cast<std::size_t>(seen[k]);)
        cycle += " -> \"" + d.tasks[path[p]].id + "\"";
      failField("order", "the order constraints form a cycle: " + cycle);
    }
  }
}

// Capability, then reachability from the travel data (its matrices' shapes and ranges).
void checkTravel(InstanceData& d, std::vector<char>& canDo) {
  const int A = static_cast<int>(d.agents.size()), T = static_cast<int>(d.tasks.size());
  canDo.assign(static_cast<std::size_t>(A) * T, 0);
  for (int i = 0; i < A; ++i)
    for (int k = 0; k < T; ++k) canDo[i * T + k] = d.tasks[k].durationSeconds[i] != kCannotDo;

  if (d.travel) {
    TravelData& tr = *d.travel;
    const std::size_t TS = d.tasks.size(), AS = d.agents.size();
    if (tr.planner.empty()) failField("travel.planner", "must not be empty");
    if (tr.footprintRadiiMeters.empty()) failField("travel.footprints", "must not be empty");
    for (std::size_t f = 0; f < tr.footprintRadiiMeters.size(); ++f)
      requireNonNegative(fmt::format("travel.footprints[{}].radius", f),
                         tr.footprintRadiiMeters[f]);
    if (tr.agentFootprint.size() != AS)
      failField("travel.agent_footprint", fmt::format("has {} entries but there are {} agents",
                                                      tr.agentFootprint.size(), AS));
    for (std::size_t i = 0; i < AS; ++i) {
      const int f = tr.agentFootprint[i];
      if (f < 0 || f >= static_cast<int>(tr.footprintRadiiMeters.size()))
        failField(fmt::format("travel.agent_footprint[{}]", i),
                  fmt::format("footprint {} does not exist", f));
      if (std::abs(tr.footprintRadiiMeters[f] - d.agents[i].radiusMeters) > 1e-9)
        failField(fmt::format("travel.agent_footprint[{}]", i),
                  fmt::format("footprint radius {} differs from the agent's radius {}",
                              num(tr.footprintRadiiMeters[f]), num(d.agents[i].radiusMeters)));
    }
    if (tr.taskDistanceMeters.size() != tr.footprintRadiiMeters.size())
      failField("travel.footprints", "each footprint needs a task_distances matrix");
    for (std::size_t f = 0; f < tr.taskDistanceMeters.size(); ++f) {
      const auto& m = tr.taskDistanceMeters[f];
      const std::string field = fmt::format("travel.footprints[{}].task_distances", f);
      if (m.size() != TS * TS)
        failField(field, fmt::format("has {} entries, needs {} x {}", m.size(), TS, TS));
      for (std::size_t e = 0; e < m.size(); ++e) {
        const std::string ef = fmt::format("{}[{}][{}]", field, e / TS, e % TS);
        if (m[e] != kUnreachable) {
          requireNonNegative(ef, m[e]);
          requireAtMost(ef, m[e], kMaxDistanceMeters, "m");
        }
        if (e / TS == e % TS && m[e] != 0.0) failField(ef, num(m[e]) + " must be 0 (same task)");
      }
    }
    if (tr.startDistanceMeters.size() != AS * TS)
      failField("travel.start_distances", fmt::format("has {} entries, needs {} x {}",
                                                      tr.startDistanceMeters.size(), AS, TS));
    for (std::size_t e = 0; e < tr.startDistanceMeters.size(); ++e)
      if (tr.startDistanceMeters[e] != kUnreachable) {
        const std::string ef = fmt::format("travel.start_distances[{}][{}]", e / TS, e % TS);
        requireNonNegative(ef, tr.startDistanceMeters[e]);
        requireAtMost(ef, tr.startDistanceMeters[e], kMaxDistanceMeters, "m");
      }
    for (std::size_t p = 0; p < tr.paths.size(); ++p) {
      const PlannedPath& path = tr.paths[p];
      const std::string field = fmt::format("travel.paths[{}]", p);
      if (path.footprint < 0 || path.footprint >= static_cast<int>(tr.footprintRadiiMeters.size()))
        failField(field + ".footprint", fmt::format("{} does not exist", path.footprint));
      if (path.fromAgent >= static_cast<int>(AS) ||
          (path.fromAgent < 0 && (path.fromTask < 0 || path.fromTask >= static_cast<int>(TS))))
        failField(field, "needs a valid \"from_agent\" or \"from_task\"");
      if (path.toTask < 0 || path.toTask >= static_cast<int>(TS))
        failField(field + ".to_task", "does not exist");
      for (std::size_t v = 0; v < path.via.size(); ++v)
        requireInSite(d, fmt::format("{}.via[{}]", field, v), path.via[v]);
    }
    for (int i = 0; i < A; ++i)
      for (int k = 0; k < T; ++k)
        if (tr.startDistanceMeters[i * TS + k] == kUnreachable) canDo[i * T + k] = 0;
    for (int k = 0; k < T; ++k) {
      bool any = false;
      for (int i = 0; i < A; ++i) any = any || canDo[i * T + k];
      if (!any)
        failField(taskField(d, k),
                  "is unreachable: no agent able to do it has a collision-free path to it");
    }
  }
}

// A hash of the problem: the site, agents, tasks, order and travel (not names of files or
// provenance).
std::string fingerprintOf(const InstanceData& d) {
  Fnv h;
  h.value(d.siteWidthMeters);
  h.value(d.siteHeightMeters);
  for (const auto& ob : d.obstacles) {
    h.value(ob.id);
    for (const auto& p : ob.polygon) h.value(p.x), h.value(p.y);
  }
  for (const auto& a : d.agents) {
    h.value(a.id);
    h.value(a.start.x), h.value(a.start.y), h.value(a.speedMps), h.value(a.radiusMeters);
  }
  for (const auto& t : d.tasks) {
    h.value(t.id);
    h.value(t.location.x), h.value(t.location.y), h.value(t.releaseSeconds),
        h.value(t.deadlineSeconds);
    for (double x : t.durationSeconds) h.value(x);
  }
  for (const auto& oc : d.order) h.value(oc.before), h.value(oc.after), h.value(oc.waitSeconds);
  // Travel is part of the problem: a schedule checked against a site without travel, or
  // against other travel data, must not pass as belonging to it.
  h.value(d.travel ? 1 : 0);
  if (d.travel) {
    for (double r : d.travel->footprintRadiiMeters) h.value(r);
    for (int f : d.travel->agentFootprint) h.value(f);
    for (const auto& m : d.travel->taskDistanceMeters) h.bytes(m.data(), m.size() * sizeof(double));
    h.bytes(d.travel->startDistanceMeters.data(),
            d.travel->startDistanceMeters.size() * sizeof(double));
  }
  return fmt::format("{:016x}", h.h);
}

}  // namespace

void Instance::validate() {
  InstanceData& d = data_;
  checkLimits(d);
  checkObstacles(d);
  checkAgents(d);
  neverOnTime_.clear();
  latestDeadline_ = checkTasks(d, neverOnTime_);
  checkOrder(d, incoming_, outgoing_, topo_);
  checkTravel(d, canDo_);
  fastest_.assign(d.tasks.size(), kCannotDo);
  for (std::size_t k = 0; k < d.tasks.size(); ++k)
    for (double dur : d.tasks[k].durationSeconds) fastest_[k] = std::min(fastest_[k], dur);
  fingerprint_ = fingerprintOf(d);
}

double Instance::travelFromStart(int agent, int task) const {
  assert(hasTravel());
  const TravelData& tr = *data_.travel;
  return tr.startDistanceMeters[agent * numTasks() + task] / data_.agents[agent].speedMps;
}

double Instance::travelDistanceBetween(int agent, int from, int to) const {
  assert(hasTravel());
  const TravelData& tr = *data_.travel;
  return tr.taskDistanceMeters[tr.agentFootprint[agent]][from * numTasks() + to];
}

double Instance::travelBetween(int agent, int from, int to) const {
  return travelDistanceBetween(agent, from, to) / data_.agents[agent].speedMps;
}

double Instance::fastestDuration(int task) const {
  return fastest_[static_cast<std::size_t>(task)];
}

std::optional<int> Instance::agentIndex(const std::string& id) const {
  for (int i = 0; i < numAgents(); ++i)
    if (data_.agents[i].id == id) return i;
  return std::nullopt;
}

std::optional<int> Instance::taskIndex(const std::string& id) const {
  for (int k = 0; k < numTasks(); ++k)
    if (data_.tasks[k].id == id) return k;
  return std::nullopt;
}

std::optional<double> clockSeconds(const std::string& s) {
  const auto colon = s.find(':');
  if (colon == std::string::npos || colon == 0 || colon > 2) return std::nullopt;
  auto digits = [&](std::size_t from, std::size_t n) -> std::optional<int> {
    if (from + n > s.size()) return std::nullopt;
    int v = 0;
    for (std::size_t i = from; i < from + n; ++i) {
      if (s[i] < '0' || s[i] > '9') return std::nullopt;
      v = 10 * v + (s[i] - '0');
    }
    return v;
  };
  const auto h = digits(0, colon), m = digits(colon + 1, 2);
  if (!h || !m || *m > 59) return std::nullopt;
  double seconds = 3600.0 * *h + 60.0 * *m;
  const std::size_t rest = colon + 3;
  if (rest == s.size()) return seconds;
  if (s[rest] != ':') return std::nullopt;
  const auto sec = digits(rest + 1, 2);
  if (!sec || *sec > 59) return std::nullopt;
  seconds += *sec;
  const std::size_t frac = rest + 3;  // an optional fraction of a second: ".5"
  if (frac == s.size()) return seconds;
  if (s[frac] != '.' || frac + 1 == s.size()) return std::nullopt;
  double scale = 0.1;
  for (std::size_t i = frac + 1; i < s.size(); ++i, scale /= 10) {
    if (s[i] < '0' || s[i] > '9') return std::nullopt;
    seconds += scale * (s[i] - '0');
  }
  return seconds;
}

std::string clockText(double seconds) {
  const long long whole = std::llround(seconds);
  return fmt::format("{:02}:{:02}:{:02}", whole / 3600, whole / 60 % 60, whole % 60);
}

std::optional<ImportedTime> importedTime(const Provenance& provenance) {
  const auto unit = provenance.other.find("time_unit");
  const auto origin = provenance.other.find("time_origin");
  if (unit == provenance.other.end() || origin == provenance.other.end()) return std::nullopt;
  const nlohmann::json u = nlohmann::json::parse(unit->second, nullptr, false);
  const nlohmann::json o = nlohmann::json::parse(origin->second, nullptr, false);
  if (!u.is_string() || !o.is_string()) return std::nullopt;
  ImportedTime t;
  const auto parsed = enumFromName<TimeUnit>(u.get<std::string>());
  const auto seconds = clockSeconds(o.get<std::string>());
  if (!parsed || !seconds) return std::nullopt;
  t.unit = *parsed;
  t.originSeconds = *seconds;
  return t;
}

std::string userLength(const Provenance& provenance, double seconds) {
  const auto t = importedTime(provenance);
  switch (t ? t->unit : TimeUnit::Seconds) {
    case TimeUnit::Minutes:
      return fmt::format("{:.2f} min", seconds / 60);
    case TimeUnit::Hours:
      return fmt::format("{:.3f} h", seconds / 3600);
    case TimeUnit::Seconds:
      break;
  }
  return fmt::format("{:.2f} s", seconds);
}

std::string userMoment(const Provenance& provenance, double seconds) {
  const auto t = importedTime(provenance);
  if (t && t->originSeconds > 0) return clockText(t->originSeconds + seconds);
  return userLength(provenance, seconds);
}

Instance taskSubset(const Instance& instance, const std::vector<int>& keep) {
  const int T = instance.numTasks(), A = instance.numAgents();
  std::vector<int> kept = keep;
  std::sort(kept.begin(), kept.end());
  std::vector<int> index(T, -1);
  for (std::size_t n = 0; n < kept.size(); ++n) {
    if (kept[n] < 0 || kept[n] >= T || (n > 0 && kept[n] == kept[n - 1]))
      throw std::invalid_argument("taskSubset: task indices must be distinct and in range");
    index[kept[n]] = static_cast<int>(n);
  }
  const int K = static_cast<int>(kept.size());
  InstanceData d = instance.data();
  d.tasks.clear();
  for (int k : kept) d.tasks.push_back(instance.task(k));
  d.order.clear();
  for (const OrderConstraint& oc : instance.order())
    if (index[oc.before] >= 0 && index[oc.after] >= 0)
      d.order.push_back({index[oc.before], index[oc.after], oc.waitSeconds});
  if (d.travel) {
    const TravelData& from = *instance.data().travel;
    TravelData& to = *d.travel;
    for (std::size_t f = 0; f < from.taskDistanceMeters.size(); ++f) {
      std::vector<double> m(static_cast<std::size_t>(K) * K);
      for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b)
          m[a * K + b] = from.taskDistanceMeters[f][kept[a] * T + kept[b]];
      to.taskDistanceMeters[f] = std::move(m);
    }
    to.startDistanceMeters.assign(static_cast<std::size_t>(A) * K, 0.0);
    for (int i = 0; i < A; ++i)
      for (int a = 0; a < K; ++a)
        to.startDistanceMeters[i * K + a] = from.startDistanceMeters[i * T + kept[a]];
    to.paths.clear();
    for (PlannedPath p : from.paths) {
      if (index[p.toTask] < 0 || (p.fromAgent < 0 && index[p.fromTask] < 0)) continue;
      p.toTask = index[p.toTask];
      if (p.fromAgent < 0) p.fromTask = index[p.fromTask];
      to.paths.push_back(std::move(p));
    }
  }
  return Instance(std::move(d));
}

}  // namespace headstart

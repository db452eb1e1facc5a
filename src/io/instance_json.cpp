#include "headstart/io/instance_json.hpp"

#include <fmt/format.h>
#include <climits>
#include <limits>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/io/json_reader.hpp"

namespace headstart {

using nlohmann::json;

namespace {

json point(Point p) {
  return json::array({p.x, p.y});
}
json numberOrNull(double v) {
  return std::isinf(v) ? json(nullptr) : json(v);
}

Point readPoint(const JsonNode& node) {
  if (node.arraySize() != 2)
    node.fail(fmt::format("expected [x, y], got {} values", node.arraySize()));
  return {node.at(std::size_t{0}).number(), node.at(std::size_t{1}).number()};
}

std::vector<Point> readPoints(const JsonNode& node) {
  std::vector<Point> out;
  const std::size_t n = node.arraySize();
  for (std::size_t i = 0; i < n; ++i) out.push_back(readPoint(node.at(i)));
  return out;
}

std::vector<double> readMatrix(const JsonNode& node, std::size_t rows, std::size_t cols) {
  std::vector<double> out;
  if (node.arraySize() != rows)
    node.fail(fmt::format("expected {} rows, got {}", rows, node.arraySize()));
  out.reserve(rows * cols);
  for (std::size_t r = 0; r < rows; ++r) {
    const JsonNode row = node.at(r);
    if (row.arraySize() != cols)
      row.fail(fmt::format("expected {} columns, got {}", cols, row.arraySize()));
    for (std::size_t c = 0; c < cols; ++c) out.push_back(row.at(c).numberOrNullAsInfinity());
  }
  return out;
}

json matrix(const std::vector<double>& m, std::size_t rows, std::size_t cols) {
  json out = json::array();
  for (std::size_t r = 0; r < rows; ++r) {
    json row = json::array();
    for (std::size_t c = 0; c < cols; ++c) row.push_back(numberOrNull(m[r * cols + c]));
    out.push_back(std::move(row));
  }
  return out;
}

int lookupTask(const JsonNode& node, const std::map<std::string, int>& tasks) {
  const std::string id = node.string();
  auto it = tasks.find(id);
  if (it == tasks.end()) node.fail("unknown task \"" + id + "\"");
  return it->second;
}

int lookupAgent(const JsonNode& node, const std::map<std::string, int>& agents) {
  const std::string id = node.string();
  auto it = agents.find(id);
  if (it == agents.end()) node.fail("unknown agent \"" + id + "\"");
  return it->second;
}

}  // namespace

json scheduleTasksToJson(const Instance& instance, const Schedule& schedule) {
  json out = json::array();
  for (int k = 0; k < static_cast<int>(schedule.tasks.size()); ++k) {
    const ScheduledTask& t = schedule.tasks[k];
    // An unscheduled task (a policy could not place it) is written with null agent and times.
    if (t.agent < 0)
      out.push_back({{"task", instance.task(k).id},
                     {"agent", nullptr},
                     {"start", nullptr},
                     {"finish", nullptr}});
    else
      out.push_back({{"task", instance.task(k).id},
                     {"agent", instance.agent(t.agent).id},
                     {"start", t.start},
                     {"finish", t.finish}});
  }
  return out;
}

Schedule scheduleTasksFromJson(const json& tasks, const Instance& instance,
                               const std::string& path) {
  std::map<std::string, int> taskIds, agentIds;
  for (int k = 0; k < instance.numTasks(); ++k) taskIds[instance.task(k).id] = k;
  for (int i = 0; i < instance.numAgents(); ++i) agentIds[instance.agent(i).id] = i;
  const JsonNode node(tasks, path);
  const std::size_t n = node.arraySize();
  if (n != static_cast<std::size_t>(instance.numTasks()))
    node.fail(fmt::format("has {} entries but the instance has {} tasks", n, instance.numTasks()));
  Schedule schedule;
  schedule.tasks.assign(n, {});
  std::vector<char> seen(n, 0);
  for (std::size_t e = 0; e < n; ++e) {
    const JsonNode entry = node.at(e);
    const int k = lookupTask(entry.at("task"), taskIds);
    if (seen[k]) entry.at("task").fail("task \"" + instance.task(k).id + "\" appears twice");
    seen[k] = 1;
    ScheduledTask& t = schedule.tasks[k];
    // agent null: the task is unscheduled (valid input; the validator names it).
    if (entry.at("agent").value().is_null()) continue;
    t.agent = lookupAgent(entry.at("agent"), agentIds);
    t.start = entry.at("start").number();
    t.finish = entry.at("finish").number();
  }
  return schedule;
}

json provenanceToJson(const Provenance& p) {
  json out = json::object();
  for (const auto& [name, text] : p.other) out[name] = json::parse(text);
  if (p.seed) out["seed"] = *p.seed;
  if (!p.generator.empty()) out["generator"] = json::parse(p.generator);
  if (p.obstaclesPlaced) out["obstacles_placed"] = *p.obstaclesPlaced;
  if (!p.importedFrom.empty()) out["imported_from"] = p.importedFrom;
  if (!p.travel.empty()) out["travel"] = p.travel;
  if (!p.layout.empty()) out["layout"] = p.layout;
  return out;
}

Provenance provenanceFromJson(const json& object) {
  Provenance p;
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& name = it.key();
    const json& v = it.value();
    if (name == "seed" && v.is_number_unsigned())
      p.seed = v.get<std::uint64_t>();
    else if (name == "generator" && v.is_object() && !v.empty())
      p.generator = v.dump();
    else if (name == "obstacles_placed" && v.is_number_integer() &&
             v.get<long long>() >= std::numeric_limits<int>::min() &&
             v.get<long long>() <= std::numeric_limits<int>::max())
      p.obstaclesPlaced = v.get<int>();
    else if (name == "imported_from" && v.is_string() && !v.get<std::string>().empty())
      p.importedFrom = v.get<std::string>();
    else if (name == "travel" && v.is_string() && !v.get<std::string>().empty())
      p.travel = v.get<std::string>();
    else if (name == "layout" && v.is_string() && !v.get<std::string>().empty())
      p.layout = v.get<std::string>();
    else
      p.other[name] = v.dump();
  }
  return p;
}

json instanceToJson(const Instance& instance, const Schedule* witness) {
  const InstanceData& d = instance.data();
  json out;
  out["format"] = kInstanceFormat;
  out["version"] = kInstanceFormatVersion;
  out["name"] = d.name;
  out["provenance"] = provenanceToJson(d.provenance);
  out["site"] = {{"width", d.siteWidthMeters}, {"height", d.siteHeightMeters}};
  json obstacles = json::array();
  for (const Obstacle& ob : d.obstacles) {
    json poly = json::array();
    for (const Point& p : ob.polygon) poly.push_back(point(p));
    obstacles.push_back({{"id", ob.id}, {"kind", toString(ob.kind)}, {"polygon", poly}});
  }
  out["obstacles"] = obstacles;
  json agents = json::array();
  for (const Agent& a : d.agents)
    agents.push_back({{"id", a.id},
                      {"start", point(a.start)},
                      {"speed", a.speedMps},
                      {"radius", a.radiusMeters}});
  out["agents"] = agents;
  json tasks = json::array();
  for (const Task& t : d.tasks) {
    json durations = json::array();
    for (double dur : t.durationSeconds) durations.push_back(numberOrNull(dur));
    tasks.push_back({{"id", t.id},
                     {"location", point(t.location)},
                     {"release", t.releaseSeconds},
                     {"deadline", t.deadlineSeconds},
                     {"durations", durations}});
  }
  out["tasks"] = tasks;
  json order = json::array();
  for (const OrderConstraint& oc : d.order)
    order.push_back({{"before", d.tasks[oc.before].id},
                     {"after", d.tasks[oc.after].id},
                     {"wait", oc.waitSeconds}});
  out["order"] = order;
  if (d.travel) {
    const TravelData& tr = *d.travel;
    const std::size_t T = d.tasks.size(), A = d.agents.size();
    json travel;
    travel["planner"] = tr.planner;
    travel["planner_seed"] = tr.plannerSeed;
    if (tr.plannerMilestones > 0) travel["planner_milestones"] = tr.plannerMilestones;
    travel["paths_stored"] = tr.pathsStored;
    json footprints = json::array();
    for (std::size_t f = 0; f < tr.footprintRadiiMeters.size(); ++f)
      footprints.push_back({{"radius", tr.footprintRadiiMeters[f]},
                            {"task_distances", matrix(tr.taskDistanceMeters[f], T, T)}});
    travel["footprints"] = footprints;
    travel["agent_footprint"] = tr.agentFootprint;
    travel["start_distances"] = matrix(tr.startDistanceMeters, A, T);
    json paths = json::array();
    for (const PlannedPath& p : tr.paths) {
      json via = json::array();
      for (const Point& v : p.via) via.push_back(point(v));
      json entry = {{"footprint", p.footprint}};
      if (p.fromAgent >= 0)
        entry["from_agent"] = d.agents[p.fromAgent].id;
      else
        entry["from_task"] = d.tasks[p.fromTask].id;
      entry["to_task"] = d.tasks[p.toTask].id;
      entry["via"] = via;
      paths.push_back(std::move(entry));
    }
    travel["paths"] = paths;
    out["travel"] = travel;
  }
  if (witness) out["witness"] = scheduleTasksToJson(instance, *witness);
  return out;
}

namespace {

using Ids = std::map<std::string, int>;

void readObstacles(const JsonNode& root, InstanceData& d) {
  const auto obs = root.find("obstacles");
  if (!obs) return;
  for (std::size_t o = 0; o < obs->arraySize(); ++o) {
    const JsonNode node = obs->at(o);
    Obstacle ob;
    ob.id = node.at("id").string();
    if (auto kind = node.find("kind")) {
      const auto k = obstacleKindFromString(kind->string());
      if (!k) kind->fail("unknown kind \"" + kind->string() + "\" (building, stockpile, other)");
      ob.kind = *k;
    }
    ob.polygon = readPoints(node.at("polygon"));
    d.obstacles.push_back(std::move(ob));
  }
}

// Absurd sizes are refused before anything is built from them.
void requireSizes(const JsonNode& root) {
  auto limit = [](const JsonNode& node, int max, const char* what) {
    if (node.arraySize() > static_cast<std::size_t>(max))
      node.fail(fmt::format("{} {} exceed the limit of {}", node.arraySize(), what, max));
  };
  limit(root.at("agents"), kMaxAgents, "agents");
  limit(root.at("tasks"), kMaxTasks, "tasks");
  if (auto obs = root.find("obstacles")) limit(*obs, kMaxObstacles, "obstacles");
}

void readAgents(const JsonNode& root, InstanceData& d, Ids& agentIds) {
  const JsonNode agents = root.at("agents");
  for (std::size_t i = 0; i < agents.arraySize(); ++i) {
    const JsonNode node = agents.at(i);
    Agent a;
    a.id = node.at("id").string();
    a.start = readPoint(node.at("start"));
    a.speedMps = node.at("speed").number();
    a.radiusMeters = node.at("radius").number();
    if (!agentIds.emplace(a.id, static_cast<int>(i)).second)
      node.at("id").fail("duplicate agent id \"" + a.id + "\"");
    d.agents.push_back(std::move(a));
  }
}

void readTasks(const JsonNode& root, InstanceData& d, Ids& taskIds) {
  const JsonNode tasks = root.at("tasks");
  for (std::size_t k = 0; k < tasks.arraySize(); ++k) {
    const JsonNode node = tasks.at(k);
    Task t;
    t.id = node.at("id").string();
    t.location = readPoint(node.at("location"));
    t.releaseSeconds = node.at("release").number();
    t.deadlineSeconds = node.at("deadline").number();
    const JsonNode durations = node.at("durations");
    for (std::size_t i = 0; i < durations.arraySize(); ++i)
      t.durationSeconds.push_back(durations.at(i).numberOrNullAsInfinity());
    if (!taskIds.emplace(t.id, static_cast<int>(k)).second)
      node.at("id").fail("duplicate task id \"" + t.id + "\"");
    d.tasks.push_back(std::move(t));
  }
}

void readOrder(const JsonNode& root, InstanceData& d, const Ids& taskIds) {
  const auto order = root.find("order");
  if (!order) return;
  for (std::size_t c = 0; c < order->arraySize(); ++c) {
    const JsonNode node = order->at(c);
    OrderConstraint oc;
    oc.before = lookupTask(node.at("before"), taskIds);
    oc.after = lookupTask(node.at("after"), taskIds);
    oc.waitSeconds = node.has("wait") ? node.at("wait").number() : 0.0;
    d.order.push_back(oc);
  }
}

TravelData readTravel(const JsonNode& travelNode, const InstanceData& d, const Ids& agentIds,
                      const Ids& taskIds) {
  TravelData tr;
  tr.planner = travelNode.at("planner").string();
  if (auto s = travelNode.find("planner_seed")) tr.plannerSeed = s->unsignedInteger();
  if (auto m = travelNode.find("planner_milestones"))
    tr.plannerMilestones = static_cast<int>(m->integer(0, 100000000));
  if (auto s = travelNode.find("paths_stored")) tr.pathsStored = s->boolean();
  const std::size_t T = d.tasks.size(), A = d.agents.size();
  const JsonNode footprints = travelNode.at("footprints");
  for (std::size_t f = 0; f < footprints.arraySize(); ++f) {
    const JsonNode node = footprints.at(f);
    tr.footprintRadiiMeters.push_back(node.at("radius").number());
    tr.taskDistanceMeters.push_back(readMatrix(node.at("task_distances"), T, T));
  }
  const JsonNode af = travelNode.at("agent_footprint");
  for (std::size_t i = 0; i < af.arraySize(); ++i)
    tr.agentFootprint.push_back(static_cast<int>(af.at(i).integer(0, INT_MAX)));
  tr.startDistanceMeters = readMatrix(travelNode.at("start_distances"), A, T);
  if (auto paths = travelNode.find("paths")) {
    for (std::size_t p = 0; p < paths->arraySize(); ++p) {
      const JsonNode node = paths->at(p);
      PlannedPath path;
      path.footprint = static_cast<int>(node.at("footprint").integer(0, INT_MAX));
      if (node.has("from_agent"))
        path.fromAgent = lookupAgent(node.at("from_agent"), agentIds);
      else
        path.fromTask = lookupTask(node.at("from_task"), taskIds);
      path.toTask = lookupTask(node.at("to_task"), taskIds);
      path.via = readPoints(node.at("via"));
      tr.paths.push_back(std::move(path));
    }
  }
  return tr;
}

}  // namespace

InstanceFile instanceFileFromJson(const json& document, const std::string& source,
                                  bool bestEffort) {
  try {
    const JsonNode root(document, "");
    root.requireObject();
    const std::string format = root.at("format").string();
    if (format != kInstanceFormat)
      root.at("format").fail("expected \"" + std::string(kInstanceFormat) + "\", got \"" + format +
                             "\"");
    const long long version = root.at("version").integer();
    if (version != kInstanceFormatVersion)
      root.at("version").fail(
          fmt::format("version {} is not supported (this headstart reads version {})", version,
                      kInstanceFormatVersion));
    InstanceData d;
    d.bestEffort = bestEffort;
    if (auto n = root.find("name")) d.name = n->string();
    if (auto p = root.find("provenance")) {
      p->requireObject();
      d.provenance = provenanceFromJson(p->value());
    }
    const JsonNode site = root.at("site");
    d.siteWidthMeters = site.at("width").number();
    d.siteHeightMeters = site.at("height").number();
    readObstacles(root, d);
    requireSizes(root);
    Ids agentIds, taskIds;
    readAgents(root, d, agentIds);
    readTasks(root, d, taskIds);
    readOrder(root, d, taskIds);
    if (auto travelNode = root.find("travel"))
      d.travel = readTravel(*travelNode, d, agentIds, taskIds);
    InstanceFile file{Instance(std::move(d)), std::nullopt};
    if (auto w = root.find("witness"))
      file.witness = scheduleTasksFromJson(w->value(), file.instance, "witness");
    return file;
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

Instance instanceFromJson(const json& document, const std::string& source, bool bestEffort) {
  return instanceFileFromJson(document, source, bestEffort).instance;
}

InstanceFile readInstanceFile(const std::string& path, bool bestEffort) {
  return instanceFileFromJson(parseJson(readFile(path), path), path, bestEffort);
}

Instance readInstance(const std::string& path, bool bestEffort) {
  return readInstanceFile(path, bestEffort).instance;
}

std::string instanceToText(const Instance& instance, const Schedule* witness) {
  return prettyJson(instanceToJson(instance, witness));
}

void writeInstance(const std::string& path, const Instance& instance, const Schedule* witness) {
  writeFileAtomic(path, instanceToText(instance, witness));
}

}  // namespace headstart

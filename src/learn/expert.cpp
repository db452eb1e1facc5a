#include "headstart/learn/expert.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/core/progress.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/core/workers.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/methods/report_json.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solve_json.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string solutionPath(const ExpertOptions& o, const std::string& name) {
  return (fs::path(o.outDir) / "solutions" / (name + ".json")).string();
}

std::string stemOf(const std::string& path) {
  return fs::path(path).stem().string();
}

// The expert schedule of a search method or pipeline: its best feasible schedule, with a
// `solve` member of the same fields as the MILP's (status, objective, bound, gap, seconds,
// nodes; the bound and gap are the proof's, else the makespan lower bound's).
bool searchOne(const ExpertOptions& o, const Instance& inst, const std::string& name) {
  MethodContext ctx;
  ctx.timeLimitSeconds = o.milp.solverOptions.timeLimitSeconds;
  ctx.seed = o.seed;
  ctx.milp = o.milp;
  ctx.startMethod = o.startMethod;
  const MethodResult r = runMethod(o.method, inst, ctx);
  if (r.status == SolveStatus::Interrupted) return false;
  if (!r.schedule || !r.feasible) {
    spdlog::warn("expert: {}: no feasible schedule from {} ({}{})", name, o.method,
                 toString(r.status), r.message.empty() ? "" : ": " + r.message);
    return false;
  }
  json solve;
  if (r.milp) solve = solveStatsToJson(*r.milp, ctx.milp);
  const double bound =
      r.milp && std::isfinite(r.milp->solve.bound) ? r.milp->solve.bound : makespanLowerBound(inst);
  solve["status"] = toString(r.status);
  solve["objective"] = r.makespan;
  solve["bound"] = bound;
  solve["gap"] = r.makespan > 0 ? std::max(0.0, (r.makespan - bound) / r.makespan) : 0.0;
  solve["seconds"] = r.seconds;
  if (!solve.contains("nodes")) solve["nodes"] = nullptr;
  solve["method"] = o.method;
  solve["start"] = r.startSource;
  solve["lns_seed"] = o.seed;
  solve["stop_reason"] = r.stopReason;
  json extra = {{"solve", solve}, {"method_seconds", r.seconds}};
  if (!r.headStart.empty()) extra["head_start"] = toJson(r.headStart);
  writeSchedule(solutionPath(o, name), inst, *r.schedule, o.method, extra);
  return true;
}

// Solves one instance into solutions/NAME.json; returns false when no schedule was found.
bool solveOne(const ExpertOptions& o, const std::string& instancePath) {
  const std::string name = stemOf(instancePath);
  const Instance inst = readInstance(instancePath);
  if (!inst.hasTravel())
    throw InputError(instancePath + ": travel: missing (run `headstart plan` first)");
  if (o.method != "milp") return searchOne(o, inst, name);
  const MilpScheduleResult r = solveSchedulingMilp(inst, o.milp);
  if (r.solve.status == SolveStatus::Interrupted) return false;  // not a result: redo later
  if (!r.schedule) {
    spdlog::warn("expert: {}: no schedule ({})", name, toString(r.solve.status));
    return false;
  }
  writeSchedule(solutionPath(o, name), inst, *r.schedule, "milp",
                {{"solve", solveStatsToJson(r, o.milp)}});
  return true;
}

// Worker `worker` of `workers` solves every instance whose index matches, skipping those
// already solved.
void work(const ExpertOptions& o, int worker, int workers,
          const std::function<void()>& afterEach = {}) {
  for (std::size_t n = 0; n < o.instancePaths.size(); ++n) {
    if (static_cast<int>(n % static_cast<std::size_t>(workers)) != worker) continue;
    if (interruptRequested()) break;
    if (fs::exists(solutionPath(o, stemOf(o.instancePaths[n])))) continue;
    solveOne(o, o.instancePaths[n]);
    if (afterEach) afterEach();
  }
}

int countSolved(const ExpertOptions& o) {
  int n = 0;
  for (const auto& p : o.instancePaths)
    if (fs::exists(solutionPath(o, stemOf(p)))) ++n;
  return n;
}

}  // namespace

ExpertSummary runExpert(const ExpertOptions& o) {
  if (o.instancePaths.empty()) throw InputError("expert: no instances");
  if (o.jobs < 1) throw InputError(fmt::format("--jobs: {} (at least 1)", o.jobs));
  if (o.method != "milp") {
    const auto info = findMethod(o.method);
    if (!info || (info->kind != MethodKind::Search && info->kind != MethodKind::Pipeline))
      throw InputError("--method: \"" + o.method +
                       "\" (expert data comes from milp, a search method or a pipeline: " +
                       fmt::format("{}, {}", fmt::join(methodNames(MethodKind::Search), ", "),
                                   fmt::join(methodNames(MethodKind::Pipeline), ", ")) +
                       ")");
  }
  if (!o.startMethod.empty()) {
    if (o.method == "milp")
      throw InputError("--warm-start: only with a search method or pipeline as --method");
    const auto info = findMethod(o.startMethod);
    if (!info || info->kind != MethodKind::Constructive)
      throw InputError("--warm-start: \"" + o.startMethod + "\" (a constructive method: " +
                       fmt::format("{}", fmt::join(methodNames(MethodKind::Constructive), ", ")) +
                       ")");
  }
  {
    std::vector<std::string> names;
    for (const auto& p : o.instancePaths) names.push_back(stemOf(p));
    std::sort(names.begin(), names.end());
    if (auto d = std::adjacent_find(names.begin(), names.end()); d != names.end())
      throw InputError("expert: two instances are named " + *d + " (names must be unique)");
  }
  fs::create_directories(fs::path(o.outDir) / "solutions");
  fs::create_directories(fs::path(o.outDir) / "instances");
  const int rank = parallelRank(), size = parallelSize();
  // Copy the instances in, so that the folder is a self-contained data set; check each once.
  for (std::size_t n = static_cast<std::size_t>(rank); n < o.instancePaths.size();
       n += static_cast<std::size_t>(size)) {
    const std::string& p = o.instancePaths[n];
    const fs::path copy = fs::path(o.outDir) / "instances" / (stemOf(p) + ".json");
    if (fs::exists(copy) && fs::equivalent(copy, p)) continue;
    const std::string text = readFile(p);
    (void)readInstance(p);  // refuse bad files before any solving
    if (!fs::exists(copy) || readFile(copy.string()) != text) writeFileAtomic(copy.string(), text);
  }
  parallelBarrier();
  ExpertSummary summary;
  summary.instances = static_cast<int>(o.instancePaths.size());
  const int before = countSolved(o);
  summary.skipped = before;
  const int jobs = o.jobs;
  if (jobs == 1) {
    std::optional<Progress> progress;
    if (rank == 0 && size == 1) progress.emplace("expert", summary.instances);
    if (progress) progress->update(before);
    // One worker per rank: solve, updating the bar from the files on disk.
    work(o, rank, size, [&] {
      if (progress) progress->update(countSolved(o));
    });
    if (progress) progress->finish();
  } else {
    std::optional<Progress> progress;
    if (rank == 0) progress.emplace("expert", summary.instances);
    runWorkerProcesses(
        jobs, [&](int j) { work(o, rank * jobs + j, size * jobs); },
        [&] {
          if (progress) progress->update(countSolved(o));
        },
        "expert");
    if (progress) {
      progress->update(countSolved(o));
      progress->finish();
    }
  }
  parallelBarrier();
  // The summary: every instance's solution, read back from disk (also those of earlier runs).
  const RunProvenance prov = runProvenance();
  json entries = json::array();
  for (const auto& p : o.instancePaths) {
    const std::string name = stemOf(p);
    json e = {{"instance", name}};
    if (fs::exists(solutionPath(o, name))) {
      const json doc = json::parse(readFile(solutionPath(o, name)));
      const json& s = doc.value("solve", json::object());
      e["status"] = s.value("status", "unknown");
      for (const char* k : {"objective", "bound", "gap", "seconds", "nodes"})
        e[k] = s.contains(k) ? s[k] : json(nullptr);
      ++summary.withSchedule;
      if (e["status"] == "optimal") ++summary.proven;
    } else {
      e["status"] = "no-solution";
      ++summary.failed;
    }
    entries.push_back(e);
  }
  summary.solvedNow = summary.withSchedule - before;
  if (rank == 0)
    writeFileAtomic((fs::path(o.outDir) / "expert.json").string(),
                    json{{"format", "headstart-expert"},
                         {"version", 1},
                         {"method", o.method},
                         {"start", o.method == "milp"      ? json(nullptr)
                                   : o.startMethod.empty() ? json("cedf")
                                                           : json(o.startMethod)},
                         {"lns_seed", o.method == "milp" ? json(nullptr) : json(o.seed)},
                         {"solver", o.milp.solver},
                         {"formulation", toString(o.milp.formulation)},
                         {"time_limit", o.milp.solverOptions.timeLimitSeconds},
                         {"seed", o.milp.solverOptions.seed},
                         {"commit", prov.commit},
                         {"host", prov.host},
                         {"cpu", prov.cpu},
                         {"instances", summary.instances},
                         {"proven_optimal", summary.proven},
                         {"with_schedule", summary.withSchedule},
                         {"entries", entries}}
                            .dump(2) +
                        "\n");
  return summary;
}

std::vector<ExpertPair> readExpertFolder(const std::string& dir) {
  const fs::path inst = fs::path(dir) / "instances", sol = fs::path(dir) / "solutions";
  if (!fs::is_directory(inst) || !fs::is_directory(sol))
    throw InputError(dir +
                     ": not an expert folder (needs instances/ and solutions/: run "
                     "`headstart expert` first)");
  std::vector<ExpertPair> pairs;
  for (const auto& e : fs::directory_iterator(sol)) {
    if (e.path().extension() != ".json") continue;
    const std::string name = e.path().stem().string();
    if (name.find(".tmp") != std::string::npos) continue;
    const fs::path ip = inst / (name + ".json");
    if (!fs::exists(ip)) throw InputError(e.path().string() + ": no instance " + ip.string());
    pairs.push_back({name, ip.string(), e.path().string()});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const ExpertPair& a, const ExpertPair& b) { return a.name < b.name; });
  if (pairs.empty()) throw InputError(dir + ": solutions/ holds no solution files");
  return pairs;
}

}  // namespace headstart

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

// Solves one instance into solutions/NAME.json; returns false when no schedule was found.
bool solveOne(const ExpertOptions& o, const std::string& instancePath) {
  const std::string name = stemOf(instancePath);
  const Instance inst = readInstance(instancePath);
  if (!inst.hasTravel())
    throw InputError(instancePath + ": travel: missing (run `headstart plan` first)");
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

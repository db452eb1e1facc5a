// The neighbourhood selector's data (plain C++, no torch): rounds of built-in neighbourhoods
// on one incumbent, each evaluated by its sub-MILP or by the LNS's insertion step, with what
// each freed and gained.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/random.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/learn/hood_selector.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/search/subproblem.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace fs = std::filesystem;

namespace {

// What a candidate gained over the incumbent: the relative makespan decrease, then a
// hundredth of the relative total-finish decrease (the LNS's acceptance order); 0 when it
// is no better or not feasible.
double gainOf(const Instance& inst, const Schedule& incumbent, const Schedule& candidate) {
  if (!validateSchedule(inst, candidate).feasible) return 0.0;
  const double m0 = makespan(incumbent), m1 = makespan(candidate);
  const double t0 = totalFinish(incumbent), t1 = totalFinish(candidate);
  const double g = (m0 - m1) / std::max(m0, 1e-9) + 0.01 * (t0 - t1) / std::max(t0, 1e-9);
  return g > 1e-9 ? g : 0.0;
}

// One instance's rounds as JSON lines; the number of rounds in `rounds`.
std::string sampleInstance(const Instance& inst, const std::string& file,
                           const HoodSampleOptions& o, std::uint64_t seed, int& rounds,
                           long long& subMilps) {
  rounds = 0;
  const Schedule cedf = makeHeuristicPolicy("cedf")->schedule(inst);
  const RepairResult repaired = repairSchedule(inst, cedf);
  if (!repaired.schedule) return {};
  Schedule incumbent = *repaired.schedule;
  Rng rng(seed);
  const std::vector<std::string> names = lnsNeighbourhoodNames();
  const int T = inst.numTasks();
  const int lo = std::clamp(o.minFreed, 1, T), hi = std::clamp(o.maxFreed, lo, T);
  std::string lines;
  int stalled = 0;
  for (int round = 0; round < o.rounds && stalled < o.stall && !interruptRequested(); ++round) {
    nlohmann::json sets = nlohmann::json::array(), gains = nlohmann::json::array(),
                   hoods = nlohmann::json::array();
    double bestGain = 0.0;
    Schedule best = incumbent;
    std::vector<int> preferred(T);
    for (int k = 0; k < T; ++k) preferred[k] = incumbent.tasks[k].agent;
    for (int c = 0; c < o.candidates; ++c) {
      const std::string& name = names[static_cast<std::size_t>(c) % names.size()];
      const int count = lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1)));
      std::vector<char> freed(T, 0);
      for (int k : lnsNeighbourhood(name)(inst, incumbent, count, rng))
        if (k >= 0 && k < T) freed[k] = 1;
      std::vector<int> set;
      for (int k = 0; k < T; ++k)
        if (freed[k]) set.push_back(k);
      if (set.empty()) continue;
      std::optional<Schedule> candidate;
      if (o.evaluate == "insertion") {
        candidate = reinsertFreed(inst, incumbent, set, rng);
      } else {
        SearchState state(inst, incumbent);
        for (int k : set) state.remove(k);
        SubproblemOptions sub;
        sub.nodeLimit = o.nodeLimit;
        sub.timeLimitSeconds = o.subSeconds;
        sub.seed = static_cast<int>(rng.below(1u << 30)) + 1;
        candidate =
            solveSubproblem(inst, state.sequences(), freed, sub, &incumbent, preferred).schedule;
        ++subMilps;
      }
      const double g = candidate ? gainOf(inst, incumbent, *candidate) : 0.0;
      sets.push_back(set);
      gains.push_back(g);
      hoods.push_back(name);
      if (g > bestGain) {
        bestGain = g;
        best = *candidate;
      }
    }
    if (sets.empty()) break;
    nlohmann::json line;
    line["instance"] = file;
    line["round"] = round;
    line["makespan"] = makespan(incumbent);
    nlohmann::json agent = nlohmann::json::array(), start = nlohmann::json::array(),
                   finish = nlohmann::json::array();
    for (const auto& t : incumbent.tasks) {
      agent.push_back(t.agent);
      start.push_back(t.start);
      finish.push_back(t.finish);
    }
    line["agent"] = std::move(agent);
    line["start"] = std::move(start);
    line["finish"] = std::move(finish);
    line["sets"] = std::move(sets);
    line["gains"] = std::move(gains);
    line["hoods"] = std::move(hoods);
    lines += line.dump() + "\n";
    ++rounds;
    // The incumbent only ever changes for a better one (in the LNS's order).
    const Schedule before = incumbent;
    if (bestGain > 0) incumbent = best;
    // A few plain LNS sub-MILPs (and their insertion steps) between rounds, so that the
    // rounds see the incumbents a search spends its time on, not only the start's.
    if (o.advance > 0) {
      LnsOptions search;
      search.maxIterations = o.advance;
      search.timeLimitSeconds = 1e6;  // the iteration count and the sub-solves' caps decide
      search.seed = rng.next();
      search.sub.nodeLimit = o.nodeLimit;
      search.sub.timeLimitSeconds = o.subSeconds;
      incumbent = improveByLns(inst, incumbent, search).schedule;
      subMilps += o.advance;
    }
    stalled = incumbent == before ? stalled + 1 : 0;
  }
  return lines;
}

}  // namespace

HoodSampleResult collectHoodSamples(const HoodSampleOptions& o,
                                    const std::function<void(const std::string&, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!fs::is_directory(o.instanceDir))
    throw InputError(o.instanceDir + ": --instances: not a folder");
  if (o.evaluate != "milp" && o.evaluate != "insertion")
    throw InputError("hood-samples: --evaluate: \"" + o.evaluate + "\" (milp or insertion)");
  if (o.rounds < 1 || o.candidates < 2)
    throw InputError(fmt::format("hood-samples: --rounds {} / --candidates {}: need at least 1 / 2",
                                 o.rounds, o.candidates));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(o.instanceDir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(o.instanceDir + ": --instances: no instance files (*.json)");
  fs::create_directories(o.out);
  HoodSampleResult res;
  for (std::size_t n = 0; n < files.size() && !interruptRequested(); ++n) {
    const fs::path target = fs::path(o.out) / (files[n].stem().string() + ".jsonl");
    if (fs::exists(target)) {
      ++res.skipped;
      continue;
    }
    const Instance inst = readInstance(files[n].string());
    int rounds = 0;
    // Each instance's own seed: the same samples whatever else is in the folder.
    std::uint64_t seed = o.seed * 1000003ULL;  // FNV-1a over the file name: stable everywhere
    for (const unsigned char ch : files[n].filename().string())
      seed = (seed ^ ch) * 1099511628211ULL;
    const std::string lines =
        sampleInstance(inst, files[n].filename().string(), o, seed, rounds, res.subMilps);
    if (interruptRequested()) break;  // an instance cut short is not written
    if (rounds == 0) {
      ++res.failed;
      spdlog::warn("hood-samples: {}: no feasible start (repair failed); skipped",
                   files[n].string());
      continue;
    }
    writeFileAtomic(target.string(), lines);
    ++res.instances;
    res.rounds += rounds;
    if (progress) progress(files[n].filename().string(), rounds);
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace headstart

#include "headstart/bench/evaluate.hpp"

#include "headstart/core/stats.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "headstart/core/error.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/progress.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/model.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct MethodRow {
  std::string name;
  int instances = 0, feasible = 0, feasibleForGap = 0;
  double score = 0, rawScore = 0, gapAll = 0, gapFeasible = 0;
  std::vector<double> millis;
};

// The methods to evaluate: each one's policy (loaded once), its rollouts' context and its
// row of the table; InputError for a method that is not constructive.
struct Evaluated {
  std::vector<std::unique_ptr<Policy>> policies;
  std::vector<MethodContext> contexts;  // of the learned methods' rollouts
  std::vector<bool> sampled;
  std::vector<MethodRow> rows;
};

Evaluated evaluatedMethods(const EvaluationOptions& options) {
  Evaluated e;
  for (const auto& m : options.methods) {
    const auto info = findMethod(m);
    if (!info || info->kind != MethodKind::Constructive)
      throw InputError(fmt::format("methods: \"{}\" is not a constructive method ({})", m,
                                   fmt::join(methodNames(MethodKind::Constructive), ", ")));
    const std::string model = options.models.count(m) ? options.models.at(m) : "";
    e.policies.push_back(constructivePolicy(m, model));
    MethodContext ctx;
    ctx.model = model;
    ctx.rollouts = options.rollouts;
    ctx.seed = options.seed;
    requirePolicyRollouts(ctx, "evaluate");
    e.contexts.push_back(ctx);
    e.sampled.push_back(options.rollouts.count > 1 && rollsOut(m));
    MethodRow row;
    row.name = m;
    e.rows.push_back(std::move(row));
  }
  return e;
}

// The best known makespan of an instance before the methods run: the reference folder's
// schedule and the generator's witness, where feasible (kInf: none); `reference` says
// whether there was one.
double referenceMakespan(const EvaluationOptions& options, const Instance& inst,
                         const std::optional<Schedule>& witness, const std::string& name,
                         bool& reference) {
  double best = kInf;
  reference = false;
  if (!options.bestDir.empty()) {
    const fs::path ref = fs::path(options.bestDir) / (name + ".json");
    if (fs::exists(ref)) {
      const Schedule s = readSchedule(ref.string(), inst).schedule;
      const ValidationReport v = validateSchedule(inst, s);
      if (v.feasible) best = v.makespan, reference = true;
    }
  }
  // The generator's witness (feasible by construction) is a reference too.
  if (witness) {
    const ValidationReport v = validateSchedule(inst, *witness);
    if (v.feasible) best = std::min(best, v.makespan), reference = true;
  }
  return best;
}

// One instance: each method's schedule (the median time over the repeats), scored against
// the best known makespan; adds to the rows and returns the instance's entry.
json evaluateInstance(const EvaluationOptions& options, const InstanceFile& file,
                      const std::string& name, Evaluated& e, int& withReference) {
  const Instance& inst = file.instance;
  bool reference = false;
  double best = referenceMakespan(options, inst, file.witness, name, reference);
  withReference += reference;
  std::vector<ValidationReport> reports;
  json entry = {{"instance", name}};
  for (std::size_t m = 0; m < e.policies.size(); ++m) {
    Schedule s;
    std::vector<double> times;
    for (int rep = 0; rep < options.repeats; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      s = e.sampled[m] ? constructiveSchedule(options.methods[m], inst, e.contexts[m])
                       : e.policies[m]->schedule(inst);
      times.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    reports.push_back(validateSchedule(inst, s));
    e.rows[m].millis.push_back(median(times));
    if (reports.back().feasible) best = std::min(best, reports.back().makespan);
  }
  for (std::size_t m = 0; m < e.policies.size(); ++m) {
    const ValidationReport& v = reports[m];
    MethodRow& row = e.rows[m];
    const QualityScore q = qualityScore(inst, v);
    ++row.instances;
    row.feasible += v.feasible;
    row.score += q.normalized;
    row.rawScore += q.raw;
    const double gap = std::isfinite(best) ? (v.makespan - best) / best : 0.0;
    row.gapAll += gap;
    if (v.feasible) row.gapFeasible += gap, ++row.feasibleForGap;
    entry[row.name] = {{"feasible", v.feasible},
                       {"feasible_tasks", v.numFeasible},
                       {"makespan", v.makespan},
                       {"score", q.normalized},
                       {"score_raw", q.raw},
                       {"gap", gap},
                       {"milliseconds", row.millis.back()}};
  }
  entry["best_known"] = std::isfinite(best) ? json(best) : json(nullptr);
  entry["best_from_reference"] = reference;
  return entry;
}

// The table of the rows (evaluation.md) and their summary (evaluation.json's "summary").
void writeEvaluationTable(const EvaluationOptions& options, const std::vector<MethodRow>& rows,
                          int withReference, const RunProvenance& prov, std::string& md,
                          json& summary) {
  md = fmt::format(
      "{} instances from {}; best known makespan: the best feasible schedule among {}the "
      "generator's witness and the methods' ({} instances with a reference or witness). "
      "Commit {}, {}.{}\n\n"
      "| method | feasible | mean score (normalised) | mean score (raw, of |T|+1) | mean "
      "makespan gap, all | mean gap, feasible only | median time per instance (ms) |\n"
      "|---|---|---|---|---|---|---|\n",
      options.instancePaths.size(), options.source,
      options.bestDir.empty() ? std::string() : "the files in " + options.bestDir + ", ",
      withReference, prov.commit, prov.cpu,
      options.rollouts.count > 1
          ? fmt::format(" Learned methods and cedf: the best of {} rollouts (the greedy one and "
                        "{} sampled at temperature {}, cedf's at {}; seed {}).",
                        options.rollouts.count, options.rollouts.count - 1,
                        options.rollouts.policyTemperature, options.rollouts.heuristicTemperature,
                        options.seed)
          : std::string());
  summary = json::array();
  for (const MethodRow& r : rows) {
    const double n = std::max(1, r.instances);
    md += fmt::format("| {} | {:.0f}% | {:.4f} | {:.3f} | {:.2f}% | {} | {:.3f} |\n", r.name,
                      100.0 * r.feasible / n, r.score / n, r.rawScore / n, 100 * r.gapAll / n,
                      r.feasibleForGap
                          ? fmt::format("{:.2f}%", 100 * r.gapFeasible / r.feasibleForGap)
                          : std::string("-"),
                      median(r.millis));
    summary.push_back({{"method", r.name},
                       {"instances", r.instances},
                       {"feasible_share", r.feasible / n},
                       {"mean_score", r.score / n},
                       {"mean_score_raw", r.rawScore / n},
                       {"mean_gap", r.gapAll / n},
                       {"mean_gap_feasible",
                        r.feasibleForGap ? json(r.gapFeasible / r.feasibleForGap) : json(nullptr)},
                       {"median_milliseconds", median(r.millis)}});
  }
}

}  // namespace

Evaluation evaluatePolicies(const EvaluationOptions& options, Progress* progress) {
  Evaluation out;
  Evaluated e = evaluatedMethods(options);
  json perInstance = json::array();
  int withReference = 0;
  for (std::size_t n = 0; n < options.instancePaths.size(); ++n) {
    if (interruptRequested()) {
      out.interrupted = true;
      break;
    }
    const InstanceFile file = readInstanceFile(options.instancePaths[n]);
    if (!file.instance.hasTravel())
      throw InputError(options.instancePaths[n] + ": travel: missing");
    const std::string name = fs::path(options.instancePaths[n]).stem().string();
    perInstance.push_back(evaluateInstance(options, file, name, e, withReference));
    if (progress) progress->update(static_cast<long>(n + 1));
  }
  const RunProvenance prov = runProvenance();
  json summary;
  writeEvaluationTable(options, e.rows, withReference, prov, out.markdown, summary);
  out.document = json{{"summary", summary},
                      {"policy_rollouts", options.rollouts.count},
                      {"policy_temperature", options.rollouts.policyTemperature},
                      {"heuristic_temperature", options.rollouts.heuristicTemperature},
                      {"seed", options.seed},
                      {"instances", perInstance},
                      {"commit", prov.commit},
                      {"host", prov.host},
                      {"cpu", prov.cpu}};
  return out;
}

}  // namespace headstart

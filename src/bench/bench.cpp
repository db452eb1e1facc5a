#include "headstart/bench/bench.hpp"
#include "headstart/bench/run_record.hpp"

#include "run_store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <thread>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/core/progress.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/core/stats.hpp"
#include "headstart/core/workers.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/io/option_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/methods/outcome.hpp"
#include "headstart/methods/report_json.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace fs = std::filesystem;
using namespace detail;  // the run store (run_store.hpp)
using nlohmann::json;

std::string BenchMethod::label() const {
  const std::string first = rollouts > 0 ? name + "@" + std::to_string(rollouts) : name;
  const std::string base =
      (stage.empty() ? first : first + "+" + stage) + (trustRegion ? "+pas" : "") +
      (proofBounds ? "+bounds" : "") + (localBranching ? "+local" : "") +
      (branching.empty() ? "" : "+" + branching) + (solver.empty() ? "" : "+" + solver) +
      (escalateTo.empty() ? "" : "+to-" + escalateTo);
  return mode == WarmStartMode::Full ? base : base + ":assignment";
}

std::optional<BenchMethod> parseBenchMethod(const std::string& text) {
  // START[@N][+TOKEN...][:MODE]: the tokens (the stage, repair or lns; pas, bounds, local,
  // prio or lprio, an engine, to-ENGINE) in any order, each once; the label writes them in one
  // order.
  BenchMethod m;
  const auto colon = text.find(':');
  if (colon != std::string::npos) {
    const auto mode = warmStartModeFromString(text.substr(colon + 1));
    if (!mode) return std::nullopt;
    m.mode = *mode;
  }
  std::vector<std::string> tokens;
  for (std::size_t from = 0, plus = 0; plus != std::string::npos; from = plus + 1) {
    plus = text.substr(0, colon).find('+', from);
    tokens.push_back(text.substr(from, (plus == std::string::npos ? colon : plus) - from));
  }
  m.name = tokens.front();
  for (std::size_t i = 1; i < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    bool* flag = t == "pas"      ? &m.trustRegion
                 : t == "bounds" ? &m.proofBounds
                 : t == "local"  ? &m.localBranching
                                 : nullptr;
    if (flag) {
      if (*flag) return std::nullopt;
      *flag = true;
    } else if (t == "prio" || t == "lprio") {
      if (!m.branching.empty()) return std::nullopt;
      m.branching = t;
    } else if (std::find(solverNames().begin(), solverNames().end(), t) != solverNames().end()) {
      if (!m.solver.empty()) return std::nullopt;
      m.solver = t;
    } else if (t.rfind("to-", 0) == 0 && std::find(solverNames().begin(), solverNames().end(),
                                                   t.substr(3)) != solverNames().end()) {
      if (!m.escalateTo.empty()) return std::nullopt;
      m.escalateTo = t.substr(3);
    } else if (const auto pipeline = findMethod(t + "+milp");
               pipeline && pipeline->kind == MethodKind::Pipeline && t != "auto") {
      if (!m.stage.empty()) return std::nullopt;
      m.stage = t;
    } else {
      return std::nullopt;
    }
  }
  // All need a stage: they change the pipelines' proof.
  if ((m.proofBounds || m.trustRegion || m.localBranching || !m.branching.empty()) &&
      m.stage.empty())
    return std::nullopt;
  m.start = m.name == "baseline" ? BenchStart::Cold
            : m.name == "oracle" ? BenchStart::Oracle
            : m.name == "auto"   ? BenchStart::Auto
                                 : BenchStart::Policy;
  if (!m.stage.empty() && m.start == BenchStart::Cold) return std::nullopt;
  if (const auto at = m.name.find('@'); at != std::string::npos) {
    // "@N": digits only, 1 to 10000, on a start that rolls out.
    const std::string digits = m.name.substr(at + 1);
    m.name.resize(at);
    if (digits.empty() || digits.size() > 5 || digits.front() == '0' ||
        digits.find_first_not_of("0123456789") != std::string::npos || !rollsOut(m.name))
      return std::nullopt;
    m.rollouts = std::stoi(digits);
    if (m.rollouts > 10000) return std::nullopt;
  }
  if (m.start == BenchStart::Cold)
    return m.mode == WarmStartMode::Full ? std::optional(m) : std::nullopt;
  // auto: the method as `solve` runs it by default, its own start and plan (no stage).
  if (m.start == BenchStart::Auto)
    return m.stage.empty() && m.mode == WarmStartMode::Full && m.rollouts == 0 && !m.proofBounds &&
                   !m.trustRegion && !m.localBranching && m.branching.empty()
               ? std::optional(m)
               : std::nullopt;
  const auto info = findMethod(m.name);
  if (m.start == BenchStart::Oracle || (info && info->kind == MethodKind::Constructive)) return m;
  return std::nullopt;
}

const OptionSet<BenchOptions>& benchOptionSet() {
  static const OptionSet<BenchOptions> set = [] {
    using B = BenchOptions;
    OptionSet<B> s("bench");
    s.shared<double>("time-limit", &B::timeLimitSeconds, "per run")
        .number("oracle-time-limit", &B::oracleTimeLimitSeconds, 0.1, 1e6,
                "time limit of the reference solve that finds the best known solution")
        .nest(&B::rollouts, rolloutOptionSet())
        .nest(&B::lns, lnsOptionSet())
        .nest(&B::proof, proofOptionSet())
        .nest(&B::prediction, predictionOptionSet())
        .nest(&B::trustRegion, trustRegionOptionSet())
        .nest(&B::escalation, escalationOptionSet());
    return s;
  }();
  return set;
}

// The paper's methods (Baseline, EDF, Constraint-Aware EDF, BC Only, BC RL), and the oracle
// start that bounds what any start can give.
constexpr const char* kPaperMethods = "baseline,edf,cedf,bc,bcrl,oracle";

std::optional<BenchPreset> benchPreset(const std::string& name) {
  // quick runs the learned starts too (issue 44: it ran none, while the demo's did).
  if (name == "quick") return BenchPreset{4, 10, 20, 2, 30.0, 60.0, kPaperMethods, ""};
  if (name == "paper") return BenchPreset{100, 10, 20, 10, 120.0, 600.0, kPaperMethods, ""};
  if (name == "paper-small") return BenchPreset{10, 10, 20, 2, 120.0, 120.0, kPaperMethods, ""};
  if (name == "scale") return BenchPreset{10, 20, 100, 1, 120.0, 600.0, "", ""};
  // Feasibility where it is hard (issue 42): tight 20 x 100 sites, each with its witness, so a
  // schedule exists; auto, the no-network pipeline and the learned start's, a minute each.
  if (name == "feasibility")
    return BenchPreset{10, 20, 100, 1, 60.0, 60.0, "auto,cedf+lns,bcrl+lns", "tight"};
  return std::nullopt;
}

std::vector<std::string> benchPresetNames() {
  return {"quick", "paper", "paper-small", "scale", "feasibility"};
}

double primalIntegral(const std::vector<std::pair<double, double>>& incumbents, double best,
                      double horizon) {
  double integral = 0.0, t = 0.0, gap = 1.0;
  for (const auto& [when, obj] : incumbents) {
    const double at = std::min(when, horizon);
    integral += gap * (at - t);
    t = at;
    const double denom = std::max(std::abs(obj), std::abs(best));
    gap = denom > 0 ? std::min(1.0, std::abs(obj - best) / denom) : 0.0;
  }
  integral += gap * std::max(0.0, horizon - t);
  return integral;
}

namespace {

struct Reference {
  Schedule schedule;
  double objective = kInf;
  bool proven = false;
  bool available = true;  ///< false: no schedule known (infeasible, or none found in time)
  std::string status;     ///< when not available: the reference solve's status
};

// Where a bench records that an instance has no reference (next to oracle/STEM.json), so that
// a resume skips it at once instead of solving it again.
std::string noReferencePath(const std::string& oraclePath) {
  return oraclePath.substr(0, oraclePath.size() - 5) + ".none.json";
}

// The best known solution of an instance: a long strong-formulation solve, cached on disk.
Reference bestKnown(const Instance& inst, const std::optional<Schedule>& witness,
                    const std::string& path, const BenchOptions& options) {
  Reference ref;
  const std::string nonePath = noReferencePath(path);
  if (fs::exists(nonePath)) {
    ref.available = false;
    ref.status = readNoReferenceStatus(nonePath);
    return ref;
  }
  if (fs::exists(path)) {
    const ScheduleFile file = readSchedule(path, inst);
    ref.schedule = file.schedule;
    ref.objective = makespan(file.schedule);
    ref.proven = file.document.value("proven_optimal", false);
    return ref;
  }
  MilpSolveOptions o;
  o.solver = options.solver;
  o.formulation = Formulation::Strong;
  o.solverOptions.timeLimitSeconds = options.oracleTimeLimitSeconds;
  const MilpScheduleResult r = solveSchedulingMilp(inst, o);
  if (!r.schedule) {
    // No solution at all: fall back to the generator's witness when there is one.
    if (!witness) {
      // Recorded and skipped: one infeasible (or, in the time given, unsolvable) instance
      // does not abort the bench; the summary names it.
      ref.available = false;
      ref.status = toString(r.solve.status);
      writeFileAtomic(nonePath, prettyJson({{"instance", inst.name()},
                                            {"fingerprint", inst.fingerprint()},
                                            {"status", ref.status},
                                            {"reference_seconds", r.solve.seconds}}));
      return ref;
    }
    ref.schedule = *witness;
  } else {
    ref.schedule = *r.schedule;
  }
  ref.objective = makespan(ref.schedule);
  ref.proven = r.solve.status == SolveStatus::Optimal;
  writeSchedule(path, inst, ref.schedule, "oracle",
                {{"proven_optimal", ref.proven}, {"reference_seconds", r.solve.seconds}});
  return ref;
}

}  // namespace

namespace {

// The context of one run: the folder's stage settings, the method's tokens over them, the
// run's seed and formulation.
MethodContext runContext(const BenchOptions& options, const BenchMethod& method, Formulation f,
                         int seed) {
  MethodContext ctx;
  ctx.timeLimitSeconds = options.timeLimitSeconds;
  ctx.seed = static_cast<std::uint64_t>(seed);
  ctx.milp.solver = method.solver.empty() ? options.solver : method.solver;
  ctx.milp.formulation = f;
  ctx.milp.solverOptions.seed = seed;
  ctx.startMode = method.mode;
  ctx.repair.seconds = std::min(10.0, options.timeLimitSeconds);
  ctx.lns = options.lns;
  ctx.proof = options.proof;
  ctx.prediction = options.prediction;
  ctx.trustRegion = options.trustRegion;
  if (method.localBranching) ctx.proof.handOff = HandOff::Local;
  if (method.proofBounds) ctx.proof.bounds = true;
  // +prio: the polished start's assignment; +lprio: the learned policy's
  // prediction (the folder's trust-region policy, bcrl when none is set).
  const std::string learned =
      options.trustRegion.policy.empty() ? std::string("bcrl") : options.trustRegion.policy;
  if (method.branching == "prio")
    ctx.proof.branching = ProofBranching::Start;
  else if (method.branching == "lprio")
    ctx.proof.branching = *enumFromName<ProofBranching>(learned);
  if (method.trustRegion) ctx.trustRegion.policy = learned;
  ctx.escalation = options.escalation;
  if (!method.escalateTo.empty()) ctx.escalation.engine = method.escalateTo;
  // The folder's escalation does not apply to a method whose engine it names.
  if (ctx.escalation.engine == ctx.milp.solver) ctx.escalation.engine.clear();
  return ctx;
}

// The method's result as a solve on the run's clock (the start's own time first), and its
// incumbents on that clock. Where no MILP ran, repair proved the instance infeasible or the
// polished start reached the makespan lower bound (optimal: the bound is the proof).
MilpScheduleResult onRunClock(const MethodResult& mr, double methodSeconds,
                              std::vector<std::pair<double, double>>& incumbents) {
  const double offset = methodSeconds;
  for (const auto& e : mr.trajectory) incumbents.emplace_back(offset + e.seconds, e.objective);
  MilpScheduleResult r;
  if (mr.milp) {
    r = *mr.milp;
  } else {
    r.solve.status = mr.status;
    r.solve.seconds = mr.seconds;
    r.schedule = mr.schedule;
    if (mr.schedule && mr.status == SolveStatus::Optimal) {
      r.solve.objective = r.solve.bound = mr.makespan;
      r.solve.gap = 0.0;
      r.solve.secondsToProof = mr.seconds;
      r.solve.secondsToBest = mr.trajectory.empty() ? mr.seconds : mr.trajectory.back().seconds;
    }
  }
  r.solve.seconds += offset;
  r.solve.secondsToFirst = incumbents.empty() ? kInf : incumbents.front().first;
  r.solve.secondsToBest += offset;
  r.solve.secondsToProof += offset;
  return r;
}

// What repair, LNS, the trust region and the guidance did, as a bench record holds it
// (nothing for a method without a head start).
std::optional<json> headStartRecord(const MethodResult& mr, const BenchMethod& method) {
  const HeadStartReport& h = mr.headStart;
  if (!((!method.stage.empty() || method.start == BenchStart::Auto) && h.repair))
    return std::nullopt;
  json headStart = {{"repair_feasible", h.repair->feasible},
                    {"repair_seconds", h.repair->seconds},
                    {"repair_reassigned", h.repair->reassignedTasks},
                    {"repair_freed", h.repair->freedTasks},
                    {"seconds", mr.headStartSeconds}};
  if (h.lns) {
    headStart["lns_iterations"] = h.lns->iterations;
    headStart["lns_makespan"] = h.lns->makespan;
  }
  if (h.trustRegion)
    headStart["trust_region"] = {{"policy", h.trustRegion->policy},
                                 {"status", toString(h.trustRegion->status)},
                                 {"improved", h.trustRegion->improved},
                                 {"start_inside", h.trustRegion->startInside},
                                 {"seconds", h.trustRegion->seconds}};
  if (h.guidance) {
    headStart["guidance"] = h.guidance->policy;
    headStart["guidance_seconds"] = h.guidance->seconds;
  }
  return headStart;
}

std::optional<double> finite(double v) {
  return std::isfinite(v) ? std::optional(v) : std::nullopt;
}

// The primal gap to the best known solution at fixed times (for runs that cannot prove).
std::map<std::string, double> primalGapAt(const std::vector<std::pair<double, double>>& incumbents,
                                          double best, double timeLimit) {
  std::map<std::string, double> gaps;
  for (double at : {1.0, 5.0, 10.0, 30.0, 60.0, 120.0, 300.0, 600.0}) {
    if (at > timeLimit + 1e-9) break;
    double gap = 1.0;
    for (const auto& [when, obj] : incumbents)
      if (when <= at)
        gap = std::min(1.0, std::abs(obj - best) / std::max({std::abs(obj), std::abs(best), 1e-9}));
    gaps[fmt::format("{:g}", at)] = gap;
  }
  return gaps;
}

// A proof the best known solution contradicts: CBC 2.10.8 has been seen to call a start-fed
// strong-formulation solve optimal above the true optimum (preprocessing and cuts together;
// docs/benchmarks.md). Such a run is kept, marked, and counted as unproven; a run that beats
// a proven reference marks the reference instead.
void checkAgainstReference(const MilpScheduleResult& r, const Reference& ref, RunRecord& rec) {
  const double tol = 1e-6 * std::max(1.0, std::abs(ref.objective));
  if (r.solve.status == SolveStatus::Optimal && r.solve.objective > ref.objective + tol) {
    rec.proofContradicted = true;
    spdlog::warn(
        "bench: {} {} seed {}: the solver claims optimal at {:.6g}, but {:.6g} is known: "
        "counted as unproven",
        rec.instance, rec.method, rec.seed, r.solve.objective, ref.objective);
  }
  if (std::isfinite(r.solve.objective) && r.solve.objective < ref.objective - tol && ref.proven)
    rec.beatsProvenReference = true;
}

// The record of one run (docs/formats.md, "bench"; bench/run_record.hpp): the method's
// result on the run's clock (the start's own time first), its start and head start, the
// primal gap at fixed times and the incumbents, beside the reference and the provenance.
RunRecord runRecord(const BenchOptions& options, const Instance& inst, const std::string& stem,
                    const BenchMethod& method, Formulation f, int seed, const MethodContext& ctx,
                    const MethodResult& mr, double methodSeconds,
                    const std::optional<RolloutReport>& rollouts, const Reference& ref,
                    const RunProvenance& prov) {
  std::vector<std::pair<double, double>> incumbents;
  const MilpScheduleResult r = onRunClock(mr, methodSeconds, incumbents);
  RunRecord rec;
  rec.instance = stem;
  rec.fingerprint = inst.fingerprint();
  rec.agents = inst.numAgents();
  rec.tasks = inst.numTasks();
  rec.method = method.label();
  rec.formulation = toString(f);
  rec.solver = options.solver;
  rec.engine = !mr.milp ? std::string() : mr.plan ? mr.plan->solver : ctx.milp.solver;
  rec.seed = seed;
  rec.timeLimit = options.timeLimitSeconds;
  rec.methodSeconds = methodSeconds;
  rec.headStartSeconds = mr.headStartSeconds;
  rec.status = toString(r.solve.status);
  rec.seconds = r.solve.seconds;
  rec.secondsToFirst = finite(r.solve.secondsToFirst);
  rec.secondsToBest = finite(r.solve.secondsToBest);
  rec.secondsToProof = finite(r.solve.secondsToProof);
  rec.objective = finite(r.solve.objective);
  rec.bound = finite(r.solve.bound);
  rec.gap = finite(r.solve.gap);
  rec.nodes = r.solve.nodes;
  rec.bestKnown = ref.objective;
  rec.bestKnownProven = ref.proven;
  rec.primalIntegral = primalIntegral(incumbents, ref.objective, r.solve.seconds);
  rec.startAccepted = r.solve.startAccepted;
  rec.commit = prov.commit;
  rec.host = prov.host;
  rec.cpu = prov.cpu;
  rec.headStart = headStartRecord(mr, method);
  if (mr.plan) rec.plan = mr.plan->method;
  // The schedule file's contract, the same words solve and Python give.
  nlohmann::json contract =
      toJson(summarizeResult(inst, mr, ctx.milp.objective, ctx.milp.solver, ctx.lns.deterministic));
  contract.erase("trajectory");
  contract.erase("seconds_to_first");
  rec.result = std::move(contract);
  if (mr.escalation) rec.escalation = toJson(*mr.escalation);
  if (rollouts) rec.startRollouts = toJson(*rollouts);
  if (const std::optional<Schedule>& handed = mr.usedStart ? mr.usedStart : mr.rawStart) {
    const ValidationReport v = validateSchedule(inst, *handed);
    rec.startFeasible = v.feasible;
    rec.startScore = qualityScore(inst, v).raw;
    rec.startMakespan = v.makespan;
  }
  if (r.schedule) rec.finalScore = qualityScore(inst, validateSchedule(inst, *r.schedule)).raw;
  rec.primalGapAt = primalGapAt(incumbents, ref.objective, options.timeLimitSeconds);
  // The incumbent trajectory, for the report's primal gap over time.
  rec.incumbents.emplace();
  for (const auto& [when, obj] : incumbents)
    if (std::isfinite(when) && std::isfinite(obj)) rec.incumbents->emplace_back(when, obj);
  checkAgainstReference(r, ref, rec);
  return rec;
}

// One run: the start (the oracle's reference, or a policy's schedule, timed, the policy
// loaded beforehand), then the registry's milp, its pipeline START+STAGE, or auto; its
// record, or nothing when it was interrupted.
std::optional<json> runOne(const BenchOptions& options, const Instance& inst,
                           const std::string& stem, const BenchMethod& method, Formulation f,
                           int seed, const Reference& ref,
                           const std::map<std::string, std::unique_ptr<Policy>>& policies,
                           const RunProvenance& prov) {
  MethodContext ctx = runContext(options, method, f, seed);
  double methodSeconds = 0.0;
  std::optional<RolloutReport> rollouts;  // the start's, when it is the best of several
  const auto t0 = std::chrono::steady_clock::now();
  if (method.start == BenchStart::Oracle) {
    ctx.start = ref.schedule;
    ctx.startName = "oracle";
  } else if (method.start == BenchStart::Policy) {
    ctx.rollouts = options.rollouts;
    if (method.rollouts > 0) ctx.rollouts.count = method.rollouts;
    ctx.model = options.models.count(method.name) ? options.models.at(method.name) : "";
    // Its rollouts end by half the run's time limit (the method's time counts whole).
    const auto halfway = [&t0, &options](double next) {
      return interruptRequested() ||
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() + next >
                 0.5 * options.timeLimitSeconds;
    };
    ctx.start = ctx.rollouts.count > 1 && rollsOut(method.name)
                    ? constructiveSchedule(method.name, inst, ctx, &rollouts, halfway)
                    : policies.at(method.name)->schedule(inst);
    ctx.startName = method.name;
    ctx.model.clear();  // the start is made
    methodSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  // Every method's time counts whole: policy, head start and proof.
  ctx.timeLimitSeconds = std::max(0.01, options.timeLimitSeconds - methodSeconds);
  // auto makes its own start (its time counts inside the method).
  const MethodResult mr = runMethod(method.start == BenchStart::Auto ? std::string("auto")
                                    : method.stage.empty()           ? std::string("milp")
                                                                     : method.stage + "+milp",
                                    inst, ctx);
  if (mr.status == SolveStatus::Interrupted) return std::nullopt;  // not a result
  return toJson(
      runRecord(options, inst, stem, method, f, seed, ctx, mr, methodSeconds, rollouts, ref, prov));
}

}  // namespace

namespace {

// Where the runs go: `jobs` worker processes on each MPI rank; with more than one worker in
// all, each appends to its own shard and rank 0 merges them at the end.
struct Shards {
  std::string outDir, runsPath;
  int rank = 0, jobs = 1, workers = 1;
  std::string path(int worker) const {
    return workers > 1 ? (fs::path(outDir) / fmt::format("runs.rank{}.jsonl", worker)).string()
                       : runsPath;
  }
  bool mine(const std::string& p) const {
    for (int j = 0; j < jobs; ++j)
      if (p == path(rank * jobs + j)) return true;
    return false;
  }
};

// What every worker of one bench shares: the options, the instances (read once), the runs
// already done, the policies (loaded once; a bad model file fails before any solve) and
// the provenance.
struct BenchWork {
  const BenchOptions& options;
  std::vector<Instance> instances;
  std::vector<std::optional<Schedule>> witnesses;  ///< the files' (the reference of last resort)
  std::set<std::string> done;
  std::map<std::string, std::unique_ptr<Policy>> policies;
  RunProvenance prov;
  Shards shards;
  std::string oraclePath(std::size_t n) const {
    return (fs::path(options.outDir) / "oracle" /
            (fs::path(options.instancePaths[n]).stem().string() + ".json"))
        .string();
  }
  long runsPerInstance() const {
    return static_cast<long>(options.formulations.size() * options.methods.size() *
                             static_cast<std::size_t>(options.runs));
  }
};

void loadBenchInputs(BenchWork& w) {
  const BenchOptions& options = w.options;
  for (const BenchMethod& m : options.methods)
    if (m.start == BenchStart::Policy && !w.policies.count(m.name)) {
      const auto model = options.models.find(m.name);
      w.policies[m.name] =
          constructivePolicy(m.name, model == options.models.end() ? "" : model->second);
    }
  for (const auto& p : options.instancePaths) {
    InstanceFile file = readInstanceFile(p);
    w.instances.push_back(std::move(file.instance));
    w.witnesses.push_back(std::move(file.witness));
    if (!w.instances.back().hasTravel())
      throw InputError(p + ": travel: missing (run `headstart plan` first)");
  }
}

// The runs of one worker: position `index` in the canonical order goes to index % workers.
// Counts what it ran in `ranNow` and every run it passes in `finished`.
void runShard(const BenchWork& w, int worker, Progress* progress, long& finished, int& ranNow) {
  const BenchOptions& options = w.options;
  const int workers = w.shards.workers;
  const std::string myPath = w.shards.path(worker);
  long index = -1;
  for (std::size_t n = 0; n < w.instances.size(); ++n) {
    const Instance& inst = w.instances[n];
    const std::string stem = fs::path(options.instancePaths[n]).stem().string();
    const Reference ref = bestKnown(inst, w.witnesses[n], w.oraclePath(n), options);
    if (!ref.available) {
      if (worker == 0)
        spdlog::warn("bench: {}: no reference solution ({}): instance skipped", stem, ref.status);
      if (progress) progress->update(finished += w.runsPerInstance());
      index += w.runsPerInstance();
      continue;
    }
    for (const Formulation f : options.formulations)
      for (const BenchMethod& method : options.methods)
        for (int seed = 1; seed <= options.runs; ++seed) {
          if (interruptRequested()) return;
          ++index;
          if (index % workers != worker) continue;
          const std::string key =
              runKey(inst.fingerprint(), method.label(), toString(f), options.solver, seed);
          if (w.done.count(key)) {
            if (progress) progress->update(finished += workers);
            continue;
          }
          const std::optional<json> rec =
              runOne(options, inst, stem, method, f, seed, ref, w.policies, w.prov);
          if (!rec) return;
          appendLine(myPath, rec->dump());
          ++ranNow;
          if (progress) progress->update(finished += workers);
        }
  }
}

// Every worker's shard, in worker processes where there are several (the parent follows
// their files for the progress bar). Returns the runs done now by this process.
int runShards(const BenchWork& w) {
  const int rank = w.shards.rank, jobs = w.shards.jobs;
  const long total = static_cast<long>(w.instances.size()) * w.runsPerInstance();
  long finished = 0;
  int ranNow = 0;
  std::optional<Progress> progress;
  if (rank == 0) progress.emplace("bench", total);
  if (jobs == 1) {
    runShard(w, rank, progress ? &*progress : nullptr, finished, ranNow);
  } else {
    runWorkerProcesses(
        jobs,
        [&](int j) {
          long f = 0;
          int r = 0;
          runShard(w, rank * jobs + j, nullptr, f, r);
        },
        [&] {
          if (!progress) return;
          long lines = 0;
          for (const auto& e : fs::directory_iterator(w.options.outDir))
            if (e.path().extension() == ".jsonl")
              lines += static_cast<long>(readRuns(e.path().string()).size());
          progress->update(std::min(total, lines));
        },
        "bench");
  }
  if (progress) progress->finish();
  return ranNow;
}

}  // namespace

int runBench(const BenchOptions& options) {
  if (options.instancePaths.empty()) throw InputError("bench: no instances");
  if (options.methods.empty()) throw InputError("--methods: no methods");
  fs::create_directories(fs::path(options.outDir) / "oracle");
  if (parallelRank() == 0) {
    lockFolder(options.outDir);
    requireSameSettings(options);
  }
  BenchWork w{options, {}, {}, {}, {}, {}, {}};
  w.shards.outDir = options.outDir;
  w.shards.runsPath = (fs::path(options.outDir) / "runs.jsonl").string();
  w.shards.rank = parallelRank();
  w.shards.jobs = std::max(1, options.jobs);
  w.shards.workers = parallelSize() * w.shards.jobs;
  const Shards& shards = w.shards;
  w.done = finishedRuns(options, shards.runsPath,
                        [&shards](const std::string& p) { return shards.mine(p); });
  w.prov = runProvenance();
  loadBenchInputs(w);
  // References first, spread over the workers; then every worker reads them all.
  runWorkerProcesses(
      shards.jobs,
      [&](int j) {
        const int worker = shards.rank * shards.jobs + j;
        for (std::size_t n = static_cast<std::size_t>(worker); n < w.instances.size();
             n += static_cast<std::size_t>(shards.workers))
          bestKnown(w.instances[n], w.witnesses[n], w.oraclePath(n), options);
      },
      {}, "bench");
  parallelBarrier();
  int ranNow = runShards(w);
  if (shards.workers > 1) {
    // Merge: rank 0 writes runs.jsonl as one process would (canonical order), then drops
    // the shards. Every rank's lines are flushed before the barrier.
    parallelBarrier();
    mergeShards(options, w.instances, shards.runsPath, shards.workers, shards.rank);
    parallelBarrier();
  }
  if (shards.jobs > 1) {
    // The workers' runs were counted in their processes: count what the files gained.
    std::set<std::string> now;
    for (const json& r : readRuns(shards.runsPath)) now.insert(runKey(r));
    ranNow = 0;
    for (const auto& k : now) ranNow += !w.done.count(k);
  }
  return ranNow;
}

namespace {

// Time to proof, with unproven runs counted at the time limit (censored).
double censoredTime(const RunRecord& r) {
  return r.secondsToProof && !r.proofContradicted ? *r.secondsToProof : r.timeLimit;
}

template <class Stat>
json orNull(const std::vector<double>& v, Stat stat) {
  return v.empty() ? json(nullptr) : json(stat(v));
}

// The primal gap over time of a group of runs: median and quartiles over the runs that kept
// their incumbents, on a grid of times from 0.01 s to the time limit, spaced by factors of
// 1.25; null without such runs.
json primalGapCurve(const std::vector<const RunRecord*>& list) {
  std::vector<const RunRecord*> kept;
  for (const RunRecord* r : list)
    if (r->incumbents && r->bestKnown) kept.push_back(r);
  const double limit = list.front()->timeLimit;
  if (kept.empty() || !(limit > 0)) return nullptr;
  std::vector<double> grid;
  for (double at = std::min(0.01, limit); at < limit * (1 - 1e-9); at *= 1.25) grid.push_back(at);
  grid.push_back(limit);
  json med = json::array(), lo = json::array(), hi = json::array();
  for (const double at : grid) {
    std::vector<double> g;
    for (const RunRecord* r : kept) {
      const double best = *r->bestKnown;
      double gap = 1.0;
      for (const auto& [when, obj] : *r->incumbents)
        if (when <= at)
          gap =
              std::min(1.0, std::abs(obj - best) / std::max({std::abs(obj), std::abs(best), 1e-9}));
      g.push_back(gap);
    }
    med.push_back(median(g));
    lo.push_back(quantile(g, 0.25));
    hi.push_back(quantile(g, 0.75));
  }
  return {{"seconds", grid}, {"median", med}, {"q25", lo}, {"q75", hi}, {"runs", kept.size()}};
}

// The mean primal gap at each fixed time that every run of the group recorded.
json meanGapAt(const std::vector<const RunRecord*>& list) {
  json gapAt = json::object();
  for (const auto& [at, first] : list.front()->primalGapAt) {
    (void)first;
    std::vector<double> g;
    for (const RunRecord* r : list)
      if (const auto it = r->primalGapAt.find(at); it != r->primalGapAt.end())
        g.push_back(it->second);
    if (g.size() == list.size()) gapAt[at] = mean(g);
  }
  return gapAt;
}

// The key of a run's cold and oracle partners: instance, formulation, solver, seed.
std::string pairKey(const RunRecord& r) {
  return fmt::format("{}|{}|{}|{}|", r.fingerprint, r.formulation, r.solver, r.seed);
}

// The summary row of one group of runs (a formulation and a method); `times` holds every
// run's censored time by instance, formulation, solver, seed and method, for the ratios.
// The feasibility table's early mark: a schedule within this many seconds of a run's start.
constexpr double kScheduledWithinSeconds = 10.0;

json summaryRow(const std::vector<const RunRecord*>& list,
                const std::map<std::string, double>& times) {
  std::vector<double> t, nodes, toBaseline, toOracle, startScores, finalScores, pis, first;
  int proven = 0, accepted = 0, startsKnown = 0, contradicted = 0;
  // The result contract of each run that carries one: feasible or not, the gap to its own
  // best bound, and what that bound is (docs/formats.md, "The result contract").
  int withResult = 0, feasible = 0, scheduledBy10 = 0;
  std::vector<double> gaps;
  json boundKinds = json::object();
  for (const RunRecord* r : list) {
    // (Read field by field, each of its type: a runs.jsonl line is anybody's text.)
    if (r->result && r->result->is_object()) {
      const json& c = *r->result;
      const auto field = [&c](const char* name) {
        const auto it = c.find(name);
        return it == c.end() ? json() : *it;
      };
      ++withResult;
      feasible += field("feasible").is_boolean() && field("feasible").get<bool>();
      if (field("gap").is_number()) gaps.push_back(field("gap").get<double>());
      std::string kind =
          field("bound_kind").is_string() ? field("bound_kind").get<std::string>() : "none";
      if (field("bound_engine").is_string()) kind += " " + field("bound_engine").get<std::string>();
      boundKinds[kind] = boundKinds.value(kind, 0) + 1;
    }
    t.push_back(censoredTime(*r));
    nodes.push_back(static_cast<double>(r->nodes));
    pis.push_back(r->primalIntegral);
    if (r->secondsToFirst) first.push_back(*r->secondsToFirst);
    scheduledBy10 += r->secondsToFirst && *r->secondsToFirst <= kScheduledWithinSeconds;
    proven += r->status == "optimal" && !r->proofContradicted;
    contradicted += r->proofContradicted;
    if (r->startAccepted) {
      ++startsKnown;
      accepted += *r->startAccepted;
    }
    if (r->startScore) startScores.push_back(*r->startScore);
    if (r->finalScore) finalScores.push_back(*r->finalScore);
    const std::string base = pairKey(*r);
    if (auto b = times.find(base + "baseline"); b != times.end() && b->second > 0)
      toBaseline.push_back(censoredTime(*r) / b->second);
    if (auto o = times.find(base + "oracle"); o != times.end() && o->second > 0)
      toOracle.push_back(censoredTime(*r) / o->second);
  }
  const RunRecord& any = *list.front();
  const auto q25 = [](const std::vector<double>& v) { return quantile(v, 0.25); };
  const auto q75 = [](const std::vector<double>& v) { return quantile(v, 0.75); };
  return json(
      {{"formulation", any.formulation},
       {"mean_primal_gap_at", meanGapAt(list)},
       {"method", any.method},
       {"runs", list.size()},
       {"proven_share", static_cast<double>(proven) / static_cast<double>(list.size())},
       {"contradicted_proofs", contradicted},
       {"median_seconds", median(t)},
       {"q25_seconds", quantile(t, 0.25)},
       {"q75_seconds", quantile(t, 0.75)},
       {"mean_seconds", mean(t)},
       {"std_seconds", stddev(t)},
       {"median_nodes", median(nodes)},
       {"median_seconds_to_first", orNull(first, median)},
       {"mean_primal_integral", mean(pis)},
       {"ratio_to_baseline_median", orNull(toBaseline, median)},
       {"ratio_to_baseline_q25", orNull(toBaseline, q25)},
       {"ratio_to_baseline_q75", orNull(toBaseline, q75)},
       {"ratio_to_oracle_median", orNull(toOracle, median)},
       {"start_accepted_share",
        startsKnown ? json(static_cast<double>(accepted) / startsKnown) : json(nullptr)},
       {"mean_start_score", orNull(startScores, mean)},
       {"std_start_score", orNull(startScores, stddev)},
       {"median_start_score", orNull(startScores, median)},
       {"q25_start_score", orNull(startScores, q25)},
       {"q75_start_score", orNull(startScores, q75)},
       {"primal_gap_curve", primalGapCurve(list)},
       {"mean_final_score", orNull(finalScores, mean)},
       {"feasible_share",
        withResult ? json(static_cast<double>(feasible) / withResult) : json(nullptr)},
       {"median_gap_to_own_bound", orNull(gaps, median)},
       {"bound_kinds", boundKinds},
       // Feasibility at a glance (issue 42): runs with a feasible schedule at all, and
       // with one within kScheduledWithinSeconds of the run's start.
       {"scheduled_share", static_cast<double>(first.size()) / static_cast<double>(list.size())},
       {"scheduled_within_10s_share",
        static_cast<double>(scheduledBy10) / static_cast<double>(list.size())}});
}

// Per instance and formulation: each method's median time to proof over the seeds.
json perInstanceRows(const std::vector<RunRecord>& runs) {
  std::map<std::string, std::map<std::string, std::vector<double>>> perInstance;
  std::map<std::string, json> instanceInfo;
  std::vector<std::string> instanceOrder;
  for (const RunRecord& r : runs) {
    const std::string key = r.instance + "|" + r.formulation;
    if (!instanceInfo.count(key)) {
      instanceOrder.push_back(key);
      instanceInfo[key] = {{"instance", r.instance},
                           {"formulation", r.formulation},
                           {"best_known", r.bestKnown ? json(*r.bestKnown) : json(nullptr)}};
    }
    perInstance[key][r.method].push_back(censoredTime(r));
  }
  json instanceRows = json::array();
  for (const auto& key : instanceOrder) {
    json row = instanceInfo[key];
    json secs = json::object();
    for (const auto& [m, ts] : perInstance[key]) secs[m] = median(ts);
    row["median_seconds"] = secs;
    instanceRows.push_back(row);
  }
  return instanceRows;
}

}  // namespace

json summarizeRuns(const std::vector<json>& lines) {
  std::vector<RunRecord> runs;
  runs.reserve(lines.size());
  for (std::size_t n = 0; n < lines.size(); ++n)
    runs.push_back(runRecordFromJson(lines[n], fmt::format("run {}", n + 1)));
  // Index the censored times by (instance, formulation, solver, seed, method) for the ratios.
  std::map<std::string, double> times;
  std::vector<std::string> order;
  std::map<std::string, std::vector<const RunRecord*>> groups;
  for (const RunRecord& r : runs) {
    const std::string group = r.formulation + "|" + r.method;
    if (!groups.count(group)) order.push_back(group);
    groups[group].push_back(&r);
    times[pairKey(r) + r.method] = censoredTime(r);
  }
  json rows = json::array();
  for (const auto& group : order) rows.push_back(summaryRow(groups[group], times));
  std::set<std::string> instances;
  for (const RunRecord& r : runs) instances.insert(r.fingerprint);
  json out = {{"rows", rows},
              {"instances", instances.size()},
              {"runs", runs.size()},
              {"per_instance", perInstanceRows(runs)}};
  if (!runs.empty())
    out["provenance"] = {{"commit", runs.front().commit},
                         {"cpu", runs.front().cpu},
                         {"host", runs.front().host},
                         {"time_limit", runs.front().timeLimit}};
  return out;
}

std::vector<std::string> primalGapTimes(const json& summary) {
  std::vector<std::string> times;
  const auto& rows = summary.at("rows");
  if (rows.empty()) return times;
  const json gaps = rows.front().value("mean_primal_gap_at", json::object());  // kept alive
  for (const auto& [at, v] : gaps.items()) times.push_back(at);
  // By value (strtod, which never throws: the keys were checked when the runs were read).
  std::sort(times.begin(), times.end(), [](const std::string& a, const std::string& b) {
    return std::strtod(a.c_str(), nullptr) < std::strtod(b.c_str(), nullptr);
  });
  return times;
}

std::array<std::string, 3> resultColumns(const json& row) {
  const json share = row.value("feasible_share", json()),
             gap = row.value("median_gap_to_own_bound", json());
  const json counts = row.value("bound_kinds", json::object());  // kept alive for items()
  std::string kinds;
  for (const auto& [kind, count] : counts.items())
    kinds += fmt::format("{}{} {}", kinds.empty() ? "" : ", ", kind, count.get<int>());
  return {share.is_number() ? fmt::format("{:.0f}%", 100 * share.get<double>()) : "-",
          gap.is_number() ? fmt::format("{:.2f}%", 100 * gap.get<double>()) : "-",
          kinds.empty() ? "-" : kinds};
}

std::string summaryMarkdown(const json& summary) {
  auto cell = [](const json& v, const char* fmtSpec) -> std::string {
    if (!v.is_number()) return "-";
    return fmt::format(fmt::runtime(fmtSpec), v.get<double>());
  };
  std::string out =
      "| formulation | method | runs | proven | median time to proof (s) | mean ± sd (s) | median "
      "nodes | "
      "time / baseline (median [IQR]) | time / oracle | start accepted | start score | final score "
      "| feasible | gap to its bound (median) | bounds (runs) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& r : summary.at("rows")) {
    const auto result = resultColumns(r);
    out += fmt::format(
        "| {} | {} | {} | {:.0f}% | {} | {} ± {} | {} | {} [{}, {}] | {} | {} | {} | {} | {} | {} "
        "| "
        "{} |\n",
        r.at("formulation").get<std::string>(), r.at("method").get<std::string>(),
        r.at("runs").get<int>(), 100 * r.at("proven_share").get<double>(),
        cell(r.at("median_seconds"), "{:.2f}"), cell(r.at("mean_seconds"), "{:.2f}"),
        cell(r.at("std_seconds"), "{:.2f}"), cell(r.at("median_nodes"), "{:.0f}"),
        cell(r.at("ratio_to_baseline_median"), "{:.2f}"),
        cell(r.at("ratio_to_baseline_q25"), "{:.2f}"),
        cell(r.at("ratio_to_baseline_q75"), "{:.2f}"),
        cell(r.at("ratio_to_oracle_median"), "{:.2f}"),
        r.at("start_accepted_share").is_number()
            ? fmt::format("{:.0f}%", 100 * r.at("start_accepted_share").get<double>())
            : "-",
        cell(r.at("mean_start_score"), "{:.2f}"), cell(r.at("mean_final_score"), "{:.2f}"),
        result[0], result[1], result[2]);
  }
  // Feasibility at a glance: where a schedule was found at all, and how soon.
  out +=
      "\nSchedules found (a feasible one, by the run's clock):\n\n| formulation | method | runs | "
      "scheduled | within 10 s | median time to the first (s) | median gap to its bound |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const json& r : summary.at("rows")) {
    const auto share = [&](const char* name) {
      const json v = r.value(name, json());
      return v.is_number() ? fmt::format("{:.0f}%", 100 * v.get<double>()) : std::string("-");
    };
    const json gap = r.value("median_gap_to_own_bound", json());
    out += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} |\n", r.at("formulation").get<std::string>(),
        r.at("method").get<std::string>(), r.at("runs").get<int>(), share("scheduled_share"),
        share("scheduled_within_10s_share"),
        cell(r.value("median_seconds_to_first", json()), "{:.2f}"),
        gap.is_number() ? fmt::format("{:.2f}%", 100 * gap.get<double>()) : std::string("-"));
  }
  // Primal gaps at fixed times, when the runs recorded them.
  const auto& rows = summary.at("rows");
  if (!rows.empty() && !rows.front().value("mean_primal_gap_at", json::object()).empty()) {
    const std::vector<std::string> times = primalGapTimes(summary);
    out +=
        "\nMean primal gap to the best known solution (1 = no incumbent yet):\n\n| formulation | "
        "method |";
    for (const auto& t : times) out += fmt::format(" {} s |", t);
    out += "\n|---|---|";
    for (std::size_t i = 0; i < times.size(); ++i) out += "---|";
    out += "\n";
    for (const json& r : rows) {
      out += fmt::format("| {} | {} |", r.at("formulation").get<std::string>(),
                         r.at("method").get<std::string>());
      for (const auto& t : times)
        out += fmt::format(" {} |", cell(r.at("mean_primal_gap_at").value(t, json()), "{:.3f}"));
      out += "\n";
    }
  }
  if (summary.contains("provenance"))
    out += fmt::format(
        "\n{} instances, {} runs; time limit {} s; unproven runs count at the time limit. "
        "commit {}, CPU {}\n",
        summary.at("instances").get<int>(), summary.at("runs").get<int>(),
        summary["provenance"].value("time_limit", 0.0), summary["provenance"].value("commit", ""),
        summary["provenance"].value("cpu", ""));
  int contradicted = 0;
  for (const json& r : summary.at("rows")) contradicted += r.value("contradicted_proofs", 0);
  if (contradicted > 0)
    out += fmt::format(
        "\n{} run(s) claimed a proof of optimality above the best known solution; they count as "
        "unproven (runs.jsonl marks them `proof_contradicted`).\n",
        contradicted);
  if (summary.contains("skipped")) {
    out += fmt::format("\n{} instance(s) skipped, without a reference solution:",
                       summary.at("skipped").size());
    for (const json& s : summary.at("skipped"))
      out += fmt::format(" {} ({});", s.at("instance").get<std::string>(),
                         s.at("status").get<std::string>());
    out.back() = '\n';
  }
  return out;
}

}  // namespace headstart

// The experiment harness: instances x methods x formulations x solver seeds, each run a
// warm-started (or cold) MILP solve, one JSON line per run written as it goes, resumable,
// and a summary that compares every method with the cold solver and with the oracle.
#pragma once

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "headstart/core/option_set.hpp"
#include "headstart/methods/stages.hpp"
#include "headstart/milp/formulation.hpp"

namespace headstart {

/// Where a bench method's start comes from.
enum class BenchStart {
  Cold,    ///< `baseline`: no start, the MILP cold
  Oracle,  ///< `oracle`: the best known solution (the most any warm start can give)
  Policy,  ///< a constructive method's schedule (edf, cedf, bc, bcrl, a user's policy)
  Auto,    ///< `auto`: the method as `solve` runs it by default, its own start and plan
};

/// A way to start the solver: cold, from the best known solution, from a policy's
/// schedule, or `auto`.
struct BenchMethod {
  std::string name;  ///< baseline, oracle, auto, or the policy: edf, cedf, bc, bcrl, ...
  BenchStart start = BenchStart::Policy;
  /// "@N" after the name of a start that rolls out (cedf, bc, bcrl): the best of N rollouts
  /// (MethodContext::policyRollouts), whatever the folder's policy_rollouts; 0: the folder's.
  /// So one folder compares, say, cedf@1024+lns with bcrl@16+lns.
  int rollouts = 0;
  WarmStartMode mode = WarmStartMode::Full;
  /// The head start between the policy and the proof: "" (the raw start, the paper's
  /// experiment), "repair" (made feasible by sub-MILPs) or "lns" (repaired, then polished by
  /// large-neighbourhood search for BenchOptions::headStartSeconds).
  std::string stage;
  /// "+pas" after the stage: predict-and-search before the proof (MethodContext::trustRegion,
  /// with BenchOptions::trustRegion's policy, bcrl when none is set), so that one folder
  /// compares the pipeline with and without it side by side.
  bool trustRegion = false;
  /// "+bounds" (after +pas): the proof with the bounds its polished start implies
  /// (MethodContext::proofBounds "on"), whatever the folder's --proof-bounds.
  bool proofBounds = false;
  /// "+local": local branching around the polished start before the proof
  /// (MethodContext::handOff "local"), whatever the folder's hand-off.
  bool localBranching = false;
  /// "+prio" (last): the proof branches first on the polished start's assignment, up;
  /// "+lprio": on a learned policy's predicted assignment, most certain first
  /// (MethodContext::proofBranching). Empty: CBC's own branching.
  std::string branching;
  /// "+cbc", "+glpk" or "+highs" (anywhere among the suffixes): the MILP engine of this
  /// method's full MILP (the cold solve's, the raw start's, the pipeline's proof), whatever the
  /// folder's --solver; empty: the folder's. The runs' `solver` stays the folder's, so that
  /// `baseline+highs` is paired with the folder's cold `baseline`; `engine` names the one used.
  std::string solver;
  /// "+to-cbc", "+to-glpk" or "+to-highs": the method's full MILP escalates to that engine
  /// after the folder's --escalate-after seconds (MethodContext::escalation), whatever the
  /// folder's --escalate-to; empty: the folder's.
  std::string escalateTo;
  /// "edf", "bcrl+lns", "cedf+lns+pas", "cedf+lns+bounds", or "edf:assignment" for
  /// assignment-only starts.
  std::string label() const;
};
/// Parses "edf", "cedf:assignment", "bcrl+lns", "bcrl@16+lns", "cedf+repair", "cedf+lns+pas",
/// "bcrl+lns+pas+bounds", "bcrl+lns+bounds+local", "bcrl+lns+lprio", "oracle",
/// "baseline", "baseline+highs", "cedf@1024+lns+highs", "cedf@1024+lns+to-highs"; nullopt for
/// unknown names.
std::optional<BenchMethod> parseBenchMethod(const std::string& text);

/// Named experiment sizes: quick (4 instances of 10x20, 2 seeds, 30 s: minutes on 2 cores),
/// paper (100 instances of 10x20, 10 seeds, 120 s, the paper's five methods and the oracle, as
/// in the paper), paper-small (the same protocol on 10 instances and 2 seeds, the reference
/// solve 120 s: 18 minutes with --jobs 2 here; docs/paper.md), scale (10 instances of 20x100,
/// 1 seed, 120 s: proofs out of reach, primal gaps at fixed times instead).
struct BenchPreset {
  int instances, agents, tasks, runs;
  double timeLimitSeconds, oracleTimeLimitSeconds;
  std::string methods;  ///< --methods when not given ("": bench's default)
  std::string family;   ///< the generator's --family when not given ("": its own)
};
/// The presets' names, in the order the help lists them.
std::vector<std::string> benchPresetNames();
std::optional<BenchPreset> benchPreset(const std::string& name);

struct BenchOptions {
  // bench's own LNS head start, 0.5 s (solve's is 1 s). Set in the body: a default member
  // initialiser computed by a lambda makes GCC 12 warn, falsely, that the trust region's
  // policy string may be destroyed uninitialised (-Wmaybe-uninitialized) in every copy.
  BenchOptions() { lns.headStartSeconds = 0.5; }
  std::vector<std::string> instancePaths;
  std::vector<BenchMethod> methods;
  std::vector<Formulation> formulations = {Formulation::Strong};
  std::string solver = "cbc";
  int runs = 3;  ///< solver seeds 1..runs
  double timeLimitSeconds = 120.0;
  double oracleTimeLimitSeconds = 600.0;  ///< the reference solve for the best known solution
  std::string outDir;
  /// Model files of learned methods (bc, bcrl) other than the shipped ones, by method name.
  std::map<std::string, std::string> models;
  /// Worker processes on this machine (per MPI rank), each running its share of the runs
  /// with a one-thread solver. 1 keeps timings free of the runs' contention with each other.
  int jobs = 1;
  /// The folder's settings of the stages (a setting of the folder, kept in settings.json;
  /// benchOptionSet() names them): the starts' rollouts (a method's @N overrides the count),
  /// the `+lns` methods' LNS (0.5 s by default, counted in their time), the pipelines' proof
  /// (a method's +local, +bounds, +prio and +lprio override the hand-off, bounds and
  /// branching), the learned predictions, predict-and-search (+pas: with the folder's
  /// trust-region policy, bcrl when none is set) and the escalation of every full MILP (a
  /// method's +to-ENGINE overrides its engine).
  RolloutOptions rollouts;
  LnsStageOptions lns;
  ProofOptions proof;
  PredictionOptions prediction;
  TrustRegionOptions trustRegion;
  EscalationOptions escalation;
  /// More settings that decide what the runs measure (the generator's options when the
  /// instances are generated); with the limits above they are kept in OUT/settings.json, and
  /// a folder resumes only with the same ones.
  nlohmann::json settings = nlohmann::json::object();
};

/// The options of BenchOptions that the command line and settings.json name: the stages'
/// (the same as `solve`'s, with the folder's defaults) and the time limits.
const OptionSet<BenchOptions>& benchOptionSet();

/// Runs what `outDir/runs.jsonl` does not hold yet, appending one line per run (an
/// interrupted bench resumes where it stopped). Returns the number of runs done now. Throws
/// InputError when another bench holds the folder, or when it holds runs of other settings.
int runBench(const BenchOptions& options);

/// Reads runs.jsonl (a torn last line from an interrupted write is ignored; a missing file
/// holds no runs). Every other line must be a run with the fields the summary reads
/// (docs/formats.md), else InputError names the file, the line and the field.
std::vector<nlohmann::json> readRuns(const std::string& path);
/// The same, from the text of such a file; `path` names it in messages.
std::vector<nlohmann::json> parseRuns(const std::string& text, const std::string& path);
/// The status recorded in OUT/oracle/NAME.none.json, where a bench notes an instance it could
/// find no reference solution for ("unknown" when the record has none). InputError when the
/// file is not a JSON object or its status is not a string.
std::string readNoReferenceStatus(const std::string& path);

/// Per formulation and method: share proven optimal, median time to proof, median nodes,
/// mean and standard deviation of time, time as a ratio to baseline and to oracle (median of
/// per instance-and-seed ratios), start acceptance and quality scores.
nlohmann::json summarizeRuns(const std::vector<nlohmann::json>& runs);
std::string summaryMarkdown(const nlohmann::json& summary);
/// A summary row's result columns: the share of runs with a feasible schedule ("75%"), the
/// median gap to each run's own best bound ("0.12%") and the kinds of those bounds with their
/// counts ("engine cbc 3, makespan-lower-bound 1"); "-" where the runs carry no result.
std::array<std::string, 3> resultColumns(const nlohmann::json& row);
/// The times (seconds, as the summary's keys) of the rows' mean_primal_gap_at, in order.
std::vector<std::string> primalGapTimes(const nlohmann::json& summary);

/// The primal integral of a run over [0, horizon]: integral of the primal gap
/// |obj(t) - best| / max(|obj(t)|, |best|), 1 while there is no incumbent.
double primalIntegral(const std::vector<std::pair<double, double>>& incumbents, double best,
                      double horizon);

}  // namespace headstart

namespace headstart {

/// Writes the report of a bench folder: summary.md and summary.json, charts of the median
/// time to proof and start score with interquartile whiskers (time.svg/png, score.svg/png)
/// and of the primal gap over time (gap.svg/png), the site of the first instance
/// (site.png) beside each method's start on it as a Gantt chart, the interactive viewer of
/// those starts (view.html), and report.html tying them together: a headline sentence, the
/// summary, primal-gap and per-instance tables, links to the files. `instancePaths` are the
/// bench's instances (the first is the example). Returns the path of report.html.
std::string writeBenchReport(const std::string& outDir,
                             const std::vector<std::string>& instancePaths,
                             const std::vector<BenchMethod>& methods,
                             const std::map<std::string, std::string>& models = {});

}  // namespace headstart

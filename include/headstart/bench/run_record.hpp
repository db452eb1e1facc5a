// One line of a bench folder's runs.jsonl as a typed record: what bench writes for a run and
// what the summary reads back. Its fields are described once (src/bench/run_record.cpp's
// table: the JSON name, the field, whether a reader needs it), and that table both writes a
// record and checks a line as read, so that a line of the wrong shape is an InputError
// naming the file, the line and the field (docs/formats.md, "bench").
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace headstart {

struct RunRecord {
  // What was run.
  std::string instance, fingerprint;
  int agents = 0, tasks = 0;
  std::string method, formulation;
  std::string solver;  ///< the folder's engine (the pairing key)
  std::string engine;  ///< the one the run's full MILP used ("": none ran)
  int seed = 0;
  double timeLimit = 0.0;
  // How it went, on the run's clock (the start's own time first).
  double methodSeconds = 0.0;     ///< making the start outside the method (a policy's)
  double headStartSeconds = 0.0;  ///< repair and LNS before the proof
  std::string status;
  double seconds = 0.0;
  std::optional<double> secondsToFirst, secondsToBest, secondsToProof;  ///< null: never
  std::optional<double> objective, bound, gap;                          ///< null: none
  long long nodes = 0;
  std::optional<double> bestKnown;  ///< the reference's makespan
  bool bestKnownProven = false;
  double primalIntegral = 0.0;
  std::optional<bool> startAccepted;  ///< null: no start given
  std::string commit, host, cpu;
  // The stages' own records, as schedule files hold them (methods/report_json.hpp).
  std::optional<nlohmann::json> headStart, startRollouts, escalation;
  std::optional<std::string> plan;  ///< auto's method
  /// The result contract as the schedule file has it (methods/outcome.hpp: objective, bound
  /// and its kind, gap, status, stop reason, feasible, late tasks, repeatable), on the
  /// method's clock, without the trajectory (`incumbents` holds it on the run's clock).
  std::optional<nlohmann::json> result;
  // The start as handed on, and the result, as the validator scores them.
  std::optional<bool> startFeasible;
  std::optional<double> startScore, startMakespan, finalScore;
  /// The primal gap at fixed times, by the time as written ("1", "5", "10", ...).
  std::map<std::string, double> primalGapAt;
  /// The incumbent trajectory: (seconds on the run's clock, objective); empty (not an empty
  /// list) in lines of versions that did not record it.
  std::optional<std::vector<std::pair<double, double>>> incumbents;
  bool proofContradicted = false;     ///< a claimed proof above the best known schedule
  bool beatsProvenReference = false;  ///< a schedule below a proven reference
  /// Members this version does not know, kept as read.
  nlohmann::json other = nlohmann::json::object();
};

/// The line bench writes (keys in JSON's order; empty optional members left out, the
/// "null: ..." ones written as null).
nlohmann::json toJson(const RunRecord& run);
/// A line read back: InputError naming `where` and the field when a member the summary reads
/// is missing or of the wrong kind.
RunRecord runRecordFromJson(const nlohmann::json& line, const std::string& where);
/// The JSON names of the fields, in the table's order, and whether a reader needs each.
std::vector<std::pair<std::string, bool>> runRecordFields();

}  // namespace headstart

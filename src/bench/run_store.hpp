// The run store of a bench folder (src/bench/run_store.cpp): the runs' keys, appending a
// line, the folder's lock and settings, the runs already done, the workers' shards merged.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "headstart/bench/bench.hpp"
#include "headstart/world/instance.hpp"

namespace headstart::detail {

/// The identity of a run: instance, method, formulation, solver, seed.
std::string runKey(const std::string& fingerprint, const std::string& method,
                   const std::string& formulation, const std::string& solver, int seed);
std::string runKey(const nlohmann::json& run);

/// Appends a line and flushes it to the operating system at once, so a killed bench loses at
/// most the run in progress (a torn last line is skipped when reading).
void appendLine(const std::string& path, const std::string& line);

/// The settings that decide what a run measures, written to OUT/settings.json; InputError
/// when the folder holds runs of other settings.
void requireSameSettings(const BenchOptions& options);

/// One bench per folder at a time: an exclusive lock on OUT/.lock, held until the process
/// (and the workers it forks) ends; InputError when another holds it.
void lockFolder(const std::string& outDir);

/// The keys of the runs the folder holds (runs.jsonl and the workers' shards); a torn last
/// line of a file `mine` says this process appends to is dropped first.
std::set<std::string> finishedRuns(const BenchOptions& options, const std::string& runsPath,
                                   const std::function<bool(const std::string&)>& mine);

/// Rank 0 writes runs.jsonl in the canonical order from every shard, then drops the shards;
/// runs of other settings are kept at the end.
void mergeShards(const BenchOptions& options, const std::vector<Instance>& instances,
                 const std::string& runsPath, int workers, int rank);

}  // namespace headstart::detail

// The run store of a bench folder: the lines of runs.jsonl (checked as read against
// RunRecord's fields, bench/run_record.hpp),
// the folder's lock and settings, the workers' shards and their merge.
#include "run_store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "headstart/bench/run_record.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/io/option_json.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<json> parseRuns(const std::string& text, const std::string& path) {
  std::vector<json> runs;
  std::size_t pos = 0;
  int lineNumber = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    const bool last = end == std::string::npos;
    const std::string line = text.substr(pos, last ? std::string::npos : end - pos);
    pos = last ? text.size() : end + 1;
    ++lineNumber;
    if (line.empty()) continue;
    const std::string where = fmt::format("{}:{}", path, lineNumber);
    json run;
    try {
      run = parseJson(line, where);
    } catch (const InputError&) {
      // Only a torn last line (no newline: an interrupted write) is dropped; its run is done
      // again. Damage anywhere else is reported, never skipped silently.
      if (last) break;
      throw;
    }
    (void)runRecordFromJson(run, where);  // the schema, checked once
    runs.push_back(std::move(run));
  }
  return runs;
}

std::string readNoReferenceStatus(const std::string& path) {
  const json none = parseJson(readFile(path), path);
  if (!none.is_object())
    throw InputError(path + ": a record of an instance without a reference must be a JSON object");
  if (!none.contains("status")) return "unknown";
  if (!none.at("status").is_string())
    throw InputError(fmt::format("{}: field \"status\" must be a string, not {}", path,
                                 describeJson(none.at("status"))));
  return none.at("status").get<std::string>();
}

std::vector<json> readRuns(const std::string& path) {
  if (!fs::exists(path)) return {};
  return parseRuns(readFile(path), path);
}

namespace detail {

std::string runKey(const std::string& fingerprint, const std::string& method,
                   const std::string& formulation, const std::string& solver, int seed) {
  return fmt::format("{}|{}|{}|{}|{}", fingerprint, method, formulation, solver, seed);
}

std::string runKey(const json& r) {
  return runKey(r.at("fingerprint"), r.at("method"), r.at("formulation"), r.at("solver"),
                r.at("seed"));
}

// Appends a line and flushes it to the operating system at once, so a killed bench loses at
// most the run in progress (a torn last line is skipped when reading).
void appendLine(const std::string& path, const std::string& line) {
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (!f) throw std::runtime_error("cannot append to " + path);
  const std::string text = line + "\n";
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  std::fclose(f);
  if (!ok) throw std::runtime_error("cannot append to " + path);
}

// The settings that decide what a run measures; a folder resumes only with the same ones, or
// its summary would mix runs made with another time limit or other generated instances.
void requireSameSettings(const BenchOptions& options) {
  json settings = options.settings.is_object() ? options.settings : json::object();
  const json recorded = optionsToJson(benchOptionSet(), options);  // time limits included
  for (const auto& [key, value] : recorded.items()) settings[key] = value;
  const std::string path = (fs::path(options.outDir) / "settings.json").string();
  if (fs::exists(path)) {
    const json old = parseJson(readFile(path), path);
    for (const auto& [key, value] : settings.items()) {
      // Folders made before the hand-off was a choice handed a start.
      // Folders made before these were choices handed a start, with CBC's preprocessing on.
      // A setting the folder does not record had its default then (folders made before
      // the proof's preprocessing was a choice ran CBC's, on).
      const BoundOption<BenchOptions>* known = benchOptionSet().find(key);
      const json was = old.contains(key)           ? old.at(key)
                       : key == "proof_preprocess" ? json("on")
                       : known                     ? optionValueJson(known->defaultValue)
                                                   : json();
      if (!was.is_null() && was != value)
        throw InputError(fmt::format(
            "{}: this folder holds runs made with {} = {}, not {}: use another --out, or the "
            "same settings to resume",
            path, key, was.dump(), value.dump()));
    }
  }
  writeFileAtomic(path, prettyJson(settings));
}

// One bench per folder at a time: an exclusive lock on OUT/.lock, held until the process
// (and the workers it forks, which share the lock) ends.
void lockFolder(const std::string& outDir) {
  const std::string path = (fs::path(outDir) / ".lock").string();
  // A process that runs several benches on one folder (a resume in the same process) holds
  // the lock once.
  static std::set<std::string> held;
  const std::string key = fs::weakly_canonical(path).string();
  if (held.count(key)) return;
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError("cannot write " + path + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw InputError(outDir + ": another bench is writing this folder (" + path + " is locked)");
  // Deliberately kept open: the lock lasts as long as the process.
  held.insert(key);
}

// The runs the folder holds already (runs.jsonl and the workers' shards), by key; a torn last
// line of a file this process appends to is dropped first, or the next run would be glued to
// it.
std::set<std::string> finishedRuns(const BenchOptions& options, const std::string& runsPath,
                                   const std::function<bool(const std::string&)>& mine) {
  std::vector<std::string> shards;
  for (const auto& e : fs::directory_iterator(options.outDir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("runs.rank", 0) == 0 && e.path().extension() == ".jsonl")
      shards.push_back(e.path().string());
  }
  // Drop a torn last line before appending, or the next run would be glued to it.
  std::set<std::string> done;
  for (const std::string& path : [&] {
         std::vector<std::string> all = shards;
         all.push_back(runsPath);
         return all;
       }()) {
    if (!fs::exists(path)) continue;
    const std::string text = readFile(path);
    std::string kept;
    for (const json& r : readRuns(path)) {
      done.insert(runKey(r));
      kept += r.dump() + "\n";
    }
    if (kept != text && mine(path)) writeFileAtomic(path, kept);
  }
  return done;
}

// Rank 0 writes runs.jsonl as one process would (canonical order) from every shard, then
// drops the shards; runs of other settings are kept at the end.
void mergeShards(const BenchOptions& options, const std::vector<Instance>& instances,
                 const std::string& runsPath, int workers, int rank) {
  if (rank == 0) {
    std::map<std::string, json> byKey;
    std::vector<std::string> all = {runsPath};
    for (int r = 0; r < workers; ++r)
      all.push_back((fs::path(options.outDir) / fmt::format("runs.rank{}.jsonl", r)).string());
    for (const auto& e : fs::directory_iterator(options.outDir))
      if (e.path().filename().string().rfind("runs.rank", 0) == 0) all.push_back(e.path().string());
    for (const auto& path : all)
      for (json& r : readRuns(path)) byKey.emplace(runKey(r), std::move(r));
    std::string text;
    for (const Instance& inst : instances)
      for (const Formulation f : options.formulations)
        for (const BenchMethod& method : options.methods)
          for (int seed = 1; seed <= options.runs; ++seed) {
            auto it = byKey.find(
                runKey(inst.fingerprint(), method.label(), toString(f), options.solver, seed));
            if (it == byKey.end()) continue;
            text += it->second.dump() + "\n";
            byKey.erase(it);
          }
    for (const auto& [key, r] : byKey) text += r.dump() + "\n";  // runs of other settings, kept
    writeFileAtomic(runsPath, text);
    for (const auto& path : all)
      if (path != runsPath) fs::remove(path);
  }
}

}  // namespace detail

}  // namespace headstart

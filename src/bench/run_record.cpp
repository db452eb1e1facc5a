// A bench run's record and its one field table: each field's JSON name, its member, whether a
// reader needs it; the same table writes a line and checks one as read.
#include "headstart/bench/run_record.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <type_traits>

#include "headstart/core/error.hpp"
#include "headstart/io/json_reader.hpp"

namespace headstart {

namespace {

using nlohmann::json;

// How a member is written and read: always (null for an empty "null: ..." member), only when
// set (an optional member, or a flag only when true), or any JSON value kept as it is.
enum class Presence { Always, WhenSet, FlagWhenTrue };

struct Field {
  const char* key;
  bool required;  ///< a line without it is refused (the summary needs it)
  const char* kind;
  std::function<void(const RunRecord&, json&)> write;
  std::function<bool(RunRecord&, const json&)> read;  ///< false: of the wrong kind
};

bool isCount(const json& v) {
  return v.is_number_integer() && v.get<long long>() >= 0 &&
         v.get<long long>() <= std::numeric_limits<int>::max();
}

template <class V>
Field bind(const char* key, V RunRecord::*member, bool required,
           Presence presence = Presence::Always) {
  Field f{key, required, "", {}, {}};
  if constexpr (std::is_same_v<V, std::string>) {
    f.kind = "a string";
    f.write = [=](const RunRecord& r, json& j) { j[key] = r.*member; };
    f.read = [=](RunRecord& r, const json& v) {
      if (!v.is_string()) return false;
      r.*member = v.get<std::string>();
      return true;
    };
  } else if constexpr (std::is_same_v<V, int>) {
    f.kind = "an integer";
    f.write = [=](const RunRecord& r, json& j) { j[key] = r.*member; };
    f.read = [=](RunRecord& r, const json& v) {
      if (!isCount(v)) return false;
      r.*member = v.get<int>();
      return true;
    };
  } else if constexpr (std::is_same_v<V, long long>) {
    f.kind = "a number";
    f.write = [=](const RunRecord& r, json& j) { j[key] = r.*member; };
    f.read = [=](RunRecord& r, const json& v) {
      if (!v.is_number()) return false;
      r.*member = v.is_number_integer() ? v.get<long long>() : std::llround(v.get<double>());
      return true;
    };
  } else if constexpr (std::is_same_v<V, double>) {
    f.kind = "a number";
    f.write = [=](const RunRecord& r, json& j) { j[key] = r.*member; };
    f.read = [=](RunRecord& r, const json& v) {
      if (!v.is_number()) return false;
      r.*member = v.get<double>();
      return true;
    };
  } else if constexpr (std::is_same_v<V, bool>) {
    f.kind = "true or false";
    f.write = [=](const RunRecord& r, json& j) {
      if (presence != Presence::FlagWhenTrue || r.*member) j[key] = r.*member;
    };
    f.read = [=](RunRecord& r, const json& v) {
      if (!v.is_boolean()) return false;
      r.*member = v.get<bool>();
      return true;
    };
  } else if constexpr (std::is_same_v<V, std::optional<double>> ||
                       std::is_same_v<V, std::optional<bool>> ||
                       std::is_same_v<V, std::optional<std::string>>) {
    using T = typename V::value_type;
    const bool nullable = presence == Presence::Always;
    f.kind = std::is_same_v<T, double> ? (nullable ? "a number or null" : "a number")
             : std::is_same_v<T, bool> ? (nullable ? "true, false or null" : "true or false")
                                       : "a string";
    f.write = [=](const RunRecord& r, json& j) {
      if (r.*member)
        j[key] = *(r.*member);
      else if (nullable)
        j[key] = nullptr;
    };
    f.read = [=](RunRecord& r, const json& v) {
      if (v.is_null() && nullable) {
        (r.*member).reset();
        return true;
      }
      if constexpr (std::is_same_v<T, double>) {
        if (!v.is_number()) return false;
      } else if constexpr (std::is_same_v<T, bool>) {
        if (!v.is_boolean()) return false;
      } else {
        if (!v.is_string()) return false;
      }
      r.*member = v.get<T>();
      return true;
    };
  } else {
    static_assert(std::is_same_v<V, std::optional<json>>, "a member of a kind not described");
    f.kind = "a JSON object";
    f.write = [=](const RunRecord& r, json& j) {
      if (r.*member) j[key] = *(r.*member);
    };
    f.read = [=](RunRecord& r, const json& v) {
      if (!v.is_object()) return false;
      r.*member = v;
      return true;
    };
  }
  return f;
}

// The incumbents: a list of [seconds, objective] pairs.
Field incumbentsField() {
  Field f{"incumbents", false, "a list of [seconds, objective] pairs", {}, {}};
  f.write = [](const RunRecord& r, json& j) {
    if (!r.incumbents) return;
    json list = json::array();
    for (const auto& [when, obj] : *r.incumbents) list.push_back(json::array({when, obj}));
    j["incumbents"] = list;
  };
  f.read = [](RunRecord& r, const json& v) {
    if (!v.is_array()) return false;
    r.incumbents.emplace();
    for (const json& e : v) {
      if (!(e.is_array() && e.size() == 2 && e[0].is_number() && e[1].is_number())) return false;
      r.incumbents->emplace_back(e[0].get<double>(), e[1].get<double>());
    }
    return true;
  };
  return f;
}

// The primal gap at fixed times: an object from a time in seconds (a number, as text) to the
// gap. Out of range (1e-400, 1e400) is refused too: the summary sorts the times by value.
Field primalGapAtField() {
  Field f{"primal_gap_at", false, "an object from a time in seconds to a number", {}, {}};
  f.write = [](const RunRecord& r, json& j) {
    json gaps = json::object();
    for (const auto& [at, gap] : r.primalGapAt) gaps[at] = gap;
    j["primal_gap_at"] = gaps;
  };
  f.read = [](RunRecord& r, const json& v) {
    if (!v.is_object()) return false;
    for (const auto& [at, gap] : v.items()) {
      char* end = nullptr;
      errno = 0;
      const double t = std::strtod(at.c_str(), &end);
      if (at.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(t) || !gap.is_number())
        return false;
      r.primalGapAt[at] = gap.get<double>();
    }
    return true;
  };
  return f;
}

// Every member, once: docs/formats.md ("bench") names them.
const std::vector<Field>& fields() {
  using R = RunRecord;
  static const std::vector<Field> all = {
      bind("instance", &R::instance, true),
      bind("fingerprint", &R::fingerprint, true),
      bind("agents", &R::agents, false),
      bind("tasks", &R::tasks, false),
      bind("method", &R::method, true),
      bind("formulation", &R::formulation, true),
      bind("solver", &R::solver, true),
      bind("engine", &R::engine, false),
      bind("seed", &R::seed, true),
      bind("time_limit", &R::timeLimit, true),
      bind("method_seconds", &R::methodSeconds, false),
      bind("head_start_seconds", &R::headStartSeconds, false),
      bind("status", &R::status, true),
      bind("seconds", &R::seconds, true),
      bind("seconds_to_first", &R::secondsToFirst, true),
      bind("seconds_to_best", &R::secondsToBest, false),
      bind("seconds_to_proof", &R::secondsToProof, true),
      bind("objective", &R::objective, false),
      bind("bound", &R::bound, false),
      bind("gap", &R::gap, false),
      bind("nodes", &R::nodes, true),
      bind("best_known", &R::bestKnown, false, Presence::WhenSet),
      bind("best_known_proven", &R::bestKnownProven, false),
      bind("primal_integral", &R::primalIntegral, true),
      bind("start_accepted", &R::startAccepted, true),
      bind("commit", &R::commit, false),
      bind("host", &R::host, false),
      bind("cpu", &R::cpu, false),
      bind("head_start", &R::headStart, false, Presence::WhenSet),
      bind("plan", &R::plan, false, Presence::WhenSet),
      bind("result", &R::result, false, Presence::WhenSet),
      bind("escalation", &R::escalation, false, Presence::WhenSet),
      bind("start_rollouts", &R::startRollouts, false, Presence::WhenSet),
      bind("start_feasible", &R::startFeasible, false, Presence::WhenSet),
      bind("start_score", &R::startScore, false, Presence::WhenSet),
      bind("start_makespan", &R::startMakespan, false, Presence::WhenSet),
      bind("final_score", &R::finalScore, false, Presence::WhenSet),
      primalGapAtField(),
      incumbentsField(),
      bind("proof_contradicted", &R::proofContradicted, false, Presence::FlagWhenTrue),
      bind("beats_proven_reference", &R::beatsProvenReference, false, Presence::FlagWhenTrue),
  };
  return all;
}

}  // namespace

json toJson(const RunRecord& run) {
  json j = run.other.is_object() ? run.other : json::object();
  for (const Field& f : fields()) f.write(run, j);
  return j;
}

std::vector<std::pair<std::string, bool>> runRecordFields() {
  std::vector<std::pair<std::string, bool>> names;
  for (const Field& f : fields()) names.emplace_back(f.key, f.required);
  return names;
}

RunRecord runRecordFromJson(const json& line, const std::string& where) {
  if (!line.is_object()) throw InputError(where + ": a run must be a JSON object");
  RunRecord r;
  json other = line;
  for (const Field& f : fields()) {
    other.erase(f.key);
    const auto it = line.find(f.key);
    if (it == line.end()) {
      if (f.required) throw InputError(fmt::format("{}: field \"{}\" is missing", where, f.key));
      continue;
    }
    if (!f.read(r, *it)) {
      // The pairs and the time map say what they hold; the others name the value found.
      if (std::string(f.key) == "incumbents" || std::string(f.key) == "primal_gap_at")
        throw InputError(fmt::format("{}: field \"{}\" must be {}", where, f.key, f.kind));
      throw InputError(fmt::format("{}: field \"{}\" must be {}, not {}", where, f.key, f.kind,
                                   describeJson(*it)));
    }
  }
  r.other = std::move(other);
  return r;
}

}  // namespace headstart

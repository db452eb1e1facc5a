// The import of a user's own data: CSV folders and JSON documents describe the same instance,
// a user's travel-time matrix is used as given (the MILP's optimum agrees with a brute force
// over the raw matrix), the geometry import equals the instance format's, and bad tables are
// clear errors naming the file, the line and the column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include <fmt/format.h>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/io/import.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/schedule/validator.hpp"

using namespace headstart;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

fs::path scratchDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("headstart-import-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// 3 agents (types lift, haul) and 4 tasks; an asymmetric matrix over 3 starts and 4 places.
const std::vector<std::string> kLocations = {"s0", "s1", "s2", "p1", "p2", "p3", "p4"};
double seconds(int from, int to) {
  return from == to ? 0.0 : 3.0 + static_cast<double>((from * 7 + to * 13) % 17);
}

std::string matrixCsv() {
  std::string text = "from";
  for (const auto& l : kLocations) text += fmt::format(",{}", l);
  text += "\n";
  for (std::size_t a = 0; a < kLocations.size(); ++a) {
    text += kLocations[a];
    for (std::size_t b = 0; b < kLocations.size(); ++b)
      text += fmt::format(",{}", seconds(static_cast<int>(a), static_cast<int>(b)));
    text += "\n";
  }
  return text;
}

struct Job {
  const char* id;
  const char* place;
  double release, deadline, lift, haul;  // < 0: cannot
};
constexpr Job kJobs[] = {{"t1", "p1", 0, 60, 10, 20},
                         {"t2", "p2", 5, 80, 15, -1},
                         {"t3", "p3", 0, 70, 30, 12},
                         {"t4", "p4", 0, 90, 8, 8}};
const char* kAgentTypes[] = {"lift", "haul", "lift"};

fs::path matrixFolder() {
  const fs::path d = scratchDir("matrix");
  write(d / "agents.csv", "id,type,start\nA,lift,s0\nB,haul,s1\n\"C\",lift,s2\n");
  std::string tasks = "id,location,release,deadline,duration:lift,duration:haul\n";
  for (const Job& j : kJobs)
    tasks += fmt::format("{},{},{},{},{},{}\n", j.id, j.place, j.release, j.deadline,
                         j.lift < 0 ? "" : fmt::format("{}", j.lift),
                         j.haul < 0 ? "-" : fmt::format("{}", j.haul));
  write(d / "tasks.csv", tasks);
  write(d / "order.csv", "before,after,wait\nt1,t4,5\n");
  write(d / "travel.csv", matrixCsv());
  return d;
}

nlohmann::json matrixDocument() {
  nlohmann::json doc = {{"format", "headstart-import"}, {"version", 1}, {"name", "matrix"}};
  doc["agents"] = {{{"id", "A"}, {"type", "lift"}, {"start", "s0"}},
                   {{"id", "B"}, {"type", "haul"}, {"start", "s1"}},
                   {{"id", "C"}, {"type", "lift"}, {"start", "s2"}}};
  for (const Job& j : kJobs) {
    nlohmann::json durations = {
        {"lift", j.lift < 0 ? nlohmann::json(nullptr) : nlohmann::json(j.lift)},
        {"haul", j.haul < 0 ? nlohmann::json(nullptr) : nlohmann::json(j.haul)}};
    doc["tasks"].push_back({{"id", j.id},
                            {"location", j.place},
                            {"release", j.release},
                            {"deadline", j.deadline},
                            {"durations", durations}});
  }
  doc["order"] = {{{"before", "t1"}, {"after", "t4"}, {"wait", 5}}};
  nlohmann::json m = nlohmann::json::array();
  for (std::size_t a = 0; a < kLocations.size(); ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t b = 0; b < kLocations.size(); ++b)
      row.push_back(seconds(static_cast<int>(a), static_cast<int>(b)));
    m.push_back(row);
  }
  doc["travel"] = {{"locations", kLocations}, {"seconds", m}};
  return doc;
}

// The best makespan over every assignment and every per-agent order, timed straight from
// the raw matrix (not through the instance): earliest starts by fixpoint over travel,
// releases and the order constraint, deadlines on finishes.
double bruteForceMakespan() {
  const int A = 3, T = 4;
  auto duration = [](int i, int k) {
    const Job& j = kJobs[k];
    return std::string(kAgentTypes[i]) == "lift" ? j.lift : j.haul;
  };
  auto place = [](int k) { return 3 + k; };  // p1..p4 after the three starts
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> assign(T, 0);
  std::function<void(int)> go = [&](int k) {
    if (k < T) {
      for (int i = 0; i < A; ++i)
        if (duration(i, k) >= 0) {
          assign[k] = i;
          go(k + 1);
        }
      return;
    }
    std::vector<std::vector<int>> seq(A);
    for (int t = 0; t < T; ++t) seq[assign[t]].push_back(t);
    std::function<void(int)> order = [&](int i) {
      if (i < A) {
        std::sort(seq[i].begin(), seq[i].end());
        do order(i + 1);
        while (std::next_permutation(seq[i].begin(), seq[i].end()));
        return;
      }
      // Unknown (-1) until what a task waits for is known; a cycle stays unknown.
      std::vector<double> start(T, -1.0), finish(T, -1.0);
      bool stable = false;
      for (int round = 0; round <= T + 1 && !stable; ++round) {
        stable = true;
        for (int a = 0; a < A; ++a)
          for (std::size_t s = 0; s < seq[a].size(); ++s) {
            const int t = seq[a][s];
            double at = seconds(a, place(t));
            if (s > 0) {
              const int prev = seq[a][s - 1];
              if (finish[prev] < 0) continue;
              at = finish[prev] + seconds(place(prev), place(t));
            }
            at = std::max(at, kJobs[t].release);
            if (t == 3) {  // t1 before t4, wait 5
              if (finish[0] < 0) continue;
              at = std::max(at, finish[0] + 5.0);
            }
            if (at != start[t]) {
              start[t] = at;
              finish[t] = at + duration(a, t);
              stable = false;
            }
          }
      }
      if (std::any_of(finish.begin(), finish.end(), [](double f) { return f < 0; })) stable = false;
      if (!stable) return;
      double ms = 0.0;
      for (int t = 0; t < T; ++t) {
        if (finish[t] > kJobs[t].deadline + 1e-9) return;
        ms = std::max(ms, finish[t]);
      }
      best = std::min(best, ms);
    };
    order(0);
  };
  go(0);
  return best;
}

}  // namespace

TEST(Import, ACsvFolderAndTheEquivalentJsonAreTheSameInstance) {
  const Instance fromCsv = importInstance(matrixFolder().string(), {"matrix", {}});
  const Instance fromJson = importDocument(matrixDocument(), "doc.json");
  EXPECT_EQ(fromCsv.fingerprint(), fromJson.fingerprint());
  // Everything but the record of where it came from.
  nlohmann::json a = instanceToJson(fromCsv), b = instanceToJson(fromJson);
  EXPECT_EQ(a["provenance"]["imported_from"], "matrix");
  a.erase("provenance");
  b.erase("provenance");
  EXPECT_EQ(a.dump(), b.dump());
  // And it survives the instance file.
  const fs::path out = scratchDir("rt") / "i.json";
  writeInstance(out.string(), fromCsv);
  EXPECT_EQ(readInstance(out.string()).fingerprint(), fromCsv.fingerprint());
}

TEST(Import, AUsersTravelMatrixIsUsedAsGiven) {
  const Instance inst = importDocument(matrixDocument(), "doc.json");
  ASSERT_EQ(inst.numAgents(), 3);
  ASSERT_EQ(inst.numTasks(), 4);
  EXPECT_EQ(inst.travel().planner, "given");
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 4; ++k) {
      EXPECT_DOUBLE_EQ(inst.travelFromStart(i, k), seconds(i, 3 + k)) << i << " " << k;
      for (int j = 0; j < 4; ++j)
        if (j != k) {
          EXPECT_DOUBLE_EQ(inst.travelBetween(i, j, k), seconds(3 + j, 3 + k));
        }
    }
  EXPECT_FALSE(inst.canDo(1, 1));  // t2: haul cannot
  EXPECT_DOUBLE_EQ(inst.duration(2, 0), 10.0);
  // The MILP's optimum equals a brute force over the raw matrix.
  const double expected = bruteForceMakespan();
  ASSERT_LT(expected, 1e9) << "the hand-made case must be feasible";
  MethodContext ctx;
  ctx.timeLimitSeconds = 60;
  const MethodResult r = runMethod("milp", inst, ctx);
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.message;
  EXPECT_NEAR(r.makespan, expected, 1e-6);
  EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible);
}

TEST(Import, TheGeometryImportIsTheInstanceFormatsSite) {
  // examples/import/site holds examples/site-small.json's data as CSV files and site.json.
  const std::string root = HEADSTART_TEST_DATA "/../../examples";
  const Instance imported = importInstance(root + "/import/site", {"yard", {}});
  const Instance planned = planInstance(readInstance(root + "/site-small.json"), PlannerOptions{});
  EXPECT_EQ(imported.fingerprint(), planned.fingerprint());
  EXPECT_EQ(imported.travel().startDistanceMeters, planned.travel().startDistanceMeters);
}

TEST(Import, BadTablesNameTheFileTheLineAndTheColumn) {
  const fs::path d = matrixFolder();
  write(d / "order.csv", "before,after,wait\n");  // the tables below have one task
  auto expectError = [&](const std::string& file, const std::string& text,
                         const std::string& message) {
    const fs::path p = d / file;
    const std::string keep = fs::exists(p) ? headstart::readFile(p.string()) : "";
    write(p, text);
    EXPECT_THAT([&] { importInstance(d.string()); },
                ::testing::ThrowsMessage<InputError>(HasSubstr(message)))
        << file;
    if (keep.empty())
      fs::remove(p);
    else
      write(p, keep);
  };
  expectError("tasks.csv", "id,location,deadline,duration\nt1,p1,abc,3\n",
              "tasks.csv:2: column \"deadline\": \"abc\" is not a number");
  expectError("tasks.csv", "id,location,deadlin,duration\nt1,p1,3,3\n",
              "unknown column \"deadlin\"");
  expectError("tasks.csv", "id,location,deadline,duration:crane\nt1,p1,30,3\n",
              "no agent has type \"crane\"");
  expectError("tasks.csv", "id,location,deadline,duration\nt1,nowhere,30,3\n",
              "location \"nowhere\" is not one of the travel matrix's");
  expectError("tasks.csv", "id,location,deadline,duration\nt1,p1,30\n",
              "tasks.csv:2: 3 fields, the header has 4");
  expectError("order.csv", "before,after\nt1,t9\n", "order[0].after: no task \"t9\"");
  expectError("travel.csv", "from,s0,s1\ns0,0,1\ns1,1,0\n", "location \"s2\"");
  expectError("agents.csv", "id,type\nA,lift\n", "missing \"start\"");
  expectError("tasks.csv", "id,location,deadline,duration\n\"t1,p1,30,3\n", "not closed");
}

TEST(Import, ExcelsByteOrderMarkInvalidUtf8AndOutOfRangeTravelCells) {
  // Files as Excel's "CSV UTF-8" writes them (a byte-order mark, CRLF): the same instance.
  const Instance plain = importInstance(matrixFolder().string(), {"matrix", {}});
  const fs::path d = matrixFolder();
  for (const char* f : {"agents.csv", "tasks.csv", "order.csv", "travel.csv"}) {
    std::string text = headstart::readFile((d / f).string()), crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    write(d / f, "\xEF\xBB\xBF" + crlf);
  }
  EXPECT_EQ(importInstance(d.string(), {"matrix", {}}).fingerprint(), plain.fingerprint());
  // A file in Latin-1 ("é" as one byte): refused at its line, naming the byte.
  const fs::path l = matrixFolder();
  const std::string agents = headstart::readFile((l / "agents.csv").string());
  write(l / "agents.csv", agents + "D\xE9,lift,s0\n");
  EXPECT_THAT([&] { importInstance(l.string()); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::AllOf(HasSubstr("agents.csv:5: byte"), HasSubstr("is not UTF-8"))));
  write(l / "agents.csv", agents);
  // A travel time no site has (1e308 s) names its cell, not what it would break later.
  std::string travel = headstart::readFile((l / "travel.csv").string());
  const auto line2 = travel.find('\n') + 1;
  const auto comma = travel.find(',', line2);
  const auto next = travel.find(',', comma + 1);
  travel.replace(comma + 1, next - comma - 1, "1e308");
  write(l / "travel.csv", travel);
  EXPECT_THAT([&] { importInstance(l.string()); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr("travel.csv:2:"), HasSubstr("1e308 s"), HasSubstr("outside"))));
}

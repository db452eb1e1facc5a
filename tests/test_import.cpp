// The import of a user's own data: CSV folders and JSON documents describe the same instance,
// a user's travel-time matrix is used as given (the MILP's optimum agrees with a brute force
// over the raw matrix), the geometry import equals the instance format's, and bad tables are
// clear errors naming the file, the line and the column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/import.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/schedule/itinerary.hpp"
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

ImportOptions named(const std::string& name) {
  ImportOptions o;
  o.name = name;
  return o;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// 3 agents (types lift, haul) and 4 tasks; an asymmetric matrix over 3 starts and 4 places,
// metric (every leg 20 to 28 s, so no detour of two legs is shorter): used as given.
const std::vector<std::string> kLocations = {"s0", "s1", "s2", "p1", "p2", "p3", "p4"};
double seconds(int from, int to) {
  return from == to ? 0.0 : 20.0 + static_cast<double>((from * 7 + to * 13) % 9);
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
  const Instance fromCsv = importInstance(matrixFolder().string(), named("matrix"));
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
  const Instance imported = importInstance(root + "/import/site", named("yard"));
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
              "tasks.csv:1: column \"duration:crane\": no agent in");
  expectError("tasks.csv", "id,location,deadline,duration\nt1,nowhere,30,3\n",
              "tasks.csv:2: column \"location\": \"nowhere\" is not a location of");
  expectError("tasks.csv", "id,location,deadline,duration\nt1,p1,30\n",
              "tasks.csv:2: 3 fields, the header has 4");
  expectError("order.csv", "before,after\nt1,t9\n",
              "order.csv:2: column \"after\": \"t9\" is not a task of");
  expectError("travel.csv", "from,s0,s1\ns0,0,1\ns1,1,0\n",
              "agents.csv:4: column \"start\": \"s2\" is not a location of");
  expectError("agents.csv", "id,type\nA,lift\nB,haul\n", "missing \"start\"");
  expectError("tasks.csv", "id,location,deadline,duration\n\"t1,p1,30,3\n", "not closed");
}

TEST(Import, ExcelsByteOrderMarkInvalidUtf8AndOutOfRangeTravelCells) {
  // Files as Excel's "CSV UTF-8" writes them (a byte-order mark, CRLF): the same instance.
  const Instance plain = importInstance(matrixFolder().string(), named("matrix"));
  const fs::path d = matrixFolder();
  for (const char* f : {"agents.csv", "tasks.csv", "order.csv", "travel.csv"}) {
    std::string text = headstart::readFile((d / f).string()), crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    write(d / f, "\xEF\xBB\xBF" + crlf);
  }
  EXPECT_EQ(importInstance(d.string(), named("matrix")).fingerprint(), plain.fingerprint());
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

// Tables as spreadsheets save them, written here byte for byte: the same instance as the plain
// CSV files.
TEST(Import, SpreadsheetDialectsGiveTheSameInstance) {
  const Instance plain = importInstance(matrixFolder().string(), named("matrix"));
  // Rewrites every table of a fresh folder: each field separated by `sep`, lines ended by
  // `eol`, a byte-order mark first when `bom`, a separator after the last field when
  // `trailing`; `cell` may rewrite a field (the file, the line, the column).
  const auto dialect =
      [](const std::string& sep, const std::string& eol, bool bom, bool trailing,
         const std::function<std::string(const std::string&, int, int, const std::string&)>& cell) {
        const fs::path d = matrixFolder();
        for (const char* f : {"agents.csv", "tasks.csv", "order.csv", "travel.csv"}) {
          std::istringstream in(headstart::readFile((d / f).string()));
          std::string line, out = bom ? "\xEF\xBB\xBF" : "";
          for (int row = 0; std::getline(in, line); ++row) {
            std::vector<std::string> fields;
            for (std::size_t from = 0, comma = 0; comma != std::string::npos; from = comma + 1) {
              comma = line.find(',', from);
              fields.push_back(
                  line.substr(from, comma == std::string::npos ? comma : comma - from));
            }
            for (std::size_t k = 0; k < fields.size(); ++k)
              out += (k ? sep : "") +
                     (cell ? cell(f, row, static_cast<int>(k), fields[k]) : fields[k]);
            out += (trailing ? sep : "") + eol;
          }
          write(d / f, out);
        }
        return d;
      };
  const auto same = [&](const fs::path& d, const ImportOptions& o = named("matrix")) {
    const Instance i = importInstance(d.string(), o);
    EXPECT_EQ(i.fingerprint(), plain.fingerprint()) << d;
    return i;
  };
  // LibreOffice in a German locale: semicolons, decimal commas ("10,0"), LF.
  same(dialect(
      ";", "\n", false, false, [](const std::string& f, int row, int col, const std::string& v) {
        return std::string(f) == "tasks.csv" && row > 0 && col == 4 && !v.empty() ? v + ",0" : v;
      }));
  // Excel "CSV UTF-8" in a European locale: byte-order mark, semicolons, CRLF, and a
  // separator after the last column on every line.
  same(dialect(";", "\r\n", true, true, nullptr));
  // Tab-separated text (a spreadsheet's "Text (tab delimited)").
  same(dialect("\t", "\r\n", false, false, nullptr));
  // Excel with commas and a trailing comma on every row.
  same(dialect(",", "\r\n", true, true, nullptr));
  // Old Mac line ends (CR alone).
  same(dialect(";", "\r", false, false, nullptr));
  // Excel's "sep=;" first line (issue 40: it was read as a header of one column), and a row
  // of separators only (a spreadsheet's empty row) among the rows.
  {
    const fs::path d = dialect(";", "\n", false, false, nullptr);
    for (const char* f : {"agents.csv", "tasks.csv", "order.csv", "travel.csv"}) {
      std::string text = headstart::readFile((d / f).string());
      text.insert(text.find('\n') + 1, ";;;;\n");
      write(d / f, "sep=;\n" + text);
    }
    same(d);
  }
  // Clock times: releases and deadlines as HH:MM:SS from 08:00, the origin found.
  const fs::path clock = dialect(
      ",", "\n", false, false, [](const std::string& f, int row, int col, const std::string& v) {
        if (std::string(f) != "tasks.csv" || row == 0 || (col != 2 && col != 3)) return v;
        const int t = std::stoi(v);
        return fmt::format("08:{:02}:{:02}", t / 60, t % 60);
      });
  const Instance fromClock = same(clock);
  ASSERT_TRUE(importedTime(fromClock.data().provenance).has_value());
  EXPECT_DOUBLE_EQ(importedTime(fromClock.data().provenance)->originSeconds, 8 * 3600.0);
  // The instance with its clock is written and read back (the provenance as JSON).
  const fs::path written = clock.parent_path() / "clock-instance.json";
  writeInstance(written.string(), fromClock);
  const Instance reread = readInstance(written.string());
  EXPECT_EQ(reread.fingerprint(), fromClock.fingerprint());
  ASSERT_TRUE(importedTime(reread.data().provenance).has_value());
  EXPECT_DOUBLE_EQ(importedTime(reread.data().provenance)->originSeconds, 8 * 3600.0);
  EXPECT_EQ(importedTime(reread.data().provenance)->unit, TimeUnit::Seconds);
  // The itinerary tells its moments by the same clock: the CSV's clock columns are the
  // origin plus the seconds columns, and the table shows them.
  MethodContext ctx;
  const MethodResult edf = runMethod("edf", fromClock, ctx);
  ASSERT_TRUE(edf.schedule.has_value());
  const auto stops = itinerary(fromClock, *edf.schedule);
  const MomentText clockOf = importedClockText(fromClock.data().provenance);
  ASSERT_TRUE(static_cast<bool>(clockOf));
  const std::string csv = itineraryCsv(stops, clockOf);
  EXPECT_THAT(csv, HasSubstr("deadline,late,feasible,problem,arrival_clock,start_clock,"
                             "finish_clock,deadline_clock\n"));
  for (const auto& st : stops) {
    EXPECT_THAT(csv, HasSubstr(fmt::format(",{},{},{},{}\n", clockText(8 * 3600.0 + st.arrival),
                                           clockText(8 * 3600.0 + st.start),
                                           clockText(8 * 3600.0 + st.finish),
                                           clockText(8 * 3600.0 + st.deadline))));
    EXPECT_THAT(itineraryTable(stops, clockOf), HasSubstr(clockText(8 * 3600.0 + st.start)));
  }
  EXPECT_FALSE(static_cast<bool>(importedClockText(plain.data().provenance)));
  // An explicit origin before it shifts every window by the difference.
  ImportOptions early = named("matrix");
  early.timeOrigin = "07:59";
  const Instance shifted = importInstance(clock.string(), early);
  for (int k = 0; k < shifted.numTasks(); ++k) {
    EXPECT_DOUBLE_EQ(shifted.task(k).releaseSeconds, plain.task(k).releaseSeconds + 60);
    EXPECT_DOUBLE_EQ(shifted.task(k).deadlineSeconds, plain.task(k).deadlineSeconds + 60);
  }
  // An origin after a release is refused at its cell.
  early.timeOrigin = "08:00:01";
  EXPECT_THAT(
      [&] { importInstance(clock.string(), early); },
      ::testing::ThrowsMessage<InputError>(::testing::AllOf(
          HasSubstr("tasks.csv:2: column \"release\""), HasSubstr("before the time origin"))));
  early.timeOrigin = "8h";
  EXPECT_THAT([&] { importInstance(clock.string(), early); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--time-origin: \"8h\"")));
  // Minutes: plain numbers scale by 60, clock-time lengths read as such.
  const fs::path d = matrixFolder();
  write(d / "tasks.csv",
        "id,location,release,deadline,duration\nt1,p1,0,30,2\nt2,p2,1.5,30,0:02:30\nt3,p3,0,30,1\n"
        "t4,p4,0,30,1\n");
  ImportOptions minutes = named("matrix");
  minutes.timeUnit = TimeUnit::Minutes;
  const Instance m = importInstance(d.string(), minutes);
  EXPECT_DOUBLE_EQ(m.duration(0, 0), 120.0);
  EXPECT_DOUBLE_EQ(m.duration(0, 1), 150.0);
  EXPECT_DOUBLE_EQ(m.task(1).releaseSeconds, 90.0);
  EXPECT_DOUBLE_EQ(m.task(0).deadlineSeconds, 1800.0);
  EXPECT_DOUBLE_EQ(m.travelFromStart(0, 0), 60.0 * seconds(0, 3));  // the matrix too
  ASSERT_TRUE(importedTime(m.data().provenance).has_value());
  EXPECT_EQ(importedTime(m.data().provenance)->unit, TimeUnit::Minutes);
  write(d / "tasks.csv", "id,location,deadline,duration\nt1,p1,8:61,2\n");
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("\"8:61\" is not a clock time")));
}

// Ids that differ in case or by a typo get a suggestion, at the file and line; a matrix under
// another name is named.
TEST(Import, MisspeltIdsAndFilesGetSuggestions) {
  const fs::path d = matrixFolder();
  write(d / "order.csv", "before,after\nT1,t4\n");
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::AllOf(HasSubstr("order.csv:2: column \"before\": \"T1\""),
                                   HasSubstr("did you mean t1? ids are case-sensitive"))));
  write(d / "order.csv", "before,after\nt1,t4\n");
  const std::string tasks = headstart::readFile((d / "tasks.csv").string());
  std::string misspelt = tasks;
  misspelt.replace(misspelt.find("t2,p2,"), 6, "t2,p22,");
  write(d / "tasks.csv", misspelt);
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr("tasks.csv:3: column \"location\": \"p22\" is not a location of"),
                  HasSubstr("did you mean p2?"))));
  write(d / "tasks.csv", tasks);
  write(d / "agents.csv", "id,type,start\nA,Lift,s0\nB,haul,s1\nC,Lift,s2\n");
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("did you mean Lift?")));
  write(d / "agents.csv", "id,type,start\nA,lift,s0\nB,haul,s1\nC,lift,s2\n");
  fs::rename(d / "travel.csv", d / "matrix.csv");
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr("matrix.csv: not read"), HasSubstr("rename it travel.csv"))));
  fs::rename(d / "matrix.csv", d / "travel.csv");
  fs::rename(d / "tasks.csv", d / "Tasks.csv");
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("did you mean Tasks.csv?")));
}

// A matrix that breaks the triangle inequality (here the way in to the last task is 100 s
// direct and 2 + 2 s through the middle place): import closes it under shortest paths and
// says so in the instance's provenance; then no method calls the instance infeasible where a
// schedule exists. Differential: every method's verdict against cEDF's schedule and the
// validator (before the closure, auto, lns and milp said "infeasible (bound propagation)"
// while cEDF's schedule validated).
TEST(Import, ANonMetricMatrixIsClosedAndNeverMadeInfeasible) {
  nlohmann::json doc = {{"format", "headstart-import"}, {"version", 1}, {"name", "detour"}};
  doc["agents"] = {{{"id", "A"}, {"start", "home"}}};
  doc["tasks"] = {
      {{"id", "t1"}, {"location", "mid"}, {"release", 0}, {"deadline", 100}, {"duration", 1}},
      {{"id", "t2"}, {"location", "far"}, {"release", 0}, {"deadline", 20}, {"duration", 1}}};
  doc["travel"] = {{"locations", {"home", "mid", "far"}},
                   {"seconds", {{0, 2, 100}, {2, 0, 2}, {100, 2, 0}}}};
  const Instance inst = importDocument(doc, "detour.json");
  EXPECT_NE(inst.data().provenance.travel.find("not metric as given"), std::string::npos)
      << inst.data().provenance.travel;
  EXPECT_NE(inst.data().provenance.travel.find("home -> far: 100 s"), std::string::npos)
      << inst.data().provenance.travel;
  EXPECT_DOUBLE_EQ(inst.travelFromStart(0, 1), 4.0);
  EXPECT_EQ(boundPropagationInfeasibility(inst), "");
  const bool cedfFeasible =
      validateSchedule(inst, ConstraintAwareEdfPolicy().schedule(inst)).feasible;
  EXPECT_TRUE(cedfFeasible);
  for (const std::string method : {"auto", "lns", "milp"}) {
    MethodContext ctx;
    ctx.timeLimitSeconds = 3;  // LNS runs all of it (its bound is not reached here)
    const MethodResult r = runMethod(method, inst, ctx);
    if (r.status == SolveStatus::Infeasible) {
      EXPECT_FALSE(cedfFeasible) << method << " called it infeasible: " << r.message;
    }
    ASSERT_TRUE(r.schedule) << method << ": " << r.message;
    EXPECT_TRUE(validateSchedule(inst, *r.schedule).feasible) << method;
  }
  // A metric matrix is kept as given, and its provenance says nothing more.
  const Instance metric = importDocument(matrixDocument(), "doc.json");
  EXPECT_EQ(metric.data().provenance.travel, "given matrix (seconds)");
}

// A window over midnight (issue 40): a deadline clock time earlier than its release's is the
// next day's. 23:00 to 01:30 is 2.5 h long, from the origin (the earliest clock time, 22:50);
// a window within one day is read as before.
TEST(Import, ANightWindowRunsOverMidnight) {
  const fs::path d = matrixFolder();
  write(d / "tasks.csv",
        "id,location,release,deadline,duration\nt1,p1,23:00,01:30,0:01:00\n"
        "t2,p2,22:50,23:59,0:01:00\nt3,p3,22:50,02:00,0:01:00\nt4,p4,22:55,23:40,0:01:00\n");
  const Instance inst = importInstance(d.string(), named("night"));
  EXPECT_DOUBLE_EQ(inst.task(0).releaseSeconds, 600.0);
  EXPECT_DOUBLE_EQ(inst.task(0).deadlineSeconds, 600.0 + 2.5 * 3600.0);
  EXPECT_DOUBLE_EQ(inst.task(1).releaseSeconds, 0.0);
  EXPECT_DOUBLE_EQ(inst.task(1).deadlineSeconds, 69.0 * 60.0);
  EXPECT_DOUBLE_EQ(inst.task(2).deadlineSeconds, (3.0 * 60.0 + 10.0) * 60.0);
  EXPECT_DOUBLE_EQ(inst.task(3).deadlineSeconds, 50.0 * 60.0);
}

// Nothing in a folder is dropped in silence (issue 44): a file import does not read is named
// (a table under another name with the one its columns say), kept in the provenance; a
// missing agents.csv lists what the folder has; an error found after the tables were read
// names the file and the line of the row.
TEST(Import, EveryFileInAFolderIsReadOrNamed) {
  const fs::path d = matrixFolder();
  fs::rename(d / "order.csv", d / "precedence.csv");
  write(d / "notes.txt", "the crane is slow on Mondays\n");
  const Instance inst = importInstance(d.string());
  EXPECT_TRUE(inst.order().empty());
  const auto& other = inst.data().provenance.other;
  ASSERT_TRUE(other.count("not_read"));
  EXPECT_THAT(other.at("not_read"), HasSubstr("precedence.csv (its columns are order.csv's"));
  EXPECT_THAT(other.at("not_read"), HasSubstr("notes.txt"));
  fs::rename(d / "precedence.csv", d / "order.csv");
  EXPECT_EQ(importInstance(d.string()).order().size(), 1u);
  fs::rename(d / "agents.csv", d / "robots.csv");
  EXPECT_THAT(
      [&] { importInstance(d.string()); },
      ::testing::ThrowsMessage<InputError>(::testing::AllOf(
          HasSubstr("agents.csv: missing"), HasSubstr("the folder has"), HasSubstr("robots.csv"))));
  fs::rename(d / "robots.csv", d / "agents.csv");
  std::string tasks = headstart::readFile((d / "tasks.csv").string());
  write(d / "tasks.csv", tasks + "t2,p2,0,80,15,-\n");  // line 6: t2 again
  EXPECT_THAT([&] { importInstance(d.string()); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr("tasks.csv:6"), HasSubstr("duplicate task id \"t2\""))));
}

// A JSON import document's misspelt field is refused with the nearest known one, never
// dropped (a "deadine" would otherwise leave the task without its deadline).
TEST(Import, AMisspeltFieldOfAJsonDocumentIsRefused) {
  nlohmann::json doc = matrixDocument();
  doc["tasks"][1]["deadine"] = 50;
  EXPECT_THAT([&] { importDocument(doc, "doc.json"); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::AllOf(HasSubstr("tasks[1]"), HasSubstr("unknown field \"deadine\""),
                                   HasSubstr("did you mean deadline?"))));
  doc = matrixDocument();
  doc["agent"] = doc["agents"];
  EXPECT_THAT([&] { importDocument(doc, "doc.json"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("unknown field \"agent\"")));
}

// A `skills` column on agents and tasks gives the same instance as the duration:TYPE columns
// that say the same (an agent without a task's skill cannot do it), and a task needing two
// skills goes only to the agent with both.
TEST(Import, ASkillsColumnIsTheSameAsDurationsByType) {
  const fs::path byType = scratchDir("by-type"), bySkill = scratchDir("by-skill");
  write(byType / "agents.csv", "id,type,start\nA,lift,s0\nB,haul,s1\nC,lift,s2\n");
  write(byType / "tasks.csv",
        "id,location,release,deadline,duration:lift,duration:haul\n"
        "t1,p1,0,60,12,12\nt2,p2,5,80,15,\nt3,p3,0,70,,9\nt4,p4,0,90,8,8\n");
  write(bySkill / "agents.csv",
        "id,type,start,skills\nA,lift,s0,lift\nB,haul,s1,haul\n"
        "C,lift,s2,lift; weld\n");
  write(bySkill / "tasks.csv",
        "id,location,release,deadline,duration,skills\n"
        "t1,p1,0,60,12,\nt2,p2,5,80,15,lift\nt3,p3,0,70,9,haul\nt4,p4,0,90,8,\n");
  for (const auto& d : {byType, bySkill}) write(d / "travel.csv", matrixCsv());
  const Instance a = importInstance(byType.string(), named("same"));
  const Instance b = importInstance(bySkill.string(), named("same"));
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
  for (int i = 0; i < a.numAgents(); ++i)
    for (int k = 0; k < a.numTasks(); ++k) EXPECT_EQ(a.canDo(i, k), b.canDo(i, k)) << i << k;
  write(bySkill / "tasks.csv",
        "id,location,release,deadline,duration,skills\nt1,p1,0,60,12,lift|weld\n");
  const Instance weld = importInstance(bySkill.string());
  EXPECT_FALSE(weld.canDo(0, 0));
  EXPECT_FALSE(weld.canDo(1, 0));
  EXPECT_TRUE(weld.canDo(2, 0));
  write(bySkill / "tasks.csv",
        "id,location,release,deadline,duration,skills\nt1,p1,0,60,12,wled\n");
  EXPECT_THAT([&] { importInstance(bySkill.string()); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr("tasks.csv:2"), HasSubstr("no agent has skill \"wled\""),
                  HasSubstr("did you mean weld?"))));
}

// A folder read in minutes is spoken of in minutes (issue 44): the validator's reasons and
// the bound propagation's infeasibility explanation.
TEST(Import, MessagesSpeakTheUnitTheFolderWasReadIn) {
  const fs::path d = matrixFolder();
  ImportOptions minutes;
  minutes.timeUnit = TimeUnit::Minutes;
  const Instance inst = importInstance(d.string(), minutes);
  EXPECT_EQ(userLength(inst.data().provenance, 90.0), "1.50 min");
  // A schedule with t1 an hour late.
  Schedule late = *runMethod("cedf", inst, {}).schedule;
  late.tasks[0].start += 3600 + inst.task(0).deadlineSeconds - late.tasks[0].finish;
  late.tasks[0].finish = late.tasks[0].start + inst.duration(late.tasks[0].agent, 0);
  const ValidationReport v = validateSchedule(inst, late);
  ASSERT_FALSE(v.tasks[0].feasible);
  EXPECT_THAT(v.tasks[0].reasons.front(), HasSubstr(" min after its deadline "))
      << v.tasks[0].reasons.front();
  // t2 due before it can be done: the explanation in minutes.
  std::string tasks = headstart::readFile((d / "tasks.csv").string());
  tasks.replace(tasks.find("t2,p2,5,80,"), 11, "t2,p2,5,6,");
  write(d / "tasks.csv", tasks);
  ImportOptions loose = minutes;
  loose.bestEffort = true;
  const Instance tight = importInstance(d.string(), loose);
  EXPECT_THAT(boundPropagationInfeasibility(tight), HasSubstr(" min (release"))
      << boundPropagationInfeasibility(tight);
}

// Tables far beyond the size limits are refused with their size before they fill memory
// (issue 40: 20,000 tasks with a matrix ran out of memory under a 4 GB address space, and a
// 50 MB header cell was echoed whole). Each import runs in a child process with a 4 GB
// address-space limit (not under AddressSanitizer, whose shadow memory needs far more), and
// must end with bad input, its message cut to a readable length.
namespace {
int importInChild(const fs::path& folder, std::string* message) {
  int pipeFds[2];
  if (::pipe(pipeFds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipeFds[0]);
#if !defined(__SANITIZE_ADDRESS__)
    const rlimit limit{4ull << 30, 4ull << 30};
    ::setrlimit(RLIMIT_AS, &limit);
#endif
    int code = 0;
    std::string what;
    try {
      importInstance(folder.string());
    } catch (const InputError& e) {
      code = 2, what = e.what();
    } catch (const std::exception& e) {
      code = 1, what = e.what();
    }
    if (!what.empty() && ::write(pipeFds[1], what.data(), what.size()) < 0) code = 3;
    ::_exit(code);
  }
  ::close(pipeFds[1]);
  char buf[4096];
  for (ssize_t n; (n = ::read(pipeFds[0], buf, sizeof buf)) > 0;)
    message->append(buf, static_cast<std::size_t>(n));
  ::close(pipeFds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
}  // namespace

TEST(Import, TablesBeyondTheSizeLimitsAreRefusedBeforeTheyFillMemory) {
  // 20,000 tasks, each at a place of its own, with a 20,000-row matrix beside them.
  const fs::path many = matrixFolder();
  {
    std::ofstream t(many / "tasks.csv");
    t << "id,location,release,deadline,duration:lift,duration:haul\n";
    std::ofstream m(many / "travel.csv");
    m << "from,s0,s1,s2\n";
    for (int k = 0; k < 20000; ++k) {
      t << "t" << k << ",q" << k << ",0,1000,10,10\n";
      m << "q" << k << ",5,5,5\n";
    }
  }
  std::string said;
  EXPECT_EQ(importInChild(many, &said), 2) << said;
  EXPECT_THAT(said, HasSubstr("tasks.csv"));
  EXPECT_THAT(said, HasSubstr(fmt::format("over the limit of {} tasks", kMaxTasks)));

  // A matrix of 20,000 rows beside a small fleet: refused at its row past the limit.
  const fs::path rows = matrixFolder();
  {
    std::ofstream m(rows / "travel.csv", std::ios::app);
    for (int k = 0; k < 20000; ++k) m << "extra" << k << ",5,5,5,5,5,5,5\n";
  }
  said.clear();
  EXPECT_EQ(importInChild(rows, &said), 2) << said;
  EXPECT_THAT(said, HasSubstr("travel.csv:"));
  EXPECT_THAT(said, HasSubstr("locations"));

  // A matrix 20,000 columns wide: refused at its header.
  const fs::path wide = matrixFolder();
  {
    std::ofstream m(wide / "travel.csv");
    m << "from";
    for (int k = 0; k < 20000; ++k) m << ",w" << k;
    m << "\n";
  }
  said.clear();
  EXPECT_EQ(importInChild(wide, &said), 2) << said;
  EXPECT_THAT(said, HasSubstr("travel.csv:1: 20001 columns"));

  // A header cell of 50 MB (an unknown column, every row with a cell for it): named, not
  // echoed whole.
  const fs::path huge = matrixFolder();
  {
    const std::string tasks = headstart::readFile((huge / "tasks.csv").string());
    std::ofstream t(huge / "tasks.csv");
    t << "id,location,release,deadline,duration:lift,duration:haul," << std::string(50u << 20, 'x')
      << "\n";
    std::istringstream rowsIn(tasks.substr(tasks.find('\n') + 1));
    for (std::string line; std::getline(rowsIn, line);) t << line << ",\n";
  }
  said.clear();
  EXPECT_EQ(importInChild(huge, &said), 2) << said.substr(0, 300);
  EXPECT_THAT(said, HasSubstr("tasks.csv"));
  EXPECT_LT(said.size(), kMaxMessageChars + 100);
  EXPECT_THAT(said, HasSubstr("left out"));
}

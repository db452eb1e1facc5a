// The bench harness: resumable without losing or repeating runs, and its summary arithmetic.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "fixtures.hpp"
#include "headstart/bench/bench.hpp"
#include "headstart/bench/run_record.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/milp/solver.hpp"

using namespace headstart;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("headstart-bench-" + std::to_string(::getpid()) + "-" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name() + "-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> tinyInstances(const fs::path& dir, int count, int agents = 3,
                                       int tasks = 6) {
  std::vector<std::string> paths;
  for (int s = 0; s < count; ++s) {
    const std::string p = (dir / ("site-" + std::to_string(s) + ".json")).string();
    writeInstance(p, generateInstance(headstart::test::paramsOfSize(agents, tasks), 500 + s));
    paths.push_back(p);
  }
  return paths;
}

BenchOptions options(const std::vector<std::string>& instances, const fs::path& out) {
  BenchOptions o;
  o.instancePaths = instances;
  for (const char* m : {"baseline", "cedf", "edf:assignment", "oracle"})
    o.methods.push_back(*parseBenchMethod(m));
  o.formulations = {Formulation::Paper, Formulation::Strong};
  o.runs = 2;
  o.timeLimitSeconds = 60;  // tiny instances prove in well under a second; no timing asserted
  o.oracleTimeLimitSeconds = 60;
  o.outDir = out.string();
  return o;
}

std::set<std::string> keys(const fs::path& out) {
  std::set<std::string> k;
  for (const auto& r : readRuns((out / "runs.jsonl").string()))
    k.insert(r["instance"].get<std::string>() + "|" + r["method"].get<std::string>() + "|" +
             r["formulation"].get<std::string>() + "|" + std::to_string(r["seed"].get<int>()));
  return k;
}

}  // namespace

TEST(Bench, ParsesMethods) {
  EXPECT_EQ(parseBenchMethod("cedf:assignment")->label(), "cedf:assignment");
  EXPECT_EQ(parseBenchMethod("oracle")->mode, WarmStartMode::Full);
  EXPECT_FALSE(parseBenchMethod("nonsense"));
  EXPECT_FALSE(parseBenchMethod("edf:sideways"));
  EXPECT_FALSE(parseBenchMethod("baseline:assignment"));
  const auto lns = parseBenchMethod("bcrl+lns");
  ASSERT_TRUE(lns);
  EXPECT_EQ(lns->name, "bcrl");
  EXPECT_EQ(lns->stage, "lns");
  EXPECT_EQ(lns->label(), "bcrl+lns");
  EXPECT_EQ(parseBenchMethod("cedf+repair:assignment")->label(), "cedf+repair:assignment");
  // The best of N rollouts of a start that rolls out, whatever the folder's setting.
  const auto rolled = parseBenchMethod("cedf@1024+lns+pas");
  ASSERT_TRUE(rolled);
  EXPECT_EQ(rolled->name, "cedf");
  EXPECT_EQ(rolled->rollouts, 1024);
  EXPECT_EQ(rolled->stage, "lns");
  EXPECT_TRUE(rolled->trustRegion);
  EXPECT_EQ(rolled->label(), "cedf@1024+lns+pas");
  EXPECT_EQ(parseBenchMethod("bcrl@16")->label(), "bcrl@16");
  EXPECT_EQ(parseBenchMethod("bc@1+repair:assignment")->label(), "bc@1+repair:assignment");
  EXPECT_EQ(lns->rollouts, 0);
  for (const char* bad : {"edf@4+lns", "oracle@2", "baseline@3", "cedf@0+lns", "cedf@+lns",
                          "cedf@10001", "cedf@016", "cedf@4x+lns", "cedf@-4", "bcrl@99999999999"})
    EXPECT_FALSE(parseBenchMethod(bad)) << bad;
  EXPECT_FALSE(parseBenchMethod("baseline+lns"));
  EXPECT_FALSE(parseBenchMethod("edf+polish"));
  EXPECT_FALSE(parseBenchMethod("nonsense+lns"));
  const auto pas = parseBenchMethod("cedf+lns+pas");
  ASSERT_TRUE(pas);
  EXPECT_EQ(pas->name, "cedf");
  EXPECT_EQ(pas->stage, "lns");
  EXPECT_TRUE(pas->trustRegion);
  EXPECT_EQ(pas->label(), "cedf+lns+pas");
  EXPECT_FALSE(parseBenchMethod("cedf+pas"));  // predict-and-search comes after a head start
  EXPECT_FALSE(lns->trustRegion);
  EXPECT_FALSE(lns->proofBounds);
  EXPECT_EQ(lns->branching, "");
  const auto all = parseBenchMethod("bcrl+lns+pas+bounds+lprio");
  ASSERT_TRUE(all);
  EXPECT_EQ(all->name, "bcrl");
  EXPECT_EQ(all->stage, "lns");
  EXPECT_TRUE(all->trustRegion);
  EXPECT_TRUE(all->proofBounds);
  EXPECT_EQ(all->branching, "lprio");
  EXPECT_EQ(all->label(), "bcrl+lns+pas+bounds+lprio");
  const auto prio = parseBenchMethod("cedf+repair+bounds+prio");
  ASSERT_TRUE(prio);
  EXPECT_EQ(prio->stage, "repair");
  EXPECT_TRUE(prio->proofBounds);
  EXPECT_FALSE(prio->trustRegion);
  EXPECT_EQ(prio->branching, "prio");
  EXPECT_EQ(prio->label(), "cedf+repair+bounds+prio");
  EXPECT_FALSE(prio->localBranching);
  const auto local = parseBenchMethod("bcrl+lns+bounds+local+lprio");
  ASSERT_TRUE(local);
  EXPECT_TRUE(local->localBranching);
  EXPECT_EQ(local->label(), "bcrl+lns+bounds+local+lprio");
  EXPECT_FALSE(parseBenchMethod("cedf+bounds"));  // the proof's bounds need a head start
  EXPECT_FALSE(parseBenchMethod("cedf+prio"));    // and so do its branching hints
  // Suffixes in any order name the same method (the label's order is canonical), each once.
  for (const char* other : {"bcrl+lns+local+bounds+lprio", "bcrl+lns+lprio+local+bounds",
                            "bcrl+lns+local+lprio+bounds"}) {
    const auto same = parseBenchMethod(other);
    ASSERT_TRUE(same) << other;
    EXPECT_EQ(same->label(), "bcrl+lns+bounds+local+lprio") << other;
  }
  const auto reordered = parseBenchMethod("cedf+lns+prio+pas");
  ASSERT_TRUE(reordered);
  EXPECT_EQ(reordered->label(), "cedf+lns+pas+prio");
  const auto autoMethod = parseBenchMethod("auto");
  ASSERT_TRUE(autoMethod);
  EXPECT_EQ(autoMethod->label(), "auto");
  for (const char* bad : {"auto+lns", "auto@4", "auto:assignment", "auto+bounds"})
    EXPECT_FALSE(parseBenchMethod(bad)) << bad;
  EXPECT_FALSE(parseBenchMethod("cedf+lns+bounds+bounds"));
  EXPECT_FALSE(parseBenchMethod("cedf+lns+prio+lprio"));
}

TEST(Bench, EverySuffixOrderParsesToTheSameMethod) {
  // The stage, the proof's switches and the escalation in all 5,040 orders name one method,
  // one label.
  std::vector<std::string> tokens = {"lns", "pas", "bounds", "local", "lprio", "highs", "to-cbc"};
  std::sort(tokens.begin(), tokens.end());
  int orders = 0;
  do {
    std::string text = "bcrl@16";
    for (const std::string& t : tokens) text += "+" + t;
    const auto m = parseBenchMethod(text + ":assignment");
    ASSERT_TRUE(m) << text;
    EXPECT_EQ(m->label(), "bcrl@16+lns+pas+bounds+local+lprio+highs+to-cbc:assignment") << text;
    EXPECT_EQ(m->stage, "lns");
    EXPECT_EQ(m->solver, "highs");
    EXPECT_EQ(m->escalateTo, "cbc");
    ++orders;
  } while (std::next_permutation(tokens.begin(), tokens.end()));
  EXPECT_EQ(orders, 5040);
  for (const char* bad : {"cedf+lns+repair", "cedf+lns+nope", "cedf+", "+lns", "cedf+lns+cbc+glpk",
                          "cedf+pas", "baseline+lns"})
    EXPECT_FALSE(parseBenchMethod(bad)) << bad;
}

TEST(Bench, PrimalIntegralOfAKnownTrajectory) {
  // No incumbent for 2 s (gap 1), then 10% off for 3 s, then optimal: 2 + 0.3 = 2.3.
  EXPECT_NEAR(primalIntegral({{2.0, 110.0}, {5.0, 100.0}}, 100.0, 10.0), 2.0 + 3.0 * 10.0 / 110.0,
              1e-12);
  EXPECT_NEAR(primalIntegral({}, 100.0, 7.0), 7.0, 1e-12);
}

TEST(Bench, TornRunsFileResumesToTheSameRuns) {
  const fs::path dir = scratch("torn");
  const auto instances = tinyInstances(dir, 2);
  const fs::path full = dir / "full", resumed = dir / "resumed";
  EXPECT_EQ(runBench(options(instances, full)), 2 * 2 * 4 * 2);
  // Simulate a kill: keep five complete lines and half of the sixth.
  std::ifstream in(full / "runs.jsonl");
  std::string text, line;
  for (int n = 0; n < 5 && std::getline(in, line); ++n) text += line + "\n";
  std::getline(in, line);
  text += line.substr(0, line.size() / 2);
  fs::create_directories(resumed);
  fs::copy(full / "oracle", resumed / "oracle");
  writeFileAtomic((resumed / "runs.jsonl").string(), text);
  const auto before = readRuns((resumed / "runs.jsonl").string());
  ASSERT_EQ(before.size(), 5u);
  EXPECT_EQ(runBench(options(instances, resumed)), 32 - 5);
  EXPECT_EQ(keys(resumed), keys(full));
  EXPECT_EQ(readRuns((resumed / "runs.jsonl").string()).size(), 32u);
  // Finished work is kept as it was.
  const auto after = readRuns((resumed / "runs.jsonl").string());
  for (std::size_t n = 0; n < 5; ++n) EXPECT_EQ(after[n], before[n]);
  // A complete bench run again does nothing.
  EXPECT_EQ(runBench(options(instances, resumed)), 0);
}

TEST(Bench, KilledCommandRestartedEndsWithTheSameRuns) {
  const fs::path dir = scratch("kill");
  // Fewer and smaller instances under the sanitizer (its program start-ups and solves are
  // slow); the kill comes after the first run either way.
  const int count = test::seeds(3, 2);
  const auto instances = tinyInstances(dir, count, test::seeds(5, 4), test::seeds(10, 8));
  fs::create_directories(dir / "in");
  for (const auto& p : instances) fs::rename(p, dir / "in" / fs::path(p).filename());
  const std::string args =
      " bench --instances " + (dir / "in").string() +
      " --methods baseline,cedf,oracle --formulations paper --runs 2 --time-limit 20 --out ";
  ASSERT_EQ(std::system((std::string(HEADSTART_CLI) + args + (dir / "straight").string() +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);

  const pid_t child = fork();
  if (child == 0) {
    const std::string out = (dir / "killed").string();
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + HEADSTART_CLI + args + out + " > /dev/null 2>&1").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it as soon as it has written its first run (or when it is done, whichever is first).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  bool exited = false;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(child, &status, WNOHANG) == child) {
      exited = true;
      break;
    }
    if (readRuns((dir / "killed" / "runs.jsonl").string()).size() >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!exited) {
    kill(child, SIGKILL);
    waitpid(child, &status, 0);
  }
  const std::size_t partial = readRuns((dir / "killed" / "runs.jsonl").string()).size();
  ASSERT_EQ(std::system((std::string(HEADSTART_CLI) + args + (dir / "killed").string() +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);
  EXPECT_EQ(keys(dir / "killed"), keys(dir / "straight"));
  EXPECT_EQ(keys(dir / "straight").size(), static_cast<std::size_t>(count) * 3 * 2);
  // The kill must have come before the end, or nothing was resumed.
  ASSERT_FALSE(exited) << "the bench ended before it could be killed";
  EXPECT_GE(partial, 1u);
  EXPECT_LT(partial, keys(dir / "straight").size());
}

TEST(Bench, SummaryComparesWithBaselineAndOracle) {
  const fs::path dir = scratch("summary");
  const auto instances = tinyInstances(dir, 2);
  runBench(options(instances, dir / "out"));
  const auto runs = readRuns((dir / "out" / "runs.jsonl").string());
  const auto summary = summarizeRuns(runs);
  ASSERT_EQ(summary["rows"].size(), 2u * 4);
  for (const auto& row : summary["rows"]) {
    EXPECT_EQ(row["runs"], 4);
    int optimal = 0;
    for (const auto& r : runs)
      optimal += r["method"] == row["method"] && r["formulation"] == row["formulation"] &&
                 r["status"] == "optimal";
    EXPECT_DOUBLE_EQ(row["proven_share"].get<double>(), optimal / 4.0);
    // The ratio to the cold solver, recomputed here from the runs: per instance and seed,
    // censored time (proof, or the limit) over the baseline's, then the median.
    auto censored = [](const nlohmann::json& r) {
      return r["seconds_to_proof"].is_number() ? r["seconds_to_proof"].get<double>()
                                               : r["time_limit"].get<double>();
    };
    std::vector<double> ratios;
    for (const auto& r : runs) {
      if (r["method"] != row["method"] || r["formulation"] != row["formulation"]) continue;
      for (const auto& b : runs)
        if (b["method"] == "baseline" && b["formulation"] == r["formulation"] &&
            b["fingerprint"] == r["fingerprint"] && b["seed"] == r["seed"])
          ratios.push_back(censored(r) / censored(b));
    }
    ASSERT_EQ(ratios.size(), 4u);
    std::sort(ratios.begin(), ratios.end());
    EXPECT_NEAR(row["ratio_to_baseline_median"].get<double>(), 0.5 * (ratios[1] + ratios[2]), 1e-12)
        << row["method"];
    // The result columns, recounted here from each run's result contract.
    int feasible = 0, bounds = 0, scheduled = 0, early = 0;
    for (const auto& r : runs) {
      if (r["method"] != row["method"] || r["formulation"] != row["formulation"]) continue;
      ASSERT_TRUE(r.contains("result")) << r.dump();
      feasible += r["result"]["feasible"].get<bool>();
      const auto first = r.value("seconds_to_first", nlohmann::json());
      scheduled += first.is_number();
      early += first.is_number() && first.get<double>() <= 10.0;
    }
    EXPECT_DOUBLE_EQ(row["feasible_share"].get<double>(), feasible / 4.0) << row["method"];
    EXPECT_DOUBLE_EQ(row["scheduled_share"].get<double>(), scheduled / 4.0) << row["method"];
    EXPECT_DOUBLE_EQ(row["scheduled_within_10s_share"].get<double>(), early / 4.0) << row["method"];
    for (const auto& [kind, count] : row["bound_kinds"].items()) bounds += count.get<int>();
    EXPECT_EQ(bounds, 4) << row.dump();
    if (row["proven_share"].get<double>() == 1.0) {
      EXPECT_LT(row["median_gap_to_own_bound"].get<double>(), 1e-4) << row.dump();
    }
  }
  EXPECT_THAT(summaryMarkdown(summary), ::testing::HasSubstr("| strong | oracle |"));
  EXPECT_THAT(summaryMarkdown(summary), ::testing::HasSubstr("| 100% |"));
  EXPECT_THAT(summaryMarkdown(summary), ::testing::HasSubstr("Schedules found"));
  // A result of another shape (runs.jsonl is anybody's text): not an object, bad input naming
  // the run; an object with fields of other types, summarised, never thrown on.
  auto odd = runs;
  odd.front()["result"] = 5;
  EXPECT_THROW(summarizeRuns(odd), InputError);
  for (const nlohmann::json& bad :
       {nlohmann::json({{"feasible", "yes"}, {"gap", "0.1"}}),
        nlohmann::json({{"bound_kind", 3}, {"bound_engine", nullptr}})}) {
    odd.front()["result"] = bad;
    EXPECT_NO_THROW(summaryMarkdown(summarizeRuns(odd))) << bad.dump();
  }
}

// A run's line is its typed record written by the one field table: read back and written
// again it is the same JSON (members the table does not know kept too), every member the
// writer wrote is one the table names, and docs/formats.md names every one of them.
TEST(Bench, ARunLineIsItsRecordAndTheFormatPageNamesEveryField) {
  const fs::path dir = scratch("record");
  BenchOptions o = options(tinyInstances(dir, 1), dir / "out");
  o.methods = {*parseBenchMethod("baseline"), *parseBenchMethod("cedf@4+lns"),
               *parseBenchMethod("auto")};
  o.formulations = {Formulation::Strong};
  o.runs = 1;
  o.timeLimitSeconds = 20;
  runBench(o);
  const auto runs = readRuns((dir / "out" / "runs.jsonl").string());
  ASSERT_EQ(runs.size(), 3u);
  std::map<std::string, bool> names;
  for (const auto& [name, required] : runRecordFields()) names[name] = required;
  const std::string formats = readFile(std::string(HEADSTART_TEST_DATA) + "/../../docs/formats.md");
  for (const auto& [name, required] : names)
    EXPECT_NE(formats.find("`" + name + "`"), std::string::npos) << name << " is not documented";
  for (nlohmann::json line : runs) {
    EXPECT_EQ(toJson(runRecordFromJson(line, "line")), line);
    for (const auto& [key, value] : line.items()) EXPECT_TRUE(names.count(key)) << key;
    for (const auto& [name, required] : names) {
      if (required) {
        EXPECT_TRUE(line.contains(name)) << name;
      }
    }
    line["a_later_versions_member"] = {{"x", 1}};
    EXPECT_EQ(toJson(runRecordFromJson(line, "line")), line);
  }
  // The typed record holds what the line says.
  const RunRecord lns = runRecordFromJson(runs[1], "line");
  EXPECT_EQ(lns.method, "cedf@4+lns");
  ASSERT_TRUE(lns.headStart.has_value());
  EXPECT_TRUE(lns.headStart->contains("repair_feasible"));
  ASSERT_TRUE(lns.incumbents.has_value());
  EXPECT_EQ(lns.incumbents->size(), runs[1]["incumbents"].size());
  EXPECT_EQ(runRecordFromJson(runs[2], "line").plan.value_or(""), runs[2]["plan"]);
  // Each run carries the schedule file's result contract (issue 44), consistent in itself.
  for (const auto& line : runs) {
    ASSERT_TRUE(line.contains("result")) << line.dump();
    const auto& c = line.at("result");
    EXPECT_TRUE(c.at("feasible").get<bool>()) << c.dump();
    EXPECT_TRUE(c.at("late_tasks").empty()) << c.dump();
    const double obj = c.at("objective").get<double>(), bound = c.at("bound").get<double>();
    EXPECT_LE(bound, obj * (1 + 1e-9) + 1e-6) << c.dump();
    EXPECT_NEAR(c.at("gap").get<double>(), (obj - bound) / obj, 1e-9) << c.dump();
    EXPECT_TRUE(c.at("bound_kind") == "engine" || c.at("bound_kind") == "makespan-lower-bound")
        << c.dump();
    if (line.at("status") == "optimal" && !line.at("objective").is_null()) {
      EXPECT_NEAR(obj, line.at("objective").get<double>(), 1e-6 * obj) << c.dump();
    }
  }
}

// `mpirun -n 2 headstart bench` shards the runs over the ranks and merges them into the same
// runs.jsonl one process writes: the same runs, in the same order.
TEST(Bench, TwoMpiRanksGiveTheSameRunsAsOneProcess) {
  if (!parallelAvailable() || std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "built without MPI or no mpirun";
  const fs::path dir = scratch("mpi");
  const int count = test::seeds(3, 2);
  const auto instances = tinyInstances(dir, count, 3, 6);
  fs::create_directories(dir / "in");
  for (const auto& p : instances) fs::rename(p, dir / "in" / fs::path(p).filename());
  const std::string args =
      " bench --instances " + (dir / "in").string() +
      " --methods baseline,cedf,oracle --formulations paper,strong --runs 2 --time-limit 20 --out ";
  ASSERT_EQ(
      std::system((std::string(HEADSTART_CLI) + args + (dir / "one").string() + " > /dev/null 2>&1")
                      .c_str()),
      0);
  // Under the sanitizer build, OpenMPI's dlopen'ed plugins leak at exit in "unknown modules"
  // that no suppression can name: leak checking is off for the MPI processes only.
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 "
      "ASAN_OPTIONS=detect_leaks=0 mpirun -n 2 ";
  ASSERT_EQ(std::system((mpirun + HEADSTART_CLI + args + (dir / "two").string() + " > " +
                         (dir / "mpi.log").string() + " 2>&1")
                            .c_str()),
            0)
      << readFile((dir / "mpi.log").string());
  const auto one = readRuns((dir / "one" / "runs.jsonl").string());
  const auto two = readRuns((dir / "two" / "runs.jsonl").string());
  ASSERT_EQ(one.size(), static_cast<std::size_t>(count) * 3 * 2 * 2);
  ASSERT_EQ(two.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i)
    for (const char* field : {"instance", "method", "formulation", "seed", "status"})
      EXPECT_EQ(one[i][field], two[i][field]) << "line " << i << " field " << field;
  EXPECT_EQ(keys(dir / "one"), keys(dir / "two"));
  for (const auto& e : fs::directory_iterator(dir / "two"))
    EXPECT_EQ(e.path().filename().string().rfind("runs.rank", 0), std::string::npos)
        << "shard left behind";
  EXPECT_TRUE(fs::exists(dir / "two" / "report.html"));
}

// Worker processes (--jobs) shard the runs like MPI ranks and merge them the same way; learned
// methods run in the workers too.
TEST(Bench, WorkerProcessesGiveTheSameRunsAsOneProcess) {
  const fs::path dir = scratch("jobs");
  auto o = options(tinyInstances(dir, 3), dir / "one");
  o.methods.push_back(*parseBenchMethod("bcrl"));
  o.formulations = {Formulation::Strong};
  runBench(o);
  auto two = o;
  two.outDir = (dir / "two").string();
  two.jobs = 2;
  EXPECT_EQ(runBench(two), 3 * 5 * 2);
  const auto a = readRuns((dir / "one" / "runs.jsonl").string());
  const auto b = readRuns((dir / "two" / "runs.jsonl").string());
  ASSERT_EQ(a.size(), 3u * 5 * 2);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (const char* field : {"instance", "method", "formulation", "seed", "status", "start_score"})
      EXPECT_EQ(a[i].value(field, nlohmann::json()), b[i].value(field, nlohmann::json()))
          << "line " << i << " field " << field;
  for (const auto& e : fs::directory_iterator(dir / "two"))
    EXPECT_EQ(e.path().filename().string().rfind("runs.rank", 0), std::string::npos)
        << "shard left behind";
  EXPECT_EQ(runBench(two), 0) << "a finished bench has nothing left to run";
}

// "@N" gives one start the best of N rollouts whatever the folder's policy_rollouts, so one
// folder compares starts given different numbers of tries; each run records what it used.
TEST(Bench, PerMethodRolloutsShareAFolder) {
  const fs::path dir = scratch("rollouts");
  BenchOptions o = options(tinyInstances(dir, 2), dir / "out");
  o.methods.clear();
  for (const char* m : {"cedf+lns", "cedf@8+lns", "cedf@1+lns"})
    o.methods.push_back(*parseBenchMethod(m));
  o.formulations = {Formulation::Strong};
  o.runs = 1;
  o.rollouts.count = 4;
  o.lns.headStartSeconds = 0.2;
  ASSERT_EQ(runBench(o), 2 * 3);  // the runs made
  std::map<std::string, int> seen;
  for (const auto& r : readRuns((dir / "out" / "runs.jsonl").string())) {
    const std::string m = r.at("method").get<std::string>();
    ++seen[m];
    const int expected = m == "cedf+lns" ? 4 : m == "cedf@8+lns" ? 8 : 1;
    if (expected == 1) {
      EXPECT_FALSE(r.contains("start_rollouts")) << r.dump();
    } else {
      ASSERT_TRUE(r.contains("start_rollouts")) << r.dump();
      EXPECT_EQ(r.at("start_rollouts").at("rollouts").get<int>(), expected) << m;
      EXPECT_EQ(r.at("start_rollouts").at("policy").get<std::string>(), "cedf");
    }
  }
  EXPECT_EQ(seen,
            (std::map<std::string, int>{{"cedf+lns", 2}, {"cedf@8+lns", 2}, {"cedf@1+lns", 2}}));
}

// A folder resumes only with the settings its runs were made with, and one bench at a time
// writes it.
TEST(Bench, ResumeWithOtherSettingsIsRefusedAndTheFolderIsLocked) {
  const fs::path dir = scratch("settings");
  const std::string out = (dir / "out").string();
  const std::string base = std::string(HEADSTART_CLI) +
                           " bench --generate 1 --agents 3 --tasks 5 --seed 3 --methods edf "
                           "--runs 1 --oracle-time-limit 5 --out " +
                           out;
  ASSERT_EQ(std::system((base + " --time-limit 5 > /dev/null 2>&1").c_str()), 0);
  const int other =
      std::system((base + " --time-limit 7 > " + (dir / "log").string() + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(other), 2);
  EXPECT_THAT(readFile((dir / "log").string()), ::testing::HasSubstr("time_limit = 5"));
  // Same settings: resumes (nothing to do) and exits 0.
  EXPECT_EQ(std::system((base + " --time-limit 5 > /dev/null 2>&1").c_str()), 0);
  // LNS guidance is a setting of the folder too: a guided ablation needs a folder of its own.
  const int guided = std::system(
      (base + " --time-limit 5 --lns-guidance bcrl > " + (dir / "log3").string() + " 2>&1")
          .c_str());
  EXPECT_EQ(WEXITSTATUS(guided), 2);
  EXPECT_THAT(readFile((dir / "log3").string()), ::testing::HasSubstr("lns_guidance"));
  // So is how the predictions are made; the folder's default is the one older folders had.
  const int softmax = std::system(
      (base + " --time-limit 5 --prediction softmax > " + (dir / "log4").string() + " 2>&1")
          .c_str());
  EXPECT_EQ(WEXITSTATUS(softmax), 2);
  EXPECT_THAT(readFile((dir / "log4").string()),
              ::testing::HasSubstr("prediction = \"rollouts\", not \"softmax\""));
  EXPECT_EQ(std::system((base + " --time-limit 5 --prediction rollouts > /dev/null 2>&1").c_str()),
            0);
  // A held lock refuses a second bench.
  const int fd = ::open((fs::path(out) / ".lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const int locked =
      std::system((base + " --time-limit 5 > " + (dir / "log2").string() + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(locked), 2);
  EXPECT_THAT(readFile((dir / "log2").string()), ::testing::HasSubstr("another bench"));
  ::close(fd);
}

// A head-start method's time counts whole: its run records the head start, a feasible
// start, and times to proof no earlier than the head start itself.
TEST(Bench, HeadStartMethodsCountTheirWholeTime) {
  const fs::path dir = scratch("headstart");
  const std::string out = (dir / "out").string();
  ASSERT_EQ(std::system((std::string(HEADSTART_CLI) +
                         " bench --generate 2 --agents 4 --tasks 8 --seed 11 --methods "
                         "baseline,edf,edf+repair,cedf+lns --runs 1 --time-limit 20 "
                         "--oracle-time-limit 20 --head-start-time 0.2 --out " +
                         out + " > /dev/null 2>&1")
                            .c_str()),
            0);
  int checked = 0;
  for (const auto& r : readRuns((fs::path(out) / "runs.jsonl").string())) {
    // Every claimed proof is consistent: an objective, a time to proof, none contradicted
    // (a pipeline proven by the makespan lower bound runs no MILP, and must say so whole).
    EXPECT_FALSE(r.value("proof_contradicted", false)) << r.dump();
    if (r["status"] == "optimal") {
      EXPECT_TRUE(r["objective"].is_number()) << r.dump();
      EXPECT_TRUE(r["seconds_to_proof"].is_number()) << r.dump();
      EXPECT_NEAR(r["objective"].get<double>(), r["best_known"].get<double>(),
                  1e-6 * r["best_known"].get<double>())
          << r.dump();
    }
    if (r["method"] != "edf+repair" && r["method"] != "cedf+lns") continue;
    ++checked;
    ASSERT_TRUE(r.contains("head_start")) << r.dump();
    EXPECT_TRUE(r["head_start"]["repair_feasible"].get<bool>());
    EXPECT_TRUE(r["start_feasible"].get<bool>());
    const double head = r["head_start_seconds"].get<double>();
    EXPECT_GT(head, 0.0);
    if (r["seconds_to_proof"].is_number()) {
      EXPECT_GE(r["seconds_to_proof"].get<double>(), head);
    }
    EXPECT_GE(r["seconds"].get<double>(), head);
  }
  EXPECT_EQ(checked, 4);
}

// An instance without any schedule (here proven infeasible) is recorded and skipped; the
// other instances are run, a resume does not solve it again, and the summary names it.
TEST(Bench, AnInfeasibleInstanceIsRecordedAndTheBenchGoesOn) {
  const fs::path dir = scratch("infeasible");
  auto paths = tinyInstances(dir, 2);
  InstanceData d = test::smallSite();
  d.name = "impossible";
  d.obstacles.clear();
  d.agents.resize(1);
  d.tasks.resize(2);
  d.tasks[0] = {"t0", {2, 3}, 0, 12, {10}};
  d.tasks[1] = {"t1", {2, 4}, 0, 12, {10}};
  const std::string bad = (dir / "impossible.json").string();
  writeInstance(bad, test::plannedSmall(d));
  paths.insert(paths.begin() + 1, bad);
  auto o = options(paths, dir / "out");
  o.formulations = {Formulation::Strong};
  EXPECT_EQ(runBench(o), 2 * 4 * 2) << "the two feasible instances are run whole";
  const fs::path none = dir / "out" / "oracle" / "impossible.none.json";
  ASSERT_TRUE(fs::exists(none));
  EXPECT_EQ(parseJson(readFile(none.string()), none.string()).at("status"), "infeasible");
  for (const auto& k : keys(dir / "out")) EXPECT_EQ(k.find("impossible"), std::string::npos) << k;
  EXPECT_EQ(runBench(o), 0) << "a resume has nothing left to run";
  writeBenchReport(o.outDir, paths, o.methods, {});
  const auto summary = parseJson(readFile((dir / "out" / "summary.json").string()), "summary");
  ASSERT_TRUE(summary.contains("skipped"));
  ASSERT_EQ(summary["skipped"].size(), 1u);
  EXPECT_EQ(summary["skipped"][0]["instance"], "impossible");
  EXPECT_THAT(readFile((dir / "out" / "summary.md").string()),
              ::testing::HasSubstr("impossible (infeasible)"));
}

namespace {

// Starts `headstart bench ... --jobs 2` on a few instances slow enough to be stopped midway,
// and returns its pid once its workers have written a first run.
pid_t startBenchWithWorkers(const fs::path& dir) {
  // Many short runs: the bench takes long, each solve (the latency of a stop) very little,
  // in the release build and under the sanitizers alike.
  const auto instances = tinyInstances(dir, 4, 5, 10);
  fs::create_directories(dir / "in");
  for (const auto& p : instances) fs::rename(p, dir / "in" / fs::path(p).filename());
  const std::string cmd = std::string("exec ") + HEADSTART_CLI + " bench --instances " +
                          (dir / "in").string() +
                          " --methods baseline,edf,cedf --formulations paper --runs 60 "
                          "--time-limit 30 --oracle-time-limit 30 --jobs 2 --out " +
                          (dir / "out").string() + " > " + (dir / "log").string() + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    std::size_t lines = 0;
    if (fs::is_directory(dir / "out"))
      for (const auto& e : fs::directory_iterator(dir / "out"))
        if (e.path().extension() == ".jsonl") lines += readRuns(e.path().string()).size();
    if (lines >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pid;
}

std::vector<pid_t> childrenOf(pid_t pid) {
  std::vector<pid_t> out;
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}

// Alive and not a zombie (an orphan's zombie waits for a reaper this test does not control).
bool running(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] != 'Z';
}

}  // namespace

// SIGTERM reaches the workers: the bench stops soon, exits 143 (128 + SIGTERM), and leaves no
// process behind.
TEST(Bench, TerminatedParentStopsItsWorkers) {
  const fs::path dir = scratch("term");
  const pid_t pid = startBenchWithWorkers(dir);
  const auto workers = childrenOf(pid);
  ASSERT_EQ(workers.size(), 2u) << "the bench ended before it could be stopped";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status)) << readFile((dir / "log").string());
  EXPECT_EQ(WEXITSTATUS(status), 143) << readFile((dir / "log").string());
  // The whole bench takes minutes; stopping it must not wait for the runs left.
  EXPECT_LT(seconds, 20.0);
  for (const pid_t w : workers) EXPECT_FALSE(running(w)) << "worker " << w << " outlived";
}

// A parent killed outright takes its workers along, and they write nothing more.
TEST(Bench, KilledParentTakesItsWorkersAlong) {
  const fs::path dir = scratch("sigkill");
  const pid_t pid = startBenchWithWorkers(dir);
  const auto workers = childrenOf(pid);
  ASSERT_EQ(workers.size(), 2u) << "the bench ended before it could be killed";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  waitpid(pid, nullptr, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto anyRunning = [&] {
    return std::any_of(workers.begin(), workers.end(), [](pid_t w) { return running(w); });
  };
  while (anyRunning() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(anyRunning()) << "a worker outlived its killed parent";
}

TEST(Bench, AutoRunsBesideTheBaselineInOneFolder) {
  // auto, solve's default, as a bench method: its own start and plan, recorded per run, and
  // the same proven optimum as the cold MILP.
  const fs::path dir = scratch("auto");
  BenchOptions o = options(tinyInstances(dir, 2), dir / "out");
  o.methods = {*parseBenchMethod("baseline"), *parseBenchMethod("auto")};
  o.formulations = {Formulation::Strong};
  o.runs = 1;
  o.lns.headStartSeconds = 0.2;
  ASSERT_EQ(runBench(o), 2 * 2);
  std::map<std::string, double> baseline, autoRun;
  for (const auto& r : readRuns((dir / "out" / "runs.jsonl").string())) {
    const std::string m = r.at("method").get<std::string>();
    EXPECT_EQ(r.at("status").get<std::string>(), "optimal") << r.dump();
    (m == "auto" ? autoRun : baseline)[r.at("instance").get<std::string>()] =
        r.at("objective").get<double>();
    if (m == "auto") {
      // From CP-SAT's start where CP-SAT is installed (docs/search.md, "auto").
      EXPECT_EQ(r.value("plan", ""), cpsatUnavailable().empty() ? "milp" : "lns+milp") << r.dump();
    }
  }
  ASSERT_EQ(autoRun.size(), 2u);
  for (const auto& [inst, obj] : autoRun) EXPECT_NEAR(obj, baseline.at(inst), 1e-5 * obj) << inst;
}

// Every preset's methods parse, and the quick one runs the learned starts beside the
// heuristics, cold and the oracle, as `make demo`'s does (issue 44: it ran none).
TEST(Bench, EveryPresetsMethodsParseAndQuickRunsTheLearnedStarts) {
  for (const std::string& name : benchPresetNames()) {
    const auto preset = benchPreset(name);
    ASSERT_TRUE(preset) << name;
    std::set<std::string> labels;
    std::string list = preset->methods;
    for (std::size_t at = 0; !list.empty();) {
      const std::size_t comma = list.find(',', at);
      const std::string token = list.substr(at, comma == std::string::npos ? comma : comma - at);
      const auto method = parseBenchMethod(token);
      ASSERT_TRUE(method) << name << ": " << token;
      labels.insert(method->label());
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    if (name == "quick") {
      for (const char* m : {"baseline", "edf", "cedf", "bc", "bcrl", "oracle"}) {
        EXPECT_TRUE(labels.count(m)) << "quick lacks " << m;
      }
    }
    // A preset's family is one the generator knows.
    if (!preset->family.empty()) {
      GeneratorParams p;
      EXPECT_NO_THROW(applySiteFamily(p, preset->family)) << name;
    }
  }
  EXPECT_EQ(benchPreset("feasibility")->family, "tight");
}

// The parallel LNS (worker processes, one incumbent): its deterministic mode repeats for a
// seed and a number of workers, every mode keeps the search's contract (feasible, never worse
// than its start, a strictly falling trajectory), and a worker killed mid-run costs only its
// neighbourhood.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/core/workers.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"

using namespace headstart;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("headstart-plns-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs the program with `args` (output to `log`); its exit status.
int cli(const std::string& prefix, const std::string& args, const fs::path& log) {
  const int rc =
      std::system((prefix + HEADSTART_CLI + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

Schedule repairedStart(const Instance& inst) {
  const RepairResult rep = repairSchedule(inst, makeHeuristicPolicy("cedf")->schedule(inst));
  if (!rep.schedule) throw std::runtime_error("no repaired start: " + rep.message);
  return *rep.schedule;
}

// The method contract of any LNS result from `start`.
void expectContract(const Instance& inst, const Schedule& start, const LnsResult& r) {
  EXPECT_TRUE(validateSchedule(inst, r.schedule).feasible);
  EXPECT_LE(r.makespan, makespan(start) + 1e-9);
  EXPECT_DOUBLE_EQ(r.makespan, makespan(r.schedule));
  EXPECT_DOUBLE_EQ(r.startMakespan, makespan(start));
  for (std::size_t n = 1; n < r.trajectory.size(); ++n) {
    EXPECT_LT(r.trajectory[n].objective, r.trajectory[n - 1].objective);
    EXPECT_GE(r.trajectory[n].seconds, r.trajectory[n - 1].seconds);
  }
  if (!r.trajectory.empty()) {
    EXPECT_DOUBLE_EQ(r.trajectory.back().objective, r.makespan);
  }
  EXPECT_EQ(r.improvements, static_cast<int>(r.trajectory.size()));
}

}  // namespace

TEST(ParallelLns, DeterministicRoundsRepeatForASeedAndWorkers) {
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(3, 1)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(6, 14), seed);
    const Schedule start = repairedStart(inst);
    LnsOptions o;
    o.seed = seed;
    o.workers = 2;
    o.deterministic = true;
    o.maxIterations = 12;
    o.timeLimitSeconds = 1e6;  // the node caps and the iteration count decide
    o.sub.timeLimitSeconds = 1e6;
    o.sub.nodeLimit = 200;
    const LnsResult a = improveByLns(inst, start, o);
    const LnsResult b = improveByLns(inst, start, o);
    EXPECT_EQ(a.schedule, b.schedule) << seed;
    EXPECT_EQ(a.iterations, 12);
    EXPECT_EQ(a.workers, 2);
    EXPECT_TRUE(a.deterministic);
    expectContract(inst, start, a);
    ASSERT_EQ(a.workerStats.size(), 2u);
    // Rounds of two: each worker answered half of the sub-MILPs.
    EXPECT_EQ(a.workerStats[0].jobs, 6);
    EXPECT_EQ(a.workerStats[1].jobs, 6);
    EXPECT_EQ(a.trajectory.size(), b.trajectory.size());
    int tries = 0;
    for (const auto& h : a.neighbourhoods) tries += h.tries;
    EXPECT_EQ(tries, 12);
  }
  // Above 40 tasks the workers run insertion steps too: still the same schedule.
  const Instance inst = generateInstance(test::paramsOfSize(8, 45), 5);
  const Schedule start = repairedStart(inst);
  LnsOptions o;
  o.workers = 2;
  o.deterministic = true;
  o.maxIterations = 4;
  o.timeLimitSeconds = 1e6;
  o.sub.timeLimitSeconds = 1e6;
  o.sub.nodeLimit = 100;
  const LnsResult a = improveByLns(inst, start, o);
  const LnsResult b = improveByLns(inst, start, o);
  EXPECT_EQ(a.schedule, b.schedule);
  EXPECT_EQ(a.insertionSteps, 4 * 50);
  expectContract(inst, start, a);
  // A sub-solve's own wall-clock cap does not apply in rounds (a slower or loaded machine
  // must give the same schedule): with 1 ms, far below what any of these sub-MILPs takes,
  // they still end on their node caps, solved, and the schedule is the one above.
  o.sub.timeLimitSeconds = 1e-3;
  const LnsResult c = improveByLns(inst, start, o);
  EXPECT_EQ(c.schedule, a.schedule);
  int solved = 0, solvedBefore = 0;
  for (const auto& h : c.neighbourhoods) solved += h.solvedOptimal;
  for (const auto& h : a.neighbourhoods) solvedBefore += h.solvedOptimal;
  EXPECT_EQ(solved, solvedBefore);
  EXPECT_GT(solved, 0);
}

TEST(ParallelLns, AsynchronousWorkersKeepTheContract) {
  const std::uint64_t instances[] = {5, 7, 9};
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds(3, 1)); ++seed) {
    const Instance inst = generateInstance(test::paramsOfSize(8, 45), instances[seed - 1]);
    const Schedule start = repairedStart(inst);
    LnsOptions o;
    o.seed = seed;
    o.workers = 2;
    // Short sub-MILPs, so that on a loaded machine too each worker answers several.
    o.timeLimitSeconds = test::kUnderSanitizer ? 10.0 : 3.0;
    o.sub.timeLimitSeconds = 0.4;
    std::set<long> pids;
    o.onWorkerStart = [&](int, long pid) { pids.insert(pid); };
    const LnsResult r = improveByLns(inst, start, o);
    expectContract(inst, start, r);
    EXPECT_EQ(r.stopReason, StopReason::TimeLimit);
    EXPECT_EQ(pids.size(), 2u);  // two processes, neither started anew
    ASSERT_EQ(r.workerStats.size(), 2u);
    long long jobs = 0;
    for (const auto& w : r.workerStats) {
      EXPECT_GT(w.jobs, 0) << "worker " << w.worker << " got no neighbourhood";
      EXPECT_EQ(w.lost, 0);
      EXPECT_EQ(w.restarts, 0);
      EXPECT_GT(w.busySeconds, 0.0);
      jobs += w.jobs;
    }
    // Every neighbourhood handed out was answered, but those the time limit cut off.
    EXPECT_EQ(jobs + r.workerStats[0].cut + r.workerStats[1].cut, r.iterations);
    // The time limit holds: the last answers get a grace of 0.06 s at this limit.
    EXPECT_LT(r.seconds, o.timeLimitSeconds + 0.5);
    for (const long pid : pids)
      EXPECT_NE(::kill(static_cast<pid_t>(pid), 0), 0) << "worker " << pid << " lives on";
  }
}

TEST(ParallelLns, AKilledWorkerCostsOnlyItsNeighbourhood) {
  const Instance inst = generateInstance(test::paramsOfSize(8, 45), 7);
  const Schedule start = repairedStart(inst);
  LnsOptions o;
  o.workers = 2;
  o.timeLimitSeconds = test::kUnderSanitizer ? 8.0 : 3.0;
  o.sub.timeLimitSeconds = 0.4;
  std::vector<long> started;
  o.onWorkerStart = [&](int worker, long pid) {
    if (worker == 0) started.push_back(pid);
  };
  bool killed = false;
  o.progressSeconds = 0.1;
  o.onProgress = [&](double seconds, long long, double) {
    if (!killed && seconds > 0.5 && !started.empty()) {
      ::kill(static_cast<pid_t>(started.front()), SIGKILL);
      killed = true;
    }
  };
  const LnsResult r = improveByLns(inst, start, o);
  ASSERT_TRUE(killed);
  expectContract(inst, start, r);
  ASSERT_EQ(r.workerStats.size(), 2u);
  EXPECT_EQ(started.size(), 2u);  // worker 0 was started anew
  EXPECT_EQ(r.workerStats[0].restarts, 1);
  EXPECT_LE(r.workerStats[0].lost, 1);
  EXPECT_EQ(r.workerStats[1].lost, 0);
  // The rest of the search went on: both workers answered, the survivor throughout.
  EXPECT_GT(r.workerStats[0].jobs, 0);
  EXPECT_GT(r.workerStats[1].jobs, r.workerStats[0].jobs / 2);
  long long accounted = 0;
  for (const auto& w : r.workerStats) accounted += w.jobs + w.lost + w.cut;
  EXPECT_EQ(accounted, r.iterations);
}

// `solve --threads 2 --deterministic` twice: the same schedule, validated, with its workers'
// records in the result file.
TEST(ParallelLns, SolveWithThreadsRepeatsAndRecordsItsWorkers) {
  const fs::path dir = scratch("solve");
  writeInstance((dir / "i.json").string(), generateInstance(test::paramsOfSize(8, 45), 5));
  const std::string args = (dir / "i.json").string() +
                           " --method lns --threads 2 --deterministic --lns-iterations 6 "
                           "--time-limit 600 --out ";
  ASSERT_EQ(cli("", "solve " + args + (dir / "a.json").string(), dir / "a.log"), 0)
      << readText(dir / "a.log");
  ASSERT_EQ(cli("", "solve " + args + (dir / "b.json").string(), dir / "b.log"), 0)
      << readText(dir / "b.log");
  const auto a = nlohmann::json::parse(readText(dir / "a.json"));
  const auto b = nlohmann::json::parse(readText(dir / "b.json"));
  EXPECT_EQ(a.at("tasks"), b.at("tasks"));
  const auto& lns = a.at("head_start").at("lns");
  EXPECT_EQ(lns.at("workers"), 2);
  EXPECT_EQ(lns.at("deterministic"), true);
  ASSERT_EQ(lns.at("worker_stats").size(), 2u);
  EXPECT_EQ(lns.at("iterations"), 6);
  EXPECT_EQ(cli("", "validate " + (dir / "i.json").string() + " " + (dir / "a.json").string(),
                dir / "v.log"),
            0)
      << readText(dir / "v.log");
}

namespace {
// The validator accepts DIR/s.json for DIR/i.json; the result's LNS record.
nlohmann::json validatedLnsRecord(const fs::path& dir) {
  EXPECT_EQ(cli("", "validate " + (dir / "i.json").string() + " " + (dir / "s.json").string(),
                dir / "v.log"),
            0)
      << readText(dir / "v.log");
  return nlohmann::json::parse(readText(dir / "s.json")).at("head_start").at("lns");
}
}  // namespace

// `mpirun -n 2 headstart solve --method lns`: rank 1 joins rank 0's search as a worker; the
// schedule is feasible and validated, and rank 1 did neighbourhoods of it. The instance (seed
// 16, also the dead-rank test's) has a feasible cEDF start, so the search begins at once
// however slow the machine (seed 5's start needs a repair whose wall-clock cap a sanitized
// build on a loaded machine ran out of, and no search began), and its LNS with two workers
// does not reach the makespan bound at once (seeds 7 and 9 do). The search ends after 10
// sub-MILPs, each worker's answered, with a time limit far beyond them: under the sanitizer on
// a loaded machine the processes' start alone took 7 of an 8 s limit and left no search.
TEST(ParallelLns, TwoMpiRanksSearchOneInstance) {
  if (!parallelAvailable() || std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "built without MPI or no mpirun";
  const fs::path dir = scratch("mpi");
  writeInstance((dir / "i.json").string(), generateInstance(test::paramsOfSize(8, 45), 16));
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 ASAN_OPTIONS=detect_leaks=0 mpirun -n 2 ";
  ASSERT_EQ(cli(mpirun,
                "solve " + (dir / "i.json").string() +
                    " --method lns --lns-iterations 10 --time-limit 120 --out " +
                    (dir / "s.json").string(),
                dir / "mpi.log"),
            0)
      << readText(dir / "mpi.log");
  const nlohmann::json lns = validatedLnsRecord(dir);
  ASSERT_EQ(lns.at("workers"), 2) << lns.dump();
  const auto& remote = lns.at("worker_stats").at(1);
  EXPECT_EQ(remote.at("rank"), 1);
  // A neighbourhood rank 1 answered, or one it was at when rank 0 reached the makespan bound
  // (this instance's LNS can reach it within a few sub-MILPs: under load rank 0 got there
  // while rank 1 was still on its first, cut then).
  EXPECT_GT(remote.at("jobs").get<long long>() + remote.at("cut").get<long long>(), 0)
      << remote.dump();
  EXPECT_EQ(remote.at("lost"), 0);
  // One process wrote the result: the log holds one result line.
  const std::string log = readText(dir / "mpi.log");
  EXPECT_EQ(log.find("wrote"), log.rfind("wrote")) << log;
}

// Starts, in the background, a script that kills rank 1 of the MPI job whose processes carry
// `tag` in their environment, 1 s after it joined the search; it writes "killed PID" to
// DIR/killer.log.
namespace {
void killRankOneWhenItSearches(const fs::path& dir, const std::string& tag) {
  const fs::path killer = dir / "kill-rank-1.sh";
  // Only /proc and bash (no procps): the process named headstart with the tag and rank 1
  // whose parent is not a headstart process (mpirun; its workers' parent is the rank).
  std::ofstream(killer)
      << "# the rank-1 process: named headstart, with the tag and rank 1, its parent not "
         "headstart\n"
         "rank1() {\n"
         "  for d in /proc/[0-9]*; do\n"
         "    [ \"$(cat $d/comm 2>/dev/null)\" = headstart ] || continue\n"
         "    env=$(tr '\\0' '\\n' < $d/environ 2>/dev/null) || continue\n"
         "    grep -qx '"
      << tag
      << "' <<< \"$env\" || continue\n"
         "    grep -qx 'OMPI_COMM_WORLD_RANK=1' <<< \"$env\" || continue\n"
         "    read -r -a st < $d/stat\n"
         "    [ \"$(cat /proc/${st[3]}/comm 2>/dev/null)\" = headstart ] && continue\n"
         "    echo ${d#/proc/}; return\n"
         "  done\n"
         "}\n"
         "# killed 1 s after it has joined the search (its LNS worker process exists)\n"
         "for t in $(seq 600); do\n"
         "  sleep 0.1; p=$(rank1); [ -n \"$p\" ] || continue\n"
         "  grep -qs \"^PPid:[[:space:]]*$p\\$\" /proc/[0-9]*/status || continue\n"
         "  sleep 1; echo killed $p; kill -9 $p; exit 0\n"
         "done\n";
  ASSERT_EQ(
      std::system(
          ("bash " + killer.string() + " > " + (dir / "killer.log").string() + " 2>&1 &").c_str()),
      0);
}
}  // namespace

// A rank that dies mid-search under `mpirun --enable-recovery` costs its neighbourhood, not
// the run: rank 0 goes on with its own worker, takes the silent rank for dead after the
// search, writes a validated schedule and ends (without MPI_Finalize, which would wait for
// the dead rank for ever). Rank 1's process is found by a tag of this test in its environment
// and killed 1 s after it joined the search (20 s: room for a slow start and slow sub-MILPs;
// the processes' start alone took 7 s under the sanitizer on a loaded machine).
TEST(ParallelLns, AnMpiRankThatDiesCostsItsNeighbourhoodNotTheRun) {
  if (!parallelAvailable() || std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "built without MPI or no mpirun";
  const fs::path dir = scratch("mpi-dead");
  writeInstance((dir / "i.json").string(), generateInstance(test::paramsOfSize(8, 45), 16));
  const std::string tag = "HEADSTART_TEST_TAG=dead-rank-" + std::to_string(::getpid());
  killRankOneWhenItSearches(dir, tag);
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 ASAN_OPTIONS=detect_leaks=0 " +
      tag + " timeout 90 mpirun --enable-recovery -x HEADSTART_TEST_TAG -n 2 ";
  ASSERT_EQ(cli(mpirun,
                "solve " + (dir / "i.json").string() + " --method lns --time-limit 20 --out " +
                    (dir / "s.json").string(),
                dir / "mpi.log"),
            0)
      << readText(dir / "mpi.log");
  EXPECT_NE(readText(dir / "killer.log").find("killed"), std::string::npos)
      << readText(dir / "killer.log");
  EXPECT_NE(readText(dir / "mpi.log").find("taken for dead"), std::string::npos)
      << readText(dir / "mpi.log");
  const nlohmann::json lns = validatedLnsRecord(dir);
  ASSERT_EQ(lns.at("workers"), 2) << lns.dump();
  EXPECT_EQ(lns.at("worker_stats").at(1).at("lost"), 1) << lns.dump();
  EXPECT_GT(lns.at("worker_stats").at(0).at("jobs").get<long long>(), 0);
}

// Without --enable-recovery a rank that dies ends the whole MPI job, rank 0 included: the
// schedule file then holds the best schedule rank 0 had written as the search improved it
// (a checkpoint), whole and feasible.
TEST(ParallelLns, AnMpiJobEndedByADeadRankLeavesItsBestSchedule) {
  if (!parallelAvailable() || std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "built without MPI or no mpirun";
  const fs::path dir = scratch("mpi-dead-job");
  writeInstance((dir / "i.json").string(), generateInstance(test::paramsOfSize(8, 45), 16));
  const std::string tag = "HEADSTART_TEST_TAG=dead-job-" + std::to_string(::getpid());
  killRankOneWhenItSearches(dir, tag);
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 ASAN_OPTIONS=detect_leaks=0 " +
      tag + " timeout 90 mpirun -x HEADSTART_TEST_TAG -n 2 ";
  const int rc = cli(mpirun,
                     "solve " + (dir / "i.json").string() + " --method lns --time-limit 20 --out " +
                         (dir / "s.json").string(),
                     dir / "mpi.log");
  EXPECT_NE(readText(dir / "killer.log").find("killed"), std::string::npos)
      << readText(dir / "killer.log");
  ASSERT_TRUE(fs::exists(dir / "s.json")) << "rc " << rc << "\n" << readText(dir / "mpi.log");
  const nlohmann::json doc = nlohmann::json::parse(readText(dir / "s.json"));
  // The job's end: rank 0 killed by mpirun (its last checkpoint), or stopped by mpirun's
  // SIGTERM first (its interrupted result); where rank 0 outlived it, the run's result.
  if (rc != 0) {
    EXPECT_THAT(doc.at("stop_reason").get<std::string>(),
                ::testing::AnyOf("checkpoint", "interrupted"))
        << doc.dump();
  }
  EXPECT_EQ(cli("", "validate " + (dir / "i.json").string() + " " + (dir / "s.json").string(),
                dir / "validate.log"),
            0)
      << readText(dir / "validate.log");
}

// A worker process that fails says why in the parent's error (issue 40: Python's bench(jobs=2)
// once showed only "1 worker(s) failed", its policy's message lost on a standard error that
// Python does not read); a worker's bad input stays bad input (InputError, exit 2).
TEST(ParallelLns, AFailedWorkerProcessSaysWhyInTheParentsError) {
  const auto failing = [](const std::function<void()>& raise) {
    try {
      runWorkerProcesses(
          2,
          [&raise](int j) {
            if (j == 1) raise();
          },
          {}, "bench");
    } catch (const InputError& e) {
      return "input: " + std::string(e.what());
    } catch (const std::exception& e) {
      return "other: " + std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(failing([] { throw InputError("policy \"mine\": no schedule for task t3"); }),
            "input: bench: 1 worker(s) failed: worker 1: policy \"mine\": no schedule for task t3");
  EXPECT_EQ(failing([] { throw std::runtime_error("out of luck"); }),
            "other: bench: 1 worker(s) failed: worker 1: out of luck");
  EXPECT_EQ(failing([] {}), "no error");
}

// cEDF's sampled rollouts shared out over worker processes (--threads) are the same samples:
// the same best schedule as one process, and the same record of it.
TEST(ParallelLns, RolloutsOverWorkersPickTheSameStart) {
  const Instance inst = generateInstance(test::paramsOfSize(8, 45), 9);
  MethodContext one;
  one.rollouts.count = 64;
  one.seed = 3;
  MethodContext two = one;
  two.milp.solverOptions.threads = 2;
  const MethodResult a = runMethod("cedf", inst, one);
  const MethodResult b = runMethod("cedf", inst, two);
  ASSERT_TRUE(a.schedule && b.schedule);
  EXPECT_EQ(*a.schedule, *b.schedule);
  ASSERT_TRUE(a.rollouts && b.rollouts);
  EXPECT_EQ(a.rollouts->chosen, b.rollouts->chosen);
  EXPECT_EQ(a.rollouts->feasible, b.rollouts->feasible);
  EXPECT_EQ(b.rollouts->rollouts, 64);
}

// The map over worker processes gives the sequential loop's results in order, also when a
// worker dies mid-block (its block is done by the caller).
TEST(ParallelLns, AMapOverWorkersKeepsItsOrderAndSurvivesADeadWorker) {
  const pid_t parent = ::getpid();
  const auto work = [parent](int i) {
    if (i == 7 && ::getpid() != parent) ::_exit(9);  // the worker of block 1 dies
    return std::to_string(i * i);
  };
  for (const int jobs : {1, 2, 3}) {
    const std::vector<std::string> out = mapInWorkerProcesses(20, jobs, work);
    ASSERT_EQ(out.size(), 20u);
    for (int i = 0; i < 20; ++i) EXPECT_EQ(out[i], std::to_string(i * i)) << jobs << " " << i;
  }
  EXPECT_TRUE(mapInWorkerProcesses(0, 2, work).empty());
}

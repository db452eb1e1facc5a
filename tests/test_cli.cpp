// The `headstart` program end to end: exit statuses, messages, files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/option_registry.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/schedule/validator.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

struct CliRun {
  int status;
  std::string output;  ///< stdout and stderr together
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(HEADSTART_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int raw = pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw), out};
}

std::vector<std::string> splitOn(const std::string& text, char sep) {
  std::vector<std::string> out(1);
  for (char c : text) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}
std::vector<std::string> lineSplit(const std::string& text) {
  return splitOn(text, '\n');
}
std::vector<std::string> cellSplit(const std::string& line) {
  return splitOn(line, ',');
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("headstart-cli-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir / name;
}

const std::string kData = HEADSTART_TEST_DATA;
const std::string kExample = std::string(HEADSTART_TEST_DATA) + "/../../examples/site-small.json";

}  // namespace

namespace {

// The fields of the result line ("result: STATUS (STOP), makespan V U, bound B U (KIND),
// gap G%, ..."), as the CLI prints it last.
struct ResultLine {
  std::string status, stop, objectiveName, boundKind, unit;
  std::optional<double> objective, bound, gap;
  int late = -1;  ///< -1: "all ... on time" not said, nor "k of n tasks late"
  bool allOnTime = false, noSchedule = false;
};

std::optional<ResultLine> lastResultLine(const std::string& output) {
  std::istringstream in(output);
  std::string line, last;
  while (std::getline(in, line))
    if (line.rfind("result: ", 0) == 0) last = line;
  if (last.empty()) return std::nullopt;
  static const std::regex re(
      R"(^result: ([a-z-]+)(?: \(([a-z-]+)\))?(?:, (makespan|total completion|on-time objective) ([0-9.e+-]+)(?: ([a-z]+))?)?(?:, bound ([0-9.e+-]+)(?: [a-z]+)? \(([a-z -]+)\)|, no bound)(?:, gap ([0-9.]+)%)?(?: \(weak bound\))?, (?:all (\d+) tasks on time|(\d+) of \d+ tasks late.*|no schedule)$)");
  std::smatch m;
  if (!std::regex_match(last, m, re)) {
    ADD_FAILURE() << "not a result line: " << last;
    return std::nullopt;
  }
  ResultLine r;
  r.status = m[1];
  r.stop = m[2].matched ? m[2].str() : r.status;
  r.objectiveName = m[3];
  if (m[4].matched) r.objective = std::stod(m[4]);
  r.unit = m[5];
  if (m[6].matched) r.bound = std::stod(m[6]);
  r.boundKind = m[7];
  if (m[8].matched) r.gap = std::stod(m[8]) / 100;
  r.allOnTime = m[9].matched;
  if (m[10].matched) r.late = std::stoi(m[10]);
  if (r.allOnTime) r.late = 0;
  r.noSchedule = !m[9].matched && !m[10].matched;
  return r;
}

// The file's contract against the line: the same status, stop reason, objective, bound, gap
// and late tasks (to the line's rounding), and against the validator's own verdict.
void expectSameContract(const nlohmann::json& s, const ResultLine& line, const std::string& what) {
  EXPECT_EQ(s.at("status").get<std::string>(), line.status) << what;
  const std::string stop = s.at("stop_reason").get<std::string>();
  EXPECT_TRUE(stop == line.stop || (stop == "done" && line.stop == line.status)) << what;
  ASSERT_EQ(s.at("objective").is_null(), !line.objective) << what;
  if (line.objective) {
    EXPECT_NEAR(s.at("objective").get<double>(), *line.objective, 0.006) << what;
  }
  ASSERT_EQ(s.at("bound").is_null(), !line.bound) << what;
  if (line.bound) {
    EXPECT_NEAR(s.at("bound").get<double>(), *line.bound, 0.006) << what;
  }
  std::string kind = s.at("bound_kind").get<std::string>();
  if (kind == "engine") kind += " " + s.at("bound_engine").get<std::string>();
  if (line.bound) {
    EXPECT_EQ(kind, line.boundKind) << what;
  }
  ASSERT_EQ(s.at("gap").is_null(), !line.gap) << what;
  if (line.gap) {
    EXPECT_NEAR(s.at("gap").get<double>(), *line.gap, 0.00006) << what;
  }
  if (!s.at("late_tasks").is_null()) {
    EXPECT_EQ(static_cast<int>(s.at("late_tasks").size()), line.late) << what;
  }
  // The validator's verdict in the same file.
  const auto& v = s.at("validation");
  EXPECT_EQ(s.at("feasible").get<bool>(), v.at("feasible").get<bool>()) << what;
  std::vector<std::string> violated;
  for (const auto& x : v.at("violations")) violated.push_back(x.at("task").get<std::string>());
  EXPECT_EQ(s.at("late_tasks").get<std::vector<std::string>>(), violated) << what;
  if (s.at("objective_kind") == "makespan") {
    EXPECT_DOUBLE_EQ(s.at("objective").get<double>(), v.at("makespan").get<double>()) << what;
  }
  // The incumbents: the first feasible schedule's time, then each improving one, on the
  // method's clock, the last one the schedule written (to the engines' rounding).
  const auto& trajectory = s.at("trajectory");
  if (s.at("feasible").get<bool>() && s.at("objective_kind") == "makespan") {
    ASSERT_FALSE(trajectory.empty()) << what;
    EXPECT_DOUBLE_EQ(s.at("seconds_to_first").get<double>(), trajectory[0][0].get<double>())
        << what;
    for (std::size_t n = 1; n < trajectory.size(); ++n)
      EXPECT_GE(trajectory[n][0].get<double>(), trajectory[n - 1][0].get<double>()) << what;
    EXPECT_NEAR(trajectory.back()[1].get<double>(), s.at("objective").get<double>(),
                1e-3 * s.at("objective").get<double>())
        << what;
  }
  if (!s.at("feasible").get<bool>()) {
    EXPECT_TRUE(s.at("seconds_to_first").is_null()) << what;
  }
  if (s.at("feasible").get<bool>() && !s.at("bound").is_null()) {
    const double obj = s.at("objective").get<double>(), bound = s.at("bound").get<double>();
    EXPECT_LE(bound, obj * (1 + 1e-9) + 1e-6) << what;
    EXPECT_NEAR(s.at("gap").get<double>(), (obj - bound) / obj, 1e-9) << what;
    if (s.at("status") == "optimal") {
      EXPECT_LT(s.at("gap").get<double>(), 1e-4) << what;
    }
  }
}

}  // namespace

TEST(Cli, GenerateTwiceGivesIdenticalFiles) {
  const auto a = scratch("a.json"), b = scratch("b.json");
  ASSERT_EQ(run("generate --agents 10 --tasks 20 --seed 7 --out " + a.string()).status, 0);
  ASSERT_EQ(run("generate --agents 10 --tasks 20 --seed 7 --out " + b.string()).status, 0);
  EXPECT_EQ(headstart::readFile(a.string()), headstart::readFile(b.string()));
}

TEST(Cli, GenerateManyWritesAFolder) {
  const auto dir = scratch("many");
  ASSERT_EQ(run("generate --agents 3 --tasks 5 --seed 100 --count 3 --out " + dir.string()).status,
            0);
  for (int s = 100; s < 103; ++s)
    EXPECT_TRUE(fs::exists(dir / ("site-" + std::to_string(s) + ".json")));
}

TEST(Cli, RenderWritesPicturesInEachFormat) {
  const auto inst = scratch("a.json");
  ASSERT_EQ(run("generate --agents 10 --tasks 20 --seed 7 --out " + inst.string()).status, 0);
  for (const std::string ext : {"png", "svg", "pdf"}) {
    const auto pic = scratch("a." + ext);
    const CliRun r = run("render " + inst.string() + " --out " + pic.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string bytes = headstart::readFile(pic.string());
    ASSERT_GT(bytes.size(), 1000u);
    if (ext == "png") {
      EXPECT_EQ(bytes.substr(1, 3), "PNG");
    } else if (ext == "svg") {
      EXPECT_THAT(bytes, HasSubstr("<svg"));
    } else {
      EXPECT_EQ(bytes.substr(0, 4), "%PDF");
    }
  }
  const CliRun bad = run("render " + inst.string() + " --out " + scratch("a.bmp").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.output, HasSubstr("unknown picture format"));
}

TEST(Cli, PlanAddsTravelToAHandWrittenSite) {
  const auto out = scratch("planned.json");
  const CliRun r = run("plan " + kExample + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const CliRun info = run("info " + out.string());
  EXPECT_EQ(info.status, 0);
  EXPECT_THAT(info.output, HasSubstr("visibility planner"));
  const CliRun roadmap =
      run("plan " + kExample + " --planner roadmap --out " + scratch("rm.json").string());
  EXPECT_EQ(roadmap.status, 0) << roadmap.output;
}

TEST(Cli, EveryCommandHasHelp) {
  for (const std::string cmd :
       {"", "generate", "plan", "render", "info", "demo", "solve", "validate", "export-milp",
        "bench", "expert", "train", "train bc", "train rl", "evaluate"}) {
    const CliRun r = run(cmd + " --help");
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_THAT(r.output, HasSubstr("Usage")) << cmd;
  }
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run("generate --agents 10").status, 2);  // --seed and --out missing
  EXPECT_EQ(run("no-such-command").status, 2);
  EXPECT_EQ(run("generate --agents -3 --seed 1 --out x.json").status, 2);
  const CliRun missing = run("info /no/such/file.json");
  EXPECT_EQ(missing.status, 2);
  EXPECT_THAT(missing.output, HasSubstr("/no/such/file.json: cannot open"));
}

// The bad-input corpus: each file's error names the problem, exit status 2, no crash.
TEST(Cli, BadInputCorpusGetsClearErrors) {
  std::ifstream list(kData + "/bad/expected.tsv");
  std::string line;
  int checked = 0;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    const std::string file = kData + "/bad/" + line.substr(0, tab), expected = line.substr(tab + 1);
    for (const std::string cmd : {"info ", "plan "}) {
      const CliRun r =
          run(cmd + file + (cmd == "plan " ? " --out " + scratch("x.json").string() : ""));
      EXPECT_EQ(r.status, 2) << cmd << file << "\n" << r.output;
      EXPECT_THAT(r.output, HasSubstr(expected)) << cmd << file;
      EXPECT_THAT(r.output, HasSubstr(line.substr(0, tab))) << "message should name the file";
    }
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

TEST(Cli, DemoSaysWhereItsPictureIs) {
  const auto dir = scratch("demo");
  const CliRun r = run("demo --no-bench --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("picture:"));
  EXPECT_TRUE(fs::exists(dir / "site.png"));
}

TEST(Cli, BadScheduleCorpusGetsClearErrors) {
  std::ifstream list(kData + "/bad-schedule/expected.tsv");
  std::string line;
  int checked = 0;
  const std::string inst = kData + "/yard.json";
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    const std::string file = kData + "/bad-schedule/" + line.substr(0, tab),
                      expected = line.substr(tab + 1);
    for (const std::string& cmd :
         {"validate " + inst + " " + file,
          "render " + inst + " --schedule " + file + " --out " + scratch("x.png").string(),
          "solve " + inst + " --warm-start " + file + " --out " + scratch("x.json").string()}) {
      const CliRun r = run(cmd);
      EXPECT_EQ(r.status, 2) << cmd << "\n" << r.output;
      EXPECT_THAT(r.output, HasSubstr(expected)) << cmd;
      EXPECT_THAT(r.output, HasSubstr(line.substr(0, tab))) << "message should name the file";
    }
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(Cli, ValidateExitsZeroWhenFeasibleAndOneWhenNot) {
  const std::string inst = kData + "/yard.json";
  EXPECT_EQ(run("validate " + inst + " " + kData + "/yard-milp.json").status, 0);
  const auto edf = scratch("edf.json");
  ASSERT_EQ(run("solve " + inst + " --method edf --out " + edf.string()).status, 0);
  const CliRun r = run("validate " + inst + " " + edf.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.output, HasSubstr("INFEASIBLE"));
  EXPECT_THAT(r.output, HasSubstr("before \"dig-footing\" finishes"));
  const CliRun json = run("validate --json " + inst + " " + edf.string());
  EXPECT_EQ(json.status, 1);
  EXPECT_THAT(json.output, HasSubstr("\"violations\""));
}

TEST(Cli, SolveWritesAScheduleThatValidates) {
  const std::string inst = kData + "/yard.json";
  for (const std::string extra :
       {"", " --solver glpk", " --formulation paper", " --warm-start cedf",
        " --warm-start cedf --warm-start-mode assignment"}) {
    const auto out = scratch("s.json");
    const CliRun r = run("solve " + inst + extra + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << extra << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("optimal"));
    EXPECT_EQ(run("validate " + inst + " " + out.string()).status, 0) << extra;
    EXPECT_THAT(headstart::readFile(out.string()), HasSubstr("\"makespan\""));
  }
}

TEST(Cli, SolvePlansASiteWithoutTravelFirstAndRefusesBadWarmStarts) {
  // A site file is planned first, saying so; the schedule validates against the same site
  // (the visibility planner is deterministic) and against the instance `plan` writes.
  const auto out = scratch("site-schedule.json");
  const CliRun site = run("solve " + kExample + " --method cedf --out " + out.string());
  ASSERT_EQ(site.status, 0) << site.output;
  EXPECT_THAT(site.output, HasSubstr("planning it first"));
  const CliRun again = run("validate " + kExample + " " + out.string());
  EXPECT_NE(again.status, 2) << again.output;
  const auto planned = scratch("site-planned.json");
  ASSERT_EQ(run("plan " + kExample + " --out " + planned.string()).status, 0);
  EXPECT_EQ(run("validate " + planned.string() + " " + out.string()).status, again.status);
  const CliRun ws =
      run("solve " + kData + "/yard.json --warm-start nosuch --out " + scratch("x.json").string());
  EXPECT_EQ(ws.status, 2);
  EXPECT_THAT(ws.output, HasSubstr("--warm-start: \"nosuch\" is neither a constructive method"));
}

TEST(Cli, ExportMilpWritesMpsAndLp) {
  for (const std::string ext : {"mps", "lp"}) {
    const auto out = scratch("m." + ext);
    const CliRun r = run("export-milp " + kData + "/yard.json --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string text = headstart::readFile(out.string());
    EXPECT_THAT(text, HasSubstr("Cmax"));
    EXPECT_THAT(text, HasSubstr("A_excavator_dig_footing"));
  }
  EXPECT_EQ(run("export-milp " + kData + "/yard.json --out " + scratch("m.txt").string()).status,
            2);
}

TEST(Cli, AbsurdSizesAreRefused) {
  const CliRun big =
      run("generate --agents 10 --tasks 1000000 --seed 1 --out " + scratch("x.json").string());
  EXPECT_EQ(big.status, 2);
  // A file claiming a million tasks is refused before anything is built from it.
  std::string text =
      "{\"format\": \"headstart-instance\", \"version\": 1, \"site\": {\"width\": 10, \"height\": "
      "10},"
      " \"agents\": [{\"id\": \"a\", \"start\": [1, 1], \"speed\": 1, \"radius\": 0}], \"tasks\": "
      "[";
  for (int k = 0; k < 1000000; ++k) text += (k ? ",0" : "0");
  text += "]}";
  const auto path = scratch("huge.json");
  headstart::writeFileAtomic(path.string(), text);
  const CliRun r = run("info " + path.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("tasks: 1000000 tasks exceed the limit of 5000"));
}

// SIGINT during a long solve: the solver stops at its next node, the best schedule so far
// is written whole (or nothing is), and the exit status says it was interrupted.
TEST(Cli, InterruptedSolveStopsCleanly) {
  const auto inst = scratch("hard.json");
  ASSERT_EQ(run("generate --agents 10 --tasks 20 --seed 2000 --out " + inst.string()).status, 0);
  const auto out = scratch("s.json");
  const pid_t child = fork();
  if (child == 0) {
    // Cold CBC on the paper's formulation: 25 s to its proof here with a loaded machine
    // (auto, from CP-SAT's start, ends this instance within the 4 s below).
    const std::string cmd = std::string("exec ") + HEADSTART_CLI + " solve " + inst.string() +
                            " --method milp --solver cbc --formulation paper --time-limit 300 "
                            "--out " +
                            out.string() + " > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(4));
  const auto sent = std::chrono::steady_clock::now();
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_LT(took, 30.0);
  if (fs::exists(out)) {
    const CliRun v = run("validate " + inst.string() + " " + out.string());
    EXPECT_NE(v.status, 2) << v.output;  // a whole, readable schedule
    EXPECT_THAT(headstart::readFile(out.string()), HasSubstr("\"interrupted\""));
  }
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left a temporary file";
}

// The learned policies through the program: the shipped models, their verdicts, bad models.
TEST(Cli, LearnedPoliciesScheduleWithTheValidatorsVerdict) {
  for (const std::string method : {"bc", "bcrl"}) {
    const auto out = scratch(method + ".json");
    const CliRun r =
        run("solve " + kData + "/yard.json --method " + method + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const auto doc = nlohmann::json::parse(headstart::readFile(out.string()));
    EXPECT_EQ(doc["method"], method);
    const CliRun v = run("validate " + kData + "/yard.json " + out.string());
    EXPECT_EQ(v.status == 0, doc["validation"]["feasible"].get<bool>()) << v.output;
    const auto warm = scratch(method + "-warm.json");
    const CliRun w = run("solve " + kData + "/yard.json --warm-start " + method +
                         " --time-limit 30 --out " + warm.string());
    ASSERT_EQ(w.status, 0) << w.output;
    EXPECT_THAT(w.output, HasSubstr("optimal"));
    // The MILP's record gives the limit it ran with: what the budget left it, not a default.
    const auto milp = scratch(method + "-milp.json");
    const CliRun m = run("solve " + kData + "/yard.json --method milp --warm-start " + method +
                         " --time-limit 7 --out " + milp.string());
    ASSERT_EQ(m.status, 0) << m.output;
    const auto solved = nlohmann::json::parse(headstart::readFile(milp.string()));
    ASSERT_TRUE(solved.contains("solve")) << solved.dump();
    EXPECT_GT(solved.at("solve").at("time_limit").get<double>(), 0.0);
    EXPECT_LE(solved.at("solve").at("time_limit").get<double>(), 7.0);
  }
}

TEST(Cli, BadModelFilesExitWithStatus2) {
  const auto bad = scratch("bad.pt");
  { std::ofstream(bad) << "not a model"; }
  CliRun r = run("solve " + kData + "/yard.json --method bc --model " + bad.string() + " --out " +
                 scratch("x.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("bad.pt: not a headstart model"));
  r = run("solve " + kData + "/yard.json --method edf --model " + bad.string() + " --out " +
          scratch("x.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("--model: only for"));
  r = run("bench --instances " + kData + " --methods bc --model bc=" + bad.string() +
          " --runs 1 --out " + scratch("b").string());
  EXPECT_EQ(r.status, 2);
}

TEST(Cli, ExpertTrainAndEvaluateEndToEnd) {
  const auto dir = scratch("learn");
  const std::string d = dir.string();
  CliRun r =
      run("expert --generate 6 --agents 3 --tasks 6 --seed 70 --time-limit 20 --jobs 2 --out " + d);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("6 instances, 6 solved now"));
  r = run("expert --generate 6 --agents 3 --tasks 6 --seed 70 --time-limit 20 --out " + d);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 solved now, 6 already solved"));
  r = run("train bc --expert " + d + " --out " + d + "/bc.pt --epochs 3 --hidden 8");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("best epoch"));
  r = run("train rl --init " + d + "/bc.pt --expert " + d + " --out " + d +
          "/rl.pt --iterations 2 --batch 2 --samples 2 --solver-weight 0 --eval-every 1");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("evaluate --instances " + d + "/instances --best " + d +
          "/solutions --methods edf,cedf,bc,bcrl --model bc=" + d + "/bc.pt --model bcrl=" + d +
          "/rl.pt --repeats 1 --out " + d + "/eval");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto ev = nlohmann::json::parse(headstart::readFile(d + "/eval/evaluation.json"));
  ASSERT_EQ(ev["summary"].size(), 4u);
  ASSERT_EQ(ev["instances"].size(), 6u);
  const auto expert = nlohmann::json::parse(headstart::readFile(d + "/expert.json"));
  std::map<std::string, std::string> status;
  for (const auto& e : expert["entries"]) status[e["instance"]] = e["status"];
  for (const auto& inst : ev["instances"]) {
    // The reference, read here independently of evaluate, is the expert's proven optimum:
    // it is the best known makespan, every gap is measured from it, and no feasible schedule
    // of any method beats it.
    const std::string name = inst["instance"];
    ASSERT_EQ(status[name], "optimal") << name;
    ASSERT_TRUE(inst["best_from_reference"].get<bool>());
    const auto ref = nlohmann::json::parse(headstart::readFile(d + "/solutions/" + name + ".json"));
    const double optimum = ref["validation"]["makespan"].get<double>();
    EXPECT_NEAR(inst["best_known"].get<double>(), optimum, 1e-6 * optimum) << name;
    for (const std::string m : {"edf", "cedf", "bc", "bcrl"}) {
      const double ms = inst[m]["makespan"].get<double>();
      EXPECT_NEAR(inst[m]["gap"].get<double>(), (ms - optimum) / optimum, 1e-9) << name << " " << m;
      if (inst[m]["feasible"].get<bool>()) {
        EXPECT_GE(ms, optimum * (1 - 1e-6)) << name << " " << m << " beats the proven optimum";
      }
    }
  }
  // The best of 4 rollouts of each learned policy: recorded, and never less feasible per
  // instance than the greedy schedule evaluated above.
  r = run("evaluate --instances " + d + "/instances --methods bc,bcrl --model bc=" + d +
          "/bc.pt --model bcrl=" + d + "/rl.pt --repeats 1 --policy-rollouts 4 --seed 9 --out " +
          d + "/eval4");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the best of 4 rollouts"));
  const auto ev4 = nlohmann::json::parse(headstart::readFile(d + "/eval4/evaluation.json"));
  EXPECT_EQ(ev4["policy_rollouts"].get<int>(), 4);
  EXPECT_EQ(ev4["seed"].get<int>(), 9);
  ASSERT_EQ(ev4["instances"].size(), ev["instances"].size());
  for (std::size_t n = 0; n < ev4["instances"].size(); ++n)
    for (const std::string m : {"bc", "bcrl"})
      if (ev["instances"][n][m]["feasible"].get<bool>()) {
        EXPECT_TRUE(ev4["instances"][n][m]["feasible"].get<bool>()) << m << " " << n;
      }
  r = run("solve " + d + "/instances/" + ev["instances"][0]["instance"].get<std::string>() +
          ".json --method bcrl --model " + d + "/rl.pt --policy-rollouts 3 --out " + d +
          "/best3.json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto best3 = nlohmann::json::parse(headstart::readFile(d + "/best3.json"));
  EXPECT_EQ(best3["rollouts"]["rollouts"].get<int>(), 3);
  EXPECT_EQ(best3["rollouts"]["model"].get<std::string>(), "rl.pt");
  r = run("train bc --expert " + d + "/instances --out " + d + "/x.pt");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("not an expert folder"));
}

TEST(Cli, HostileOptionsAndOutputsAreBadInput) {
  const std::string inst = kData + "/yard.json";
  // NaN and infinities in float options (CLI11's ranges let NaN through).
  for (const char* bad : {"nan", "inf", "-inf", "NaN"}) {
    const CliRun r =
        run("solve " + inst + " --time-limit " + bad + " --out " + scratch("x.json").string());
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
    EXPECT_THAT(r.output,
                ::testing::AnyOf(HasSubstr("not a finite number"), HasSubstr("not in range")))
        << bad;
  }
  // A setting of a stage that is not asked for, and expert data from a constructive method.
  const CliRun share = run("solve " + inst + " --method lns+milp --trust-region-share 0.5 --out " +
                           scratch("x.json").string());
  EXPECT_EQ(share.status, 2) << share.output;
  EXPECT_THAT(share.output, HasSubstr("--trust-region-share: only with --trust-region"));
  const CliRun rollouts = run("solve " + inst + " --method lns --policy-rollouts 4 --out " +
                              scratch("x.json").string());
  EXPECT_EQ(rollouts.status, 2) << rollouts.output;
  EXPECT_THAT(rollouts.output, HasSubstr("--policy-rollouts"));
  EXPECT_EQ(run("solve " + inst + " --method bcrl --policy-rollouts 0 --out " +
                scratch("x.json").string())
                .status,
            2);
  // A prediction that samples nothing, given samples; an unknown way to predict.
  const CliRun softSamples =
      run("solve " + inst +
          " --method lns --warm-start cedf --lns-guidance bcrl --prediction softmax "
          "--prediction-samples 4 --out " +
          scratch("x.json").string());
  EXPECT_EQ(softSamples.status, 2) << softSamples.output;
  EXPECT_THAT(softSamples.output, HasSubstr("--prediction-samples: not with --prediction softmax"));
  EXPECT_EQ(run("solve " + inst + " --method lns --warm-start cedf --prediction sampled --out " +
                scratch("x.json").string())
                .status,
            2);
  const CliRun expertCedf =
      run("expert --generate 1 --agents 2 --tasks 3 --method cedf --out " + scratch("ex").string());
  EXPECT_EQ(expertCedf.status, 2) << expertCedf.output;
  EXPECT_THAT(expertCedf.output, HasSubstr("--method"));
  // Seeds that wrap.
  EXPECT_EQ(run("generate --seed -1 --out " + scratch("s.json").string()).status, 2);
  EXPECT_EQ(run("bench --generate 1 --seed -5 --out " + scratch("b5").string()).status, 2);
  const CliRun wrap =
      run("generate --seed 18446744073709551615 --count 2 --out " + scratch("w").string());
  EXPECT_EQ(wrap.status, 2) << wrap.output;
  EXPECT_THAT(wrap.output, HasSubstr("largest seed"));
  // An output that is an input.
  const fs::path copy = scratch("copy.json");
  fs::copy_file(inst, copy);
  const CliRun same = run("solve " + copy.string() + " --method edf --out " + copy.string());
  EXPECT_EQ(same.status, 2) << same.output;
  EXPECT_THAT(same.output, HasSubstr("is also an input"));
  EXPECT_EQ(headstart::readFile(copy.string()), headstart::readFile(inst));
  // A write error (a full device) is exit 2 and names the path; export-milp into a folder
  // that is a file is too.
  const fs::path fullLink = scratch("full.mps");
  fs::create_symlink("/dev/full", fullLink);
  const CliRun full = run("export-milp " + inst + " --out " + fullLink.string());
  EXPECT_EQ(full.status, 2) << full.output;
  EXPECT_THAT(full.output, HasSubstr("cannot write " + fullLink.string()));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  const CliRun notDir = run("export-milp " + inst + " --out " + copy.string() + "/m.mps");
  EXPECT_EQ(notDir.status, 2) << notDir.output;
  // A method named twice.
  const CliRun twice = run("bench --instances " + kData + " --methods edf,edf --runs 1 --out " +
                           scratch("b").string());
  EXPECT_EQ(twice.status, 2) << twice.output;
  EXPECT_THAT(twice.output, HasSubstr("named twice"));
  // The generator's smallest site is what --help says.
  EXPECT_EQ(run("generate --seed 1 --site-width 10 --out " + scratch("g.json").string()).status, 2);
  EXPECT_EQ(run("generate --seed 1 --site-width 30 --site-height 30 --agents 2 --tasks 3 "
                "--obstacles 0 --out " +
                scratch("g.json").string())
                .status,
            0);
}

TEST(Cli, OutputsToStdoutSymlinksAndFifos) {
  const std::string inst = kData + "/yard.json";
  // "-" writes the schedule to standard output, the words to standard error.
  const std::string cmd =
      std::string(HEADSTART_CLI) + " solve " + inst + " --method cedf --out - 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  EXPECT_EQ(WEXITSTATUS(pclose(pipe)), 0);
  EXPECT_NO_THROW(nlohmann::json::parse(out)) << out;
  // A symlinked output keeps the link and replaces the file it names.
  const fs::path real = scratch("real.json"), link = scratch("link.json");
  headstart::writeFileAtomic(real.string(), "{}");
  fs::create_symlink(real, link);
  ASSERT_EQ(run("solve " + inst + " --method edf --out " + link.string()).status, 0);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_THAT(headstart::readFile(real.string()), HasSubstr("headstart-schedule"));
  // A FIFO is written in place, not replaced by a regular file.
  const fs::path fifo = scratch("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = headstart::readFile(fifo.string()); });
  const CliRun r = run("solve " + inst + " --method edf --out " + fifo.string());
  reader.join();
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_THAT(got, HasSubstr("headstart-schedule"));
}

TEST(Cli, PartialSchedulesValidateAsInfeasibleNamingTheTasks) {
  const std::string inst = kData + "/yard.json";
  const auto edf = scratch("edf.json");
  ASSERT_EQ(run("solve " + inst + " --method edf --out " + edf.string()).status, 0);
  auto doc = nlohmann::json::parse(headstart::readFile(edf.string()));
  doc["tasks"][0]["agent"] = nullptr;
  doc["tasks"][0]["start"] = nullptr;
  doc["tasks"][0]["finish"] = nullptr;
  const auto partial = scratch("partial.json");
  headstart::writeFileAtomic(partial.string(), doc.dump());
  const CliRun r = run("validate " + inst + " " + partial.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(doc["tasks"][0]["task"].get<std::string>() +
                                  ": not assigned to any agent"));
  const CliRun warm = run("solve " + inst + " --warm-start " + partial.string() + " --out " +
                          scratch("w.json").string());
  EXPECT_EQ(warm.status, 0) << warm.output;
}

// The registry's search methods and pipelines through `solve`: feasible schedules that
// validate, with what the head start did and what stopped the method recorded.
TEST(Cli, SearchMethodsAndPipelinesWriteFeasibleSchedules) {
  const std::string inst = kData + "/yard.json";
  for (const std::string args :
       {" --method repair --warm-start edf", " --method lns --time-limit 1",
        " --method repair+milp --warm-start edf",
        " --method milp --warm-start edf --head-start lns --head-start-time 0.2"}) {
    const auto out = scratch("s.json");
    const CliRun r = run("solve " + inst + args + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << args << "\n" << r.output;
    EXPECT_EQ(run("validate " + inst + " " + out.string()).status, 0) << args;
    const auto doc = nlohmann::json::parse(headstart::readFile(out.string()));
    EXPECT_TRUE(doc.contains("head_start")) << args;
    EXPECT_TRUE(doc.contains("stop_reason")) << args;
  }
#ifdef HEADSTART_TEST_LEARNED
  // The guided search records its prediction with the model file and the rollouts asked for.
  const auto guided = scratch("g.json");
  const CliRun g = run("solve " + inst +
                       " --method lns --warm-start bcrl --lns-guidance bcrl --prediction-samples 3 "
                       "--time-limit 1 --out " +
                       guided.string());
  ASSERT_EQ(g.status, 0) << g.output;
  const auto gdoc = nlohmann::json::parse(headstart::readFile(guided.string()));
  if (gdoc["head_start"].contains("lns")) {  // else repair already reached the lower bound
    EXPECT_EQ(gdoc["head_start"]["guidance"]["samples"], 3);
    EXPECT_EQ(gdoc["head_start"]["guidance"]["model"], "bcrl.pt");
  }
#endif
  const CliRun r =
      run("solve " + inst + " --method cedf --warm-start edf --out " + scratch("x.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("take a start"));
}

TEST(Cli, HelpWithoutArgumentsAndVersionWithTheLibraries) {
  const auto bare = run("");
  EXPECT_EQ(bare.status, 0);
  EXPECT_THAT(bare.output, HasSubstr("Subcommands:"));
  EXPECT_THAT(bare.output, HasSubstr("solve"));
  const auto help = run("help");
  EXPECT_EQ(help.status, 0);
  EXPECT_EQ(help.output, bare.output);
  const auto one = run("help solve");
  EXPECT_EQ(one.status, 0);
  EXPECT_THAT(one.output, HasSubstr("--warm-start"));
  const auto unknown = run("help nosuch");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_THAT(unknown.output, HasSubstr("no command \"nosuch\""));
  const auto version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_THAT(version.output, HasSubstr("headstart 0.1.0 (commit "));
  EXPECT_THAT(version.output, HasSubstr("CBC 2."));
  EXPECT_THAT(version.output, HasSubstr("GLPK "));
  EXPECT_THAT(version.output, HasSubstr("HiGHS "));  // its version, or "not installed (why)"
  EXPECT_THAT(version.output, HasSubstr("torch"));
}

// --solver highs where Node is missing: bad input (exit 2) that names what to install, before
// any work; and the engine named in the result line where it is there.
TEST(Cli, EachEngineSaysWhatToInstallOrNamesItself) {
  const auto inst = scratch("a.json");
  ASSERT_EQ(run("generate --agents 3 --tasks 5 --seed 4 --out " + inst.string()).status, 0);
  for (const std::string engine : {"highs", "cpsat"}) {
    // The worker named by its variable is not there: bad input (exit 2), before any work.
    const std::string variable =
        engine == "highs" ? "HEADSTART_HIGHS_WORKER" : "HEADSTART_CPSAT_WORKER";
    const std::string gone = "/usr/bin/env " + variable + "=/nonexistent/worker " + HEADSTART_CLI +
                             " solve " + inst.string() + " --method milp --solver " + engine +
                             " --out " + scratch("n.json").string() + " 2>&1";
    FILE* pipe = popen(gone.c_str(), "r");
    CliRun missing;
    std::array<char, 4096> buf{};
    while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe))
      missing.output.append(buf.data(), n);
    const int raw = pclose(pipe);
    missing.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    EXPECT_EQ(missing.status, 2) << missing.output;
    EXPECT_THAT(missing.output, HasSubstr(variable + "=/nonexistent/worker is not an executable"));
    EXPECT_FALSE(fs::exists(scratch("n.json")));
    const std::string why =
        engine == "highs" ? headstart::highsUnavailable() : headstart::cpsatUnavailable();
    if (!why.empty()) {
      GTEST_SKIP() << why;
    }
    const auto solved = run("solve " + inst.string() + " --method milp --solver " + engine +
                            " --out " + scratch(engine + ".json").string());
    EXPECT_EQ(solved.status, 0) << solved.output;
    EXPECT_THAT(solved.output, HasSubstr("milp (" + engine + ", strong formulation): "));
    EXPECT_EQ(run("validate " + inst.string() + " " + scratch(engine + ".json").string()).status,
              0);
  }
  // CP-SAT solves its own model whole: a method whose sub-problems are MILPs refuses it.
  const auto lns = run("solve " + inst.string() + " --method lns --solver cpsat --out " +
                       scratch("l.json").string());
  EXPECT_EQ(lns.status, 2) << lns.output;
  EXPECT_THAT(lns.output, HasSubstr("--method milp"));
}

TEST(Cli, ImportOfAUsersTablesGoesStraightToSolve) {
  const std::string examples = HEADSTART_TEST_DATA "/../../examples/import";
  const auto inst = scratch("imported.json");
  const CliRun imported = run("import " + examples + "/matrix --out " + inst.string());
  ASSERT_EQ(imported.status, 0) << imported.output;
  EXPECT_THAT(imported.output, HasSubstr("travel as given"));
  const auto out = scratch("imported-schedule.json");
  const CliRun solved = run("solve " + inst.string() + " --method milp --out " + out.string());
  ASSERT_EQ(solved.status, 0) << solved.output;
  EXPECT_EQ(run("validate " + inst.string() + " " + out.string()).status, 0);
  // examples/import/clock is the same fleet with clock times from 07:00: the same windows,
  // durations and matrix, and the itinerary by that clock.
  const auto clock = scratch("clock.json");
  const CliRun timed = run("import " + examples + "/clock --out " + clock.string());
  ASSERT_EQ(timed.status, 0) << timed.output;
  EXPECT_THAT(timed.output, HasSubstr("times in seconds from 07:00:00"));
  const headstart::Instance a = headstart::readInstance(inst.string()),
                            b = headstart::readInstance(clock.string());
  ASSERT_EQ(a.numTasks(), b.numTasks());
  for (int k = 0; k < a.numTasks(); ++k) {
    EXPECT_DOUBLE_EQ(a.task(k).releaseSeconds, b.task(k).releaseSeconds);
    EXPECT_DOUBLE_EQ(a.task(k).deadlineSeconds, b.task(k).deadlineSeconds);
    EXPECT_EQ(a.task(k).durationSeconds, b.task(k).durationSeconds);
  }
  const CliRun table = run("solve " + clock.string() + " --method milp");
  EXPECT_THAT(table.output, HasSubstr("07:0"));
  EXPECT_THAT(table.output, HasSubstr("the other times by the clock"));
  // `info` of the schedule file alone speaks the same clock: every start the CSV gives by the
  // clock (its start_clock column, from the instance) is in info's table.
  const auto clockJson = scratch("clock-schedule.json"), clockCsv = scratch("clock-schedule.csv");
  ASSERT_EQ(run("solve " + clock.string() + " --method cedf --out " + clockJson.string()).status,
            0);
  ASSERT_EQ(run("solve " + clock.string() + " --method cedf --out " + clockCsv.string()).status, 0);
  EXPECT_EQ(nlohmann::json::parse(headstart::readFile(clockJson.string())).at("time_origin"),
            "07:00:00");
  const CliRun described = run("info " + clockJson.string());
  ASSERT_EQ(described.status, 0) << described.output;
  const std::vector<std::string> lines = lineSplit(headstart::readFile(clockCsv.string()));
  ASSERT_GT(lines.size(), 1u);
  const std::vector<std::string> header = cellSplit(lines[0]);
  const auto column = std::find(header.begin(), header.end(), "start_clock") - header.begin();
  ASSERT_LT(static_cast<std::size_t>(column), header.size()) << lines[0];
  for (std::size_t n = 1; n < lines.size(); ++n) {
    if (lines[n].empty()) continue;
    const std::string at = cellSplit(lines[n]).at(static_cast<std::size_t>(column));
    ASSERT_THAT(at, ::testing::MatchesRegex("[0-9][0-9]:[0-9][0-9]:[0-9][0-9].*"));
    EXPECT_THAT(described.output, HasSubstr(at.substr(0, 8))) << described.output;
  }
  EXPECT_THAT(described.output, HasSubstr("(the last finish, at 07:"));
  const CliRun bad = run("import " + examples + "/no-such-folder --out " + inst.string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("no-such-folder"));
}

TEST(Cli, InfoSummarisesInstancesAsJsonAndModelsReadably) {
  const auto inst = scratch("info-instance.json");
  ASSERT_EQ(run("generate --agents 3 --tasks 6 --seed 4 --out " + inst.string()).status, 0);
  const CliRun j = run("info --json " + inst.string());
  ASSERT_EQ(j.status, 0) << j.output;
  const auto doc = nlohmann::json::parse(j.output.substr(j.output.find('{')));
  EXPECT_EQ(doc["kind"], "instance");
  EXPECT_EQ(doc["agents"], 3);
  EXPECT_EQ(doc["tasks"], 6);
  EXPECT_EQ(doc["fingerprint"], headstart::readInstance(inst.string()).fingerprint());
#ifdef HEADSTART_TEST_LEARNED
  const CliRun m = run("info " + std::string(HEADSTART_TEST_DATA) + "/../../models/bcrl.pt");
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_THAT(m.output, HasSubstr("behaviour cloning"));
  EXPECT_THAT(m.output, HasSubstr("REINFORCE"));
  EXPECT_LT(std::count(m.output.begin(), m.output.end(), '\n'), 12);
  // The 20 x 100 model: the shipped BC+RL fine-tuned there with the feasibility reward.
  const CliRun big = run("info " + std::string(HEADSTART_TEST_DATA) + "/../../models/bcrl100.pt");
  ASSERT_EQ(big.status, 0) << big.output;
  EXPECT_THAT(big.output, HasSubstr("model bcrl100"));
  EXPECT_THAT(big.output, HasSubstr("REINFORCE fine-tuning of bcrl.pt"));
  EXPECT_THAT(big.output, HasSubstr("feasible weight 1"));
  // The 50 x 500 model: bcrl100 fine-tuned there, with the violation term beside.
  const CliRun bigger =
      run("info " + std::string(HEADSTART_TEST_DATA) + "/../../models/bcrl500.pt");
  ASSERT_EQ(bigger.status, 0) << bigger.output;
  EXPECT_THAT(bigger.output, HasSubstr("model bcrl500"));
  EXPECT_THAT(bigger.output, HasSubstr("REINFORCE fine-tuning of bcrl100.pt"));
  EXPECT_THAT(bigger.output, HasSubstr("violation weight 5"));
#endif
}

TEST(Cli, MisspeltWordsGetASuggestionAndGlobalOptionsGoAnywhere) {
  const CliRun typo =
      run("solve " + kData + "/yard.json --time-limt 5 --out " + scratch("x.json").string());
  EXPECT_EQ(typo.status, 2);
  EXPECT_THAT(typo.output, HasSubstr("did you mean --time-limit"));
  const CliRun command = run("slove " + kData + "/yard.json");
  EXPECT_EQ(command.status, 2);
  EXPECT_THAT(command.output, HasSubstr("did you mean `headstart solve`"));
  // --quiet and --log-level after the command; a pipe from generate to solve to validate.
  const auto out = scratch("piped.json");
  const std::string cli = HEADSTART_CLI;
  const CliRun piped = run("generate --agents 3 --tasks 5 --seed 2 --out - --log-level warn | " +
                           cli + " solve - --method cedf --out " + out.string() + " --quiet");
  ASSERT_EQ(piped.status, 0) << piped.output;
  EXPECT_THAT(piped.output, ::testing::Not(HasSubstr("[info]")));
  const auto inst = scratch("piped-instance.json");
  ASSERT_EQ(run("generate --agents 3 --tasks 5 --seed 2 --out " + inst.string()).status, 0);
  EXPECT_NE(run("validate " + inst.string() + " " + out.string()).status, 2);
}

TEST(Cli, AMilpSolvePrintsProgressLinesUnlessQuiet) {
  const auto inst = scratch("hard.json");
  ASSERT_EQ(run("generate --agents 10 --tasks 20 --seed 21005 --out " + inst.string()).status, 0);
  const std::string solve =
      "solve " + inst.string() + " --method milp --time-limit 2 --progress-every 0.3 --out ";
  // 2 s may end before the first incumbent on a slow (sanitizer) build: exit 1, no schedule.
  const CliRun r = run(solve + scratch("s.json").string());
  EXPECT_TRUE(r.status == 0 || r.status == 1) << r.output;
  EXPECT_THAT(r.output, ::testing::ContainsRegex(
                            "s  milp: (root LP and cuts|tree), incumbent [0-9.]+|none, bound"));
  EXPECT_THAT(r.output, HasSubstr("nodes"));
  // Each stage line and each incumbent names its stage.
  EXPECT_THAT(r.output, HasSubstr("milp: building the model (10 x 20)"));
  if (r.status == 0) {
    EXPECT_THAT(r.output, ::testing::ContainsRegex("s  milp: new incumbent [0-9.]+"));
  }
  const CliRun quiet = run(solve + scratch("q.json").string() + " --quiet");
  EXPECT_TRUE(quiet.status == 0 || quiet.status == 1) << quiet.output;
  EXPECT_THAT(quiet.output, ::testing::Not(HasSubstr("milp: incumbent")));
  EXPECT_THAT(quiet.output, ::testing::Not(HasSubstr("new incumbent")));
}

TEST(Cli, OneOptionRegistryForTheCliTheLibraryAndTheDocs) {
  // docs/options.md is `headstart help options`, so the docs cannot drift from the registry.
  const CliRun help = run("help options");
  ASSERT_EQ(help.status, 0);
  const std::string docs = headstart::readFile(kData + "/../../docs/options.md");
  EXPECT_EQ(help.output, docs) << "regenerate: build/headstart help options > docs/options.md";
  // Each registered range is the CLI's and the library's: one past the end is refused by
  // both, naming the option.
  for (const auto& [option, command] : std::vector<std::pair<std::string, std::string>>{
           {"agents", "generate --agents 501 --out -"},
           {"time-limit", "solve x.json --time-limit 0.001"},
           {"width", "render x.json --out y.png --width 100"},
           {"hidden", "train bc --expert e --out m.pt --hidden 513"}}) {
    const CliRun r = run(command);
    EXPECT_EQ(r.status, 2) << command << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("--" + option)) << command;
  }
  headstart::GeneratorParams p;
  p.numAgents = static_cast<int>(headstart::optionSpec("agents").max) + 1;
  EXPECT_THROW(p.validate(), headstart::InputError);
  p.numAgents = static_cast<int>(headstart::optionSpec("agents").max);
  EXPECT_NO_THROW(p.validate());
  try {
    headstart::requireInRange("hidden", 513, "model.pt");
    ADD_FAILURE() << "513 hidden accepted";
  } catch (const headstart::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("model.pt: hidden must be an integer in [4, 512], not 513"));
  }
  EXPECT_THROW(headstart::requireChoice("solver", "gurobi"), headstart::InputError);
  EXPECT_NO_THROW(headstart::requireChoice("solver", "glpk"));
  EXPECT_THROW(headstart::optionSpec("no-such-option"), std::out_of_range);
}

namespace {
// A 20 x 100 site (where the full MILP finds nothing within seconds), planned.
// What a shell script prints (standard output and error).
std::string shellOutput(const std::string& script) {
  FILE* pipe = popen((script + " 2>&1").c_str(), "r");
  std::string said;
  std::array<char, 256> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) said.append(buf.data(), n);
  pclose(pipe);
  return said;
}

fs::path largeSite() {
  const fs::path site = scratch("site-20x100.json");
  if (!fs::exists(site)) {
    const CliRun g = run("generate --agents 20 --tasks 100 --seed 930000 --out " + site.string());
    EXPECT_EQ(g.status, 0) << g.output;
  }
  return site;
}
}  // namespace

TEST(Cli, AKilledProofStillWritesTheHeadStartsSchedule) {
  // The proof's solver process is killed from outside while it runs (as the kernel's OOM
  // killer or a crash would end it): the pipeline still writes the schedule its head start
  // found, and says why the proof ended. The head start is one sub-MILP (--lns-iterations
  // 1), which leaves this site above its makespan lower bound (179.08 s against 177.77 s), so
  // that a proof runs on any machine: an LNS bounded by time alone reached the bound on a
  // fast one and no proof ran to be killed.
  const fs::path site = largeSite(), out = scratch("proof.json"), log = scratch("log.txt");
  const std::string script =
      std::string(HEADSTART_CLI) + " solve " + site.string() +
      " --method lns+milp --warm-start cedf --lns-iterations 1 --head-start-time 0.5 "
      "--time-limit 40 --out " +
      out.string() + " > " + log.string() +
      " 2>&1 & p=$!; c=; for i in $(seq 1 600); do c=$(pgrep -P $p | head -n 1); "
      "[ -n \"$c\" ] && break; sleep 0.05; done; sleep 0.5; [ -n \"$c\" ] && kill -9 $c; "
      "wait $p; echo \"rc=$?\"";
  FILE* pipe = popen(("sh -c '" + script + "'").c_str(), "r");
  std::string said;
  std::array<char, 256> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) said.append(buf.data(), n);
  pclose(pipe);
  const std::string output = fs::exists(log) ? headstart::readFile(log.string()) : "";
  ASSERT_THAT(said, HasSubstr("rc=0")) << output;
  ASSERT_TRUE(fs::exists(out)) << output;
  const nlohmann::json doc = nlohmann::json::parse(headstart::readFile(out.string()));
  EXPECT_EQ(doc.value("stop_reason", ""), "proof-failed") << output;
  EXPECT_THAT(doc.value("best_stage", ""), ::testing::AnyOf("start", "repair", "lns"));
  EXPECT_THAT(output, HasSubstr("the proof failed"));
  EXPECT_EQ(run("validate " + site.string() + " " + out.string()).status, 0);
}

// A signal while the proof's CBC process is busy (at 20 x 100, 0.5 s into a solve from the
// head start: its root LP and cuts, where CBC looks at no flag): the run ends within the
// grace that the engine gets after a signal (kInterruptGraceSeconds), writes the head start's
// schedule marked interrupted, and exits 128 + the signal. Two SIGINTs in a row (the natural
// reaction to a first that seems ignored) end it at once, and still write the schedule.
TEST(Cli, ASignalDuringTheProofEndsTheRunWithItsSchedule) {
  const fs::path site = largeSite();
  struct Case {
    std::string signals;
    int exit;
  };
  for (const Case& c : {Case{"TERM", 143}, Case{"INT INT", 130}, Case{"HUP", 129}}) {
    const std::string tag = c.signals.substr(0, c.signals.find(' ')) +
                            (c.signals.find(' ') != std::string::npos ? "2" : "");
    const fs::path out = scratch("signal-" + tag + ".json"),
                   log = scratch("signal-" + tag + ".log");
    const std::string script =
        std::string(HEADSTART_CLI) + " solve " + site.string() +
        " --method lns+milp --warm-start cedf --lns-iterations 1 --head-start-time 0.5 "
        "--time-limit 120 --out " +
        out.string() + " > " + log.string() +
        " 2>&1 & p=$!; c=; for i in $(seq 1 600); do c=$(pgrep -P $p | head -n 1); "
        "[ -n \"$c\" ] && break; sleep 0.05; done; sleep 0.5; t0=$(date +%s.%N); for s in " +
        c.signals +
        "; do kill -$s $p; sleep 0.05; done; wait $p; rc=$?; t1=$(date +%s.%N); "
        "echo \"rc=$rc took=$(awk \"BEGIN{print $t1 - $t0}\")\"";
    const std::string said = shellOutput(script);
    const std::string output = fs::exists(log) ? headstart::readFile(log.string()) : "";
    std::smatch m;
    const std::regex line("rc=(\\d+) took=([0-9.]+)");
    ASSERT_TRUE(std::regex_search(said, m, line)) << said << output;
    EXPECT_EQ(std::stoi(m[1]), c.exit) << c.signals << "\n" << output;
    // 1 s for the engine to stop, then the schedule's writing; generous for a loaded machine
    // (before: CBC's root LP ran on for 20 s or more, and a second SIGINT killed the process
    // with no file).
    EXPECT_LT(std::stod(m[2]), 10.0) << c.signals << "\n" << output;
    ASSERT_TRUE(fs::exists(out)) << c.signals << "\n" << output;
    const nlohmann::json doc = nlohmann::json::parse(headstart::readFile(out.string()));
    EXPECT_EQ(doc.value("status", ""), "interrupted") << c.signals;
    EXPECT_EQ(doc.value("stop_reason", ""), "interrupted") << c.signals;
    EXPECT_EQ(run("validate " + site.string() + " " + out.string()).status, 0) << c.signals;
  }
}

// A search killed outright (SIGKILL: the OOM killer, a dead MPI job) leaves the best schedule
// it had found: the schedule file is written as the search improves it (a checkpoint, marked
// so), whole, feasible and no worse than the first one written.
TEST(Cli, ASearchKilledOutrightLeavesItsBestSchedule) {
  // 50 x 500: far from its lower bound for longer than the seconds below on any machine.
  const fs::path site = scratch("50x500.json"), out = scratch("killed.json"),
                 first = scratch("first.json");
  ASSERT_EQ(run("generate --agents 50 --tasks 500 --seed 5 --out " + site.string()).status, 0);
  const std::string said =
      shellOutput(std::string(HEADSTART_CLI) + " solve " + site.string() +
                  " --method lns --time-limit 120 --out " + out.string() +
                  " > /dev/null 2>&1 & p=$!; for i in $(seq 1 1200); do [ -f " + out.string() +
                  " ] && break; sleep 0.05; done; cp " + out.string() + " " + first.string() +
                  "; sleep 2; kill -9 $p; wait $p; echo rc=$?");
  ASSERT_THAT(said, HasSubstr("rc=137")) << said;
  ASSERT_TRUE(fs::exists(first)) << said;
  const nlohmann::json a = nlohmann::json::parse(headstart::readFile(first.string()));
  const nlohmann::json b = nlohmann::json::parse(headstart::readFile(out.string()));
  EXPECT_EQ(b.at("stop_reason"), "checkpoint") << b.dump();
  EXPECT_EQ(b.at("status"), "feasible");
  EXPECT_TRUE(b.at("validation").at("feasible").get<bool>());
  EXPECT_LE(b.at("makespan").get<double>(), a.at("makespan").get<double>());
  EXPECT_EQ(run("validate " + site.string() + " " + out.string()).status, 0);
}

TEST(Cli, ATimeLimitEndsEveryMethodWithinItsGrace) {
  // --time-limit 2 on a 20 x 100 site: every registered method ends within the limit plus
  // its grace (1 s + 2%) and the program's start. The bound here is generous (a loaded
  // machine); docs/benchmarks.md ("The budget") holds the measured figures.
  const fs::path site = largeSite();
  for (const std::string& m : headstart::methodNames()) {
    const fs::path out = scratch(m + ".json");
    const auto t0 = std::chrono::steady_clock::now();
    const CliRun r =
        run("solve " + site.string() + " --method " + m + " --time-limit 2 --out " + out.string());
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LE(wall, 2.0 + headstart::budgetGraceSeconds(2.0) + 4.0) << m << "\n" << r.output;
    // A schedule or none (on a busy machine 2 s may leave repair too little), never a crash;
    // whether one is found at this size is the benchmark's question (docs/benchmarks.md).
    EXPECT_TRUE(r.status == 0 || r.status == 1) << m << "\n" << r.output;
  }
}

TEST(Cli, TheLargestSiteTheGeneratorMakesIsServedWithinItsBudget) {
  // 500 x 2000, the generator's defaults otherwise (issue 40: the default solve ran 97.7 s on
  // --time-limit 30 and wrote nothing; planning the site took 7 minutes). Every stage keeps
  // the budget: the learned rollout is given up, repair's insertions and descent stop on the
  // clock, and a schedule is written: feasible, or the least-late one found. The bound on the
  // wall time is the limit, its grace and the margin the test above allows a loaded machine.
  const fs::path site = scratch("500x2000.json"), out = scratch("500x2000-solved.json");
  ASSERT_EQ(run("generate --agents 500 --tasks 2000 --seed 1 --out " + site.string()).status, 0);
  const double limit = 20.0;
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = run("solve " + site.string() + " --time-limit 20 --out " + out.string());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LE(wall, limit + headstart::budgetGraceSeconds(limit) + 4.0) << r.output;
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.output;
  ASSERT_TRUE(fs::exists(out)) << r.output;
  const nlohmann::json s = nlohmann::json::parse(headstart::readFile(out.string()));
  const bool leastLate = s.value("least_late", false);
  EXPECT_TRUE(s.at("validation").at("feasible").get<bool>() || leastLate) << r.output;
  EXPECT_EQ(r.status == 0, !leastLate) << r.output;
  // Complete either way: every task on an agent.
  ASSERT_EQ(s.at("tasks").size(), 2000u);
  for (const auto& t : s.at("tasks")) ASSERT_TRUE(t.at("agent").is_string()) << t.dump();
}

TEST(Cli, OutputsNeverDestroyInputsHangOrLandInTheWrongFormat) {
  const std::string inst = kData + "/yard.json";
  const std::string folder = kData + "/../../examples/import/matrix";
  // import into one of its own input files: refused, the file intact.
  const fs::path copyDir = scratch("matrix");
  fs::create_directories(copyDir);
  for (const auto& e : fs::directory_iterator(folder))
    fs::copy_file(e.path(), copyDir / e.path().filename());
  const std::string before = headstart::readFile((copyDir / "travel.csv").string());
  const CliRun own =
      run("import " + copyDir.string() + " --out " + (copyDir / "travel.csv").string());
  EXPECT_EQ(own.status, 2) << own.output;
  EXPECT_THAT(own.output, HasSubstr("is one of the input files"));
  EXPECT_EQ(headstart::readFile((copyDir / "travel.csv").string()), before);
  // view writes HTML only to .html; bench's --out is a folder, never standard output.
  const CliRun png = run("view " + inst + " cedf --out " + scratch("x.png").string());
  EXPECT_EQ(png.status, 2) << png.output;
  EXPECT_FALSE(fs::exists(scratch("x.png")));
  const CliRun dash = run("bench --generate 1 --agents 2 --tasks 3 --out -");
  EXPECT_EQ(dash.status, 2) << dash.output;
  EXPECT_FALSE(fs::exists("-"));
  // render into a folder it may not write: exit 2 naming the file (root ignores modes, so a
  // path under a regular file stands in for it).
  const fs::path file = scratch("plain");
  headstart::writeFileAtomic(file.string(), "x");
  const CliRun ro = run("render " + inst + " --out " + (file / "site.png").string());
  EXPECT_EQ(ro.status, 2) << ro.output;
  EXPECT_THAT(ro.output, HasSubstr("cannot write"));
  // A dangling symlink is followed: the file is made where it points, the link stays.
  const fs::path target = scratch("made.png"), link = scratch("link.png");
  fs::create_symlink(target, link);
  ASSERT_EQ(run("render " + inst + " --out " + link.string()).status, 0);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(fs::is_regular_file(target));
  // A FIFO is written in place (render too), and one with no reader does not hang: SIGTERM
  // ends the wait.
  const fs::path fifo = scratch("pipe.png");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const CliRun read = run("render " + inst + " --out " + fifo.string() + " & cat " + fifo.string() +
                          " | wc -c; wait");
  EXPECT_EQ(read.status, 0) << read.output;
  EXPECT_TRUE(fs::is_fifo(fifo));
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun blocked = run("solve " + inst + " --method cedf --out " + fifo.string() +
                             " & p=$!; sleep 1; kill -TERM $p; wait $p; echo rc=$?");
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(waited, 20.0) << blocked.output;
  EXPECT_THAT(blocked.output, ::testing::ContainsRegex("rc=[1-9]")) << blocked.output;
  EXPECT_TRUE(fs::is_fifo(fifo));
  // Numbers past their type, and an objective a dispatcher does not have.
  const CliRun seed =
      run("generate --seed 18446744073709551616 --out " + scratch("s.json").string());
  EXPECT_EQ(seed.status, 2) << seed.output;
  EXPECT_THAT(seed.output, HasSubstr("out of range"));
  const CliRun obj = run("solve " + inst + " --method cedf --objective on-time --out " +
                         scratch("o.json").string());
  EXPECT_EQ(obj.status, 2) << obj.output;
  EXPECT_THAT(obj.output, HasSubstr("optimises no objective"));
}

// Outputs are checked before any work (issue 40): solve's --out naming a folder, or a path
// under a regular file, is exit 2 at once, with no search run (a 60 s auto budget would
// otherwise run first); bench's --out naming an existing file the same; a file named ".csv"
// gets the itinerary, as any name ending in .csv.
TEST(Cli, UnwritableOutputsAreRefusedBeforeAnyWork) {
  const std::string inst = kData + "/yard.json";
  const fs::path folder = scratch("a-folder");
  fs::create_directories(folder);
  const fs::path file = scratch("plain-file");
  headstart::writeFileAtomic(file.string(), "x");
  for (const std::string& out : {folder.string(), (file / "s.json").string()}) {
    const CliRun r = run("solve " + inst + " --method auto --time-limit 60 --out " + out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("--out " + out)) << r.output;
    EXPECT_THAT(r.output, ::testing::Not(HasSubstr(" s  start: ")))
        << "work ran first: " << r.output;
  }
  const CliRun bench = run("bench --generate 1 --agents 2 --tasks 3 --out " + file.string());
  EXPECT_EQ(bench.status, 2) << bench.output;
  EXPECT_THAT(bench.output, HasSubstr("is a file"));
  EXPECT_EQ(headstart::readFile(file.string()), "x");
  const fs::path dotCsv = scratch("csvdir") / ".csv";
  const CliRun csv = run("solve " + inst + " --method cedf --out " + dotCsv.string());
  ASSERT_EQ(csv.status, 0) << csv.output;
  const std::string text = headstart::readFile(dotCsv.string());
  EXPECT_NE(text.rfind("agent", 0), std::string::npos) << text.substr(0, 200);
  EXPECT_EQ(text.find('{'), std::string::npos) << "JSON, not the itinerary";
}

// A schedule a person can read: without --out, solve prints each agent's stops; --out FILE.csv
// writes them as CSV (the same stops as the schedule file's routes); another extension is
// refused before anything runs; `info` on a schedule file prints its summary and stops.
TEST(Cli, SchedulesAreReadableAsItinerariesAndCsv) {
  const std::string inst = kData + "/yard.json";
  const headstart::Instance yard = headstart::readInstance(inst);
  const CliRun shown = run("solve " + inst + " --method cedf");
  ASSERT_EQ(shown.status, 0) << shown.output;
  EXPECT_THAT(shown.output, HasSubstr("arrive"));
  for (int k = 0; k < yard.numTasks(); ++k) EXPECT_THAT(shown.output, HasSubstr(yard.task(k).id));
  EXPECT_THAT(shown.output, ::testing::Not(HasSubstr("wrote")));

  const auto json = scratch("cedf.json"), csv = scratch("cedf.csv");
  ASSERT_EQ(run("solve " + inst + " --method cedf --out " + json.string()).status, 0);
  const CliRun c = run("solve " + inst + " --method cedf --out " + csv.string());
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("wrote " + csv.string()));
  const std::string text = headstart::readFile(csv.string());
  EXPECT_EQ(text.rfind("agent,order,task,travel,arrival,wait,start,finish,", 0), 0u) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), yard.numTasks() + 1);
  const auto doc = nlohmann::json::parse(headstart::readFile(json.string()));
  // Each of the file's route stops is a line of the CSV: agent, order, task, travel.
  for (const auto& route : doc.at("routes")) {
    const auto& stops = route.at("stops");
    for (std::size_t n = 0; n < stops.size(); ++n)
      EXPECT_THAT(text, HasSubstr(fmt::format("{},{},{},{},", route.at("agent").get<std::string>(),
                                              n + 1, stops[n].at("task").get<std::string>(),
                                              stops[n].at("travel").get<double>())));
  }

  const CliRun bad = run("solve " + inst + " --method cedf --out " + scratch("s.txt").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.output, HasSubstr("\".txt\" is neither .json (the schedule file) nor .csv"));
  EXPECT_FALSE(fs::exists(scratch("s.txt")));

  const CliRun info = run("info " + json.string());
  ASSERT_EQ(info.status, 0) << info.output;
  EXPECT_THAT(info.output, HasSubstr("method       cedf"));
  EXPECT_THAT(info.output, HasSubstr(fmt::format("of {} tasks", yard.numTasks())));
  for (int k = 0; k < yard.numTasks(); ++k) EXPECT_THAT(info.output, HasSubstr(yard.task(k).id));
  const CliRun infoJson = run("info " + json.string() + " --json");
  ASSERT_EQ(infoJson.status, 0) << infoJson.output;
  EXPECT_EQ(nlohmann::json::parse(infoJson.output).at("itinerary").size(),
            static_cast<std::size_t>(yard.numTasks()));
  // A damaged schedule file names what it lacks.
  auto damaged = doc;
  damaged.erase("routes");
  const auto broken = scratch("broken.json");
  headstart::writeFileAtomic(broken.string(), damaged.dump());
  const CliRun b = run("info " + broken.string());
  EXPECT_EQ(b.status, 2);
  EXPECT_THAT(b.output, HasSubstr("routes"));
}

// Best effort from the door: tasks whose window is shorter than their fastest duration (a
// deadline typed wrong) are refused by a solve that must meet every deadline, with a word on
// --objective on-time; with it the instance is read, the tasks named, and the rest scheduled:
// those tasks late, every other as the MILP's on-time optimum has it (checked against the
// validator and against the same instance with the two tasks' windows widened).
TEST(Cli, TheOnTimeObjectiveSchedulesAroundTasksThatCanNeverBeOnTime) {
  const auto site = scratch("site.json"), shortened = scratch("short.json"),
             out = scratch("short-sched.json");
  ASSERT_EQ(run("generate --agents 4 --tasks 9 --seed 3 --out " + site.string()).status, 0);
  nlohmann::json doc = nlohmann::json::parse(headstart::readFile(site.string()));
  doc.erase("witness");
  std::vector<std::string> impossible;
  for (const int k : {2, 5}) {
    auto& t = doc["tasks"][k];
    t["deadline"] = t["release"].get<double>() + 1.0;
    impossible.push_back(t["id"].get<std::string>());
  }
  headstart::writeFileAtomic(shortened.string(), doc.dump());

  const CliRun refused = run("solve " + shortened.string() + " --method milp --time-limit 20");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_THAT(refused.output, HasSubstr("can never be on time"));
  EXPECT_THAT(refused.output, HasSubstr("solve --objective on-time"));

  const CliRun r = run("solve " + shortened.string() +
                       " --method milp --objective on-time --time-limit 60 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 of 9 tasks can never be on time"));
  for (const auto& id : impossible) EXPECT_THAT(r.output, HasSubstr(id + " (window 1.0 s"));
  const headstart::Instance inst = headstart::readInstance(shortened.string(), true);
  ASSERT_EQ(inst.neverOnTime(), (std::vector<int>{2, 5}));
  const auto file = headstart::readSchedule(out.string(), inst);
  const auto report = headstart::validateSchedule(inst, file.schedule);
  EXPECT_FALSE(report.tasks[2].feasible);
  EXPECT_FALSE(report.tasks[5].feasible);
  // Every task is scheduled, and the on-time count is what the output line says.
  for (const auto& t : file.schedule.tasks) EXPECT_GE(t.agent, 0);
  EXPECT_THAT(r.output, HasSubstr(fmt::format("{} of 9 tasks on time", report.numFeasible)));
  // The best effort loses no more than the two tasks: on the original instance the on-time
  // optimum has at most two more tasks on time.
  const CliRun full =
      run("solve " + site.string() + " --method milp --objective on-time --time-limit 60");
  ASSERT_EQ(full.status, 0) << full.output;
  const auto at = full.output.find(" of 9 tasks on time");
  ASSERT_NE(at, std::string::npos) << full.output;
  const int fullOnTime = std::stoi(full.output.substr(full.output.rfind('\n', at) + 1));
  EXPECT_GE(report.numFeasible, fullOnTime - 2);
  EXPECT_LE(report.numFeasible, fullOnTime);

  // validate reads such an instance as it is and reports the tasks late.
  const CliRun check = run("validate " + shortened.string() + " " + out.string());
  EXPECT_THAT(check.output, HasSubstr(impossible[0]));
}

// A tight 20 x 100 site (--family tight) of the kind on which repair, LNS and the MILP engines
// found no schedule in 30 s (issue 42): auto plans CP-SAT's start from its pruned model's size,
// schedules it, and ends at CP-SAT's rounded optimum (stop reason gap, its bound recorded as
// head_start.start_bound, never above the makespan). CP-SAT reached it in 0.5 s here; the
// budget's half is 30 s, so the verdict does not hang on the machine's speed.
TEST(Cli, AutoSchedulesATightSiteFromCpSatsStart) {
  if (const std::string why = headstart::cpsatUnavailable(); !why.empty())
    GTEST_SKIP() << "CP-SAT is not installed here (" << why << ")";
  const auto inst = scratch("tight.json"), out = scratch("tight-s.json");
  ASSERT_EQ(run("generate --family tight --agents 20 --tasks 100 --seed 34 --out " + inst.string())
                .status,
            0);
  const CliRun r = run("solve " + inst.string() + " --time-limit 60 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("CP-SAT's model has"));
  const auto doc = nlohmann::json::parse(headstart::readFile(out.string()));
  EXPECT_TRUE(doc.at("validation").at("feasible").get<bool>());
  EXPECT_EQ(doc.at("head_start").at("start").get<std::string>(), "cpsat");
  EXPECT_EQ(doc.at("stop_reason").get<std::string>(), "gap") << r.output;
  EXPECT_LE(doc.at("head_start").at("start_bound").get<double>(),
            doc.at("makespan").get<double>() + 1e-9);
  EXPECT_EQ(run("validate " + inst.string() + " " + out.string()).status, 0);
}

// A run that finds no feasible schedule writes the least-late one it reached (issue 42): one
// robot, 70 tasks at one place each taking 1 s, all due by 30 s (infeasible, though bound
// propagation sees each task fit alone, and repair never frees all 70 at once, so nothing is
// proven): `solve --method repair` exits 1, saying so, and the file holds every task placed,
// status and stop reason "no-solution", least_late true, the validator's verdict infeasible.
TEST(Cli, NoFeasibleScheduleWritesTheLeastLateOne) {
  nlohmann::json doc = {{"format", "headstart-import"}, {"version", 1}, {"name", "crowded"}};
  doc["agents"] = {{{"id", "A"}, {"start", "home"}}};
  for (int k = 0; k < 70; ++k)
    doc["tasks"].push_back({{"id", fmt::format("t{}", k)},
                            {"location", "yard"},
                            {"release", 0},
                            {"deadline", 30},
                            {"duration", 1}});
  doc["travel"] = {{"locations", {"home", "yard"}}, {"seconds", {{0, 1}, {1, 0}}}};
  const auto src = scratch("crowded-import.json"), inst = scratch("crowded.json"),
             out = scratch("crowded-s.json");
  headstart::writeFileAtomic(src.string(), doc.dump());
  ASSERT_EQ(run("import " + src.string() + " --out " + inst.string()).status, 0);
  const CliRun r =
      run("solve " + inst.string() +
          " --method repair --repair-restarts off --time-limit 10 --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the least-late schedule found"));
  ASSERT_TRUE(fs::exists(out)) << r.output;
  const auto s = nlohmann::json::parse(headstart::readFile(out.string()));
  EXPECT_EQ(s.at("status").get<std::string>(), "no-solution");
  EXPECT_EQ(s.at("stop_reason").get<std::string>(), "no-solution");
  EXPECT_TRUE(s.at("least_late").get<bool>());
  EXPECT_FALSE(s.at("validation").at("feasible").get<bool>());
  const auto line = lastResultLine(r.output);
  ASSERT_TRUE(line) << r.output;
  EXPECT_EQ(line->status, "no-solution");
  EXPECT_GT(line->late, 0);
  expectSameContract(s, *line, "least-late");
  // Every task placed; validate says infeasible (exit 1), not unreadable (2).
  EXPECT_EQ(run("validate " + inst.string() + " " + out.string()).status, 1);
}

// One result contract (issue 44): every method's schedule file has objective, bound and its
// kind, gap, status, stop reason, feasible and late tasks at its top level, and the CLI's
// last line says the same.
TEST(Cli, EveryMethodsFileAndLastLineSayTheSameResult) {
  const std::string inst = kData + "/yard.json";
  for (const std::string& m : headstart::methodNames()) {
    const fs::path out = scratch(m + ".json");
    const CliRun r =
        run("solve " + inst + " --method " + m + " --time-limit 20 --quiet --out " + out.string());
    ASSERT_TRUE(r.status == 0 || r.status == 1) << m << "\n" << r.output;
    const auto line = lastResultLine(r.output);
    ASSERT_TRUE(line) << m << "\n" << r.output;
    if (!fs::exists(out)) {
      EXPECT_TRUE(line->noSchedule) << m << "\n" << r.output;
      continue;
    }
    expectSameContract(nlohmann::json::parse(headstart::readFile(out.string())), *line, m);
  }
  // The total-completion objective names itself.
  const fs::path out = scratch("total.json");
  const CliRun r = run("solve " + inst + " --method milp --objective total-completion " +
                       "--time-limit 20 --quiet --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto line = lastResultLine(r.output);
  ASSERT_TRUE(line) << r.output;
  EXPECT_EQ(line->objectiveName, "total completion");
  const auto s = nlohmann::json::parse(headstart::readFile(out.string()));
  EXPECT_EQ(s.at("objective_kind"), "total-completion");
  expectSameContract(s, *line, "total-completion");
}

// A fleet imported in minutes is spoken of in minutes by solve's summary and its result
// line (issue 44, the user's units).
TEST(Cli, AnInstanceImportedInMinutesIsReportedInMinutes) {
  const std::string examples = HEADSTART_TEST_DATA "/../../examples/import";
  const auto inst = scratch("minutes.json"), out = scratch("minutes-s.json");
  const CliRun imported =
      run("import " + examples + "/matrix --time-unit min --out " + inst.string());
  ASSERT_EQ(imported.status, 0) << imported.output;
  const CliRun solved = run("solve " + inst.string() + " --method cedf --out " + out.string());
  ASSERT_EQ(solved.status, 0) << solved.output;
  const auto line = lastResultLine(solved.output);
  ASSERT_TRUE(line) << solved.output;
  EXPECT_EQ(line->unit, "min") << solved.output;
  EXPECT_THAT(solved.output, ::testing::Not(::testing::ContainsRegex("makespan [0-9.]+ s\\b")))
      << solved.output;
  const auto s = nlohmann::json::parse(headstart::readFile(out.string()));
  // The file stays in seconds (its format's unit); the line is the file's value in minutes.
  EXPECT_NEAR(s.at("objective").get<double>() / 60, *line->objective, 0.006);
}

// Numbers that look like minutes read as seconds (issue 44): every duration under a minute
// while the windows are hours wide is said, naming --time-unit min; not where the durations
// reach a minute, nor where the folder is read in minutes.
TEST(Cli, AFolderThatLooksLikeMinutesReadAsSecondsIsSaid) {
  const fs::path examples = HEADSTART_TEST_DATA "/../../examples/import/matrix";
  const fs::path dir = scratch("looks-like-minutes");
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(examples))
    if (e.path().filename() != "tasks.csv") fs::copy_file(e.path(), dir / e.path().filename());
  headstart::writeFileAtomic((dir / "tasks.csv").string(),
                             "id,location,release,deadline,duration:crane,duration:truck\n"
                             "lift-beams,bay-a,0,4000,50,\n"
                             "deliver-beams,bay-a,0,3000,,45\n"
                             "deliver-blocks,bay-b,30,5000,,40\n"
                             "lift-blocks,bay-b,0,7000,50,\n"
                             "clear-yard,yard,0,6000,35,30\n");
  const std::string warning = "if the numbers are minutes, import with --time-unit min";
  const CliRun seconds = run("import " + dir.string() + " --out " + scratch("s.json").string());
  ASSERT_EQ(seconds.status, 0) << seconds.output;
  EXPECT_THAT(seconds.output, HasSubstr(warning));
  EXPECT_THAT(seconds.output, HasSubstr("the longest 50 s"));
  const CliRun minutes =
      run("import " + dir.string() + " --time-unit min --out " + scratch("m.json").string());
  ASSERT_EQ(minutes.status, 0) << minutes.output;
  EXPECT_THAT(minutes.output, ::testing::Not(HasSubstr(warning)));
  const CliRun plain = run("import " + examples.string() + " --out " + scratch("p.json").string());
  ASSERT_EQ(plain.status, 0) << plain.output;
  EXPECT_THAT(plain.output, ::testing::Not(HasSubstr(warning)));
}

// --deterministic alone repeats a run (issue 44): a budget in work units (LNS sub-MILPs in
// proportion to the time limit, CP-SAT's deterministic time), so the same command gives the
// same schedule idle and with both cores busy, and the file says nothing was left to the
// clock. On a 20 x 100 site (auto: LNS) and a 10 x 20 one (auto: CP-SAT's start, HiGHS's
// proof). On a machine more than twice as slow as this one the clock still cuts the work
// budget: then the test checks that the file says so instead.
TEST(Cli, DeterministicAloneRepeatsTheScheduleIdleAndLoaded) {
  for (const auto& [agents, tasks] : {std::pair{20, 100}, std::pair{10, 20}}) {
    const fs::path inst = scratch(fmt::format("site{}.json", tasks));
    ASSERT_EQ(run(fmt::format("generate --agents {} --tasks {} --seed 7 --out {}", agents, tasks,
                              inst.string()))
                  .status,
              0);
    std::vector<nlohmann::json> files;
    for (const bool loaded : {false, true}) {
      std::vector<pid_t> busy;
      if (loaded)
        for (int n = 0; n < 2; ++n) {
          const pid_t p = fork();
          if (p == 0) {
            // At nice 19: both cores busy, yet the solve keeps its share whatever else
            // ctest runs beside it (a verdict that does not depend on the machine's load).
            execl("/bin/sh", "sh", "-c", "exec nice -n 19 yes > /dev/null",
                  static_cast<char*>(nullptr));
            _exit(127);
          }
          busy.push_back(p);
        }
      const fs::path out = scratch(fmt::format("det{}-{}.json", tasks, loaded));
      const CliRun r = run("solve " + inst.string() +
                           " --deterministic --time-limit 40 --quiet --out " + out.string());
      for (const pid_t p : busy) kill(p, SIGKILL), waitpid(p, nullptr, 0);
      ASSERT_EQ(r.status, 0) << r.output;
      files.push_back(nlohmann::json::parse(headstart::readFile(out.string())));
      const auto& rep = files.back().at("repeatable");
      EXPECT_TRUE(rep.at("deterministic").get<bool>());
      // A machine too slow for the work budget is cut by the clock, and the file must say
      // so, naming the clock; the verdict below then concerns only clock-free runs.
      if (rep.at("time_dependent").get<bool>()) {
        EXPECT_THAT(rep.at("why").dump(), ::testing::ContainsRegex("clock|time limit"))
            << rep.dump();
      }
    }
    if (!files[0].at("repeatable").at("time_dependent").get<bool>() &&
        !files[1].at("repeatable").at("time_dependent").get<bool>()) {
      EXPECT_EQ(files[0].at("tasks"), files[1].at("tasks")) << tasks << " tasks";
    }
  }
  // Without the flag, an LNS run says the clock decided it. (Its repair's sub-solves are capped
  // by seconds: under the sanitizers repair once found no schedule within 3 s, exit 1 with
  // the least-late file, which says the same of itself.)
  const fs::path out = scratch("free.json");
  const CliRun r = run("solve " + scratch("site100.json").string() +
                       " --method lns --time-limit 10 --quiet --out " + out.string());
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.output;
  const auto rep = nlohmann::json::parse(headstart::readFile(out.string())).at("repeatable");
  EXPECT_FALSE(rep.at("deterministic").get<bool>());
  if (r.status == 0) {
    EXPECT_TRUE(rep.at("time_dependent").get<bool>()) << rep.dump();
  }
}

// `explain` names the tasks in conflict (issue 42): three tasks only agent A can do, ten
// seconds each, all due by 25 s, beside four that fit anywhere: exactly those three, each
// needed; a feasible instance has nothing to explain (exit 1).
TEST(Cli, ExplainNamesTheTasksInConflict) {
  nlohmann::json doc = {{"format", "headstart-import"}, {"version", 1}, {"name", "clash"}};
  doc["agents"] = {{{"id", "A"}, {"type", "lift"}, {"start", "home"}},
                   {{"id", "B"}, {"type", "haul"}, {"start", "home"}}};
  for (int k = 1; k <= 7; ++k)
    doc["tasks"].push_back(
        {{"id", fmt::format("t{}", k)},
         {"location", "yard"},
         {"release", 0},
         {"deadline", k <= 3 ? 25 : 200},
         {"durations",
          {{"lift", 10}, {"haul", k <= 3 ? nlohmann::json(nullptr) : nlohmann::json(10)}}}});
  doc["order"] = {{{"before", "t4"}, {"after", "t5"}, {"wait", 3}}};
  doc["travel"] = {{"locations", {"home", "yard"}}, {"seconds", {{0, 1}, {1, 0}}}};
  const auto src = scratch("clash-doc.json"), inst = scratch("clash.json");
  headstart::writeFileAtomic(src.string(), doc.dump());
  ASSERT_EQ(run("import " + src.string() + " --out " + inst.string()).status, 0);
  const CliRun r = run("explain " + inst.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j.at("outcome"), "conflict");
  EXPECT_TRUE(j.at("minimal").get<bool>());
  std::vector<std::string> ids;
  for (const auto& t : j.at("tasks")) ids.push_back(t.at("id").get<std::string>());
  EXPECT_EQ(ids, (std::vector<std::string>{"t1", "t2", "t3"}));
  const CliRun text = run("explain " + inst.string());
  EXPECT_THAT(text.output, HasSubstr("these 3 tasks cannot all be done"));
  EXPECT_THAT(text.output, HasSubstr("by A"));
  const CliRun solved = run("solve " + inst.string() + " --method milp --time-limit 20");
  EXPECT_EQ(solved.status, 1) << solved.output;
  EXPECT_THAT(solved.output, HasSubstr("headstart explain"));
  const CliRun fine = run("explain " + kData + "/yard.json");
  EXPECT_EQ(fine.status, 1) << fine.output;
  EXPECT_THAT(fine.output, HasSubstr("nothing to explain"));
}

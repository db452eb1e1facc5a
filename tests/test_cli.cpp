// The `headstart` program end to end: exit statuses, messages, files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "headstart/core/files.hpp"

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
  for (const std::string cmd : {"", "generate", "plan", "render", "info", "demo"}) {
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
  const CliRun r = run("demo --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("picture:"));
  EXPECT_TRUE(fs::exists(dir / "site.png"));
}

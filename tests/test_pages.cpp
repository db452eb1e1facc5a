// The pages headstart writes (the interactive viewer, the bench report), loaded in a real
// browser: headless Chromium runs their scripts, and the tests read the DOM it dumps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "headstart/core/files.hpp"
#include "headstart/render/chart.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

struct Ran {
  int status;
  std::string output;
};

Ran shell(const std::string& cmd) {
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int raw = pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw), out};
}

Ran cli(const std::string& args) {
  return shell(std::string(HEADSTART_CLI) + " " + args);
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("headstart-pages-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir / name;
}

bool haveChromium() {
  return shell("command -v chromium").status == 0;
}

struct Page {
  std::string dom;      ///< the document after its scripts ran
  std::string console;  ///< what the page logged (errors included)
};

/// Loads a local page in headless Chromium. The exit status says nothing about the page
/// (0 for a page whose script threw), so callers judge by the DOM and the console.
Page load(const fs::path& page, const std::string& fragment = "") {
  static int n = 0;
  const fs::path dom = scratch("dom-" + std::to_string(n) + ".html"),
                 log = scratch("console-" + std::to_string(n) + ".txt"),
                 profile = scratch("profile-" + std::to_string(n++));
  const std::string url = "file://" + fs::absolute(page).string() + fragment;
  shell("timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir=" +
        profile.string() + " --enable-logging=stderr --v=0 --virtual-time-budget=5000 " +
        "--dump-dom '" + url + "' > " + dom.string() + " 2> " + log.string());
  return {fs::exists(dom) ? headstart::readFile(dom.string()) : "",
          fs::exists(log) ? headstart::readFile(log.string()) : ""};
}

// The value of attribute `name` of the first <tag ...> element ("" when absent). Plain string
// search: std::regex trips GCC 12's maybe-uninitialized warning under the sanitizers.
std::string attribute(const std::string& dom, const std::string& tag, const std::string& name) {
  const auto open = dom.find("<" + tag);
  if (open == std::string::npos) return "";
  const auto close = dom.find('>', open);
  const std::string element = dom.substr(open, close == std::string::npos ? close : close - open);
  const auto at = element.find(" " + name + "=\"");
  if (at == std::string::npos) return "";
  const auto begin = at + name.size() + 3;
  const auto end = element.find('"', begin);
  return end == std::string::npos ? "" : element.substr(begin, end - begin);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string consoleErrors(const std::string& console) {
  std::string out;
  std::size_t start = 0;
  while (start < console.size()) {
    const auto end = console.find('\n', start);
    const std::string line = console.substr(start, end == std::string::npos ? end : end - start);
    if (line.find("CONSOLE") != std::string::npos &&
        (line.find("Uncaught") != std::string::npos || line.find("Error") != std::string::npos))
      out += line + "\n";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

}  // namespace

TEST(Pages, TheViewerShowsEveryScheduleGivenInABrowser) {
  if (!haveChromium()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
  const fs::path inst = scratch("site.json"), milp = scratch("milp.json"),
                 bad = scratch("bad.json"), page = scratch("view.html");
  ASSERT_EQ(cli("generate --agents 4 --tasks 9 --seed 3 --out " + inst.string()).status, 0);
  ASSERT_EQ(cli("solve " + inst.string() + " --method milp --out " + milp.string()).status, 0);
  // An infeasible schedule: every task moved one hour later.
  nlohmann::json doc = nlohmann::json::parse(headstart::readFile(milp.string()));
  for (auto& t : doc["tasks"]) {
    t["start"] = t["start"].get<double>() + 3600;
    t["finish"] = t["finish"].get<double>() + 3600;
  }
  doc["method"] = "late";
  headstart::writeFileAtomic(bad.string(), doc.dump());
  const Ran r = cli("view " + inst.string() + " " + milp.string() + " cedf " + bad.string() +
                    " --out " + page.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("3 schedules"));

  const std::vector<std::string> labels = {"milp", "cedf", "late"};
  for (std::size_t n = 0; n < labels.size(); ++n) {
    const Page p = load(page, "#schedule=" + std::to_string(n) + "&t=25");
    ASSERT_FALSE(p.dom.empty()) << "chromium printed no DOM:\n" << p.console;
    EXPECT_EQ(consoleErrors(p.console), "");
    EXPECT_EQ(attribute(p.dom, "body", "data-error"), "");
    EXPECT_EQ(attribute(p.dom, "body", "data-ready"), "yes") << labels[n];
    EXPECT_EQ(attribute(p.dom, "body", "data-schedule"), labels[n]);
    EXPECT_THAT(p.dom, HasSubstr("<title>headstart view: site-3</title>"));
    // Every schedule in the table and the switch; this one's 9 tasks in its Gantt chart, 4
    // agents on the map and in the state list.
    EXPECT_EQ(count(p.dom, "<tr class=\"pick"), 3u);
    EXPECT_EQ(count(p.dom, "<option "), 3u);
    EXPECT_EQ(count(p.dom, "class=\"task-bar\""), 9u) << labels[n];
    EXPECT_EQ(count(p.dom, "<g class=\"agent\""), 4u);
    EXPECT_EQ(count(p.dom, "<li data-agent="), 4u);
    EXPECT_THAT(p.dom, HasSubstr("t = 25.0 s"));
    // The late schedule's violations are marked; the others have none.
    EXPECT_EQ(count(p.dom, "class=\"violation\"") > 0, labels[n] == "late") << labels[n];
    EXPECT_THAT(p.dom, HasSubstr(labels[n] == "late" ? "infeasible (9 of 9" : ": feasible"));
  }
  // At 25 s into the MILP's schedule some agent is on its way or at work; after an hour and
  // a half of the late one every agent is done.
  EXPECT_THAT(load(page, "#schedule=0&t=25").dom,
              ::testing::ContainsRegex("(travelling to|working on|waiting at) t"));

  // The test can fail: a page whose data is broken reports its error.
  std::string html = headstart::readFile(page.string());
  const auto at = html.find("\"schedules\":[");
  ASSERT_NE(at, std::string::npos);
  html.insert(at + 13, "{]");
  const fs::path broken = scratch("broken.html");
  headstart::writeFileAtomic(broken.string(), html);
  const Page b = load(broken);
  EXPECT_NE(attribute(b.dom, "body", "data-error"), "");
  EXPECT_EQ(attribute(b.dom, "body", "data-ready"), "");
  EXPECT_THAT(b.dom, HasSubstr("<title>headstart view: error</title>"));
}

TEST(Pages, TheViewerRefusesWhatItCannotShow) {
  const fs::path inst = scratch("site.json"), page = scratch("view.html");
  ASSERT_EQ(cli("generate --agents 3 --tasks 5 --seed 4 --out " + inst.string()).status, 0);
  const Ran missing = cli("view " + inst.string() + " no-such.json --out " + page.string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_THAT(missing.output, HasSubstr("no-such.json: no such schedule file"));
  const Ran other = cli("view " + inst.string() + " " + inst.string() + " --out " + inst.string());
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_FALSE(fs::exists(page));
  const Ran help = cli("view --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_THAT(help.output, HasSubstr("time slider"));
  // To standard output, with the data in the page.
  const Ran out = shell("{ " + std::string(HEADSTART_CLI) + " view " + inst.string() +
                        " edf --out - 2>/dev/null; }");
  EXPECT_EQ(out.status, 0);
  EXPECT_THAT(out.output, HasSubstr("\"format\":\"headstart-view\""));
  EXPECT_THAT(out.output, Not(HasSubstr("wrote -")));
}

TEST(Pages, TheBenchReportLoadsWholeInABrowser) {
  if (!haveChromium()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
  const fs::path out = scratch("bench");
  const Ran bench =
      cli("bench --generate 2 --agents 3 --tasks 6 --methods baseline,oracle,edf,cedf "
          "--time-limit 5 --quiet --out " +
          out.string());
  ASSERT_EQ(bench.status, 0) << bench.output;
  const std::string html = headstart::readFile((out / "report.html").string());
  const Page p = load(out / "report.html");
  ASSERT_FALSE(p.dom.empty()) << p.console;
  EXPECT_EQ(consoleErrors(p.console), "");
  EXPECT_EQ(attribute(p.dom, "body", "data-ready"), "yes");
  // Every picture the page shows loaded: the charts (time, score, primal gap), the site and
  // one Gantt chart per method with a start (oracle, edf, cedf).
  EXPECT_EQ(attribute(p.dom, "body", "data-broken-images"), "");
  EXPECT_EQ(attribute(p.dom, "body", "data-images"), std::to_string(count(html, "<img ")));
  EXPECT_EQ(count(html, "<img "), 7u);
  EXPECT_THAT(p.dom, HasSubstr("the cold solve proves 100% of its runs"));
  EXPECT_EQ(count(p.dom, "<a href=\"instances/site-"), 2u);  // the per-instance table
  EXPECT_EQ(count(p.dom, "<a href=\"oracle/site-"), 2u);
  for (const char* file : {"runs.jsonl", "summary.json", "view.html", "gap.svg"})
    EXPECT_TRUE(fs::exists(out / file)) << file;

  // The viewer it links to shows the three starts.
  const Page v = load(out / "view.html", "#schedule=2");
  EXPECT_EQ(attribute(v.dom, "body", "data-ready"), "yes");
  EXPECT_EQ(attribute(v.dom, "body", "data-schedule"), "cedf");
  EXPECT_EQ(count(v.dom, "<option "), 3u);

  // The test can fail: a missing picture is named.
  fs::remove(out / "gantt-edf.png");
  const Page broken = load(out / "report.html");
  EXPECT_EQ(attribute(broken.dom, "body", "data-broken-images"), "gantt-edf.png");
}

TEST(Pages, ThePaletteStaysDistinctPastTenColours) {
  // Agents and series past the tenth get golden-angle hues: no two of the first 30 colours are
  // alike (Euclidean distance in RGB), and the viewer's script uses the same rule.
  double closest = 1e9;
  int a = -1, b = -1;
  for (int i = 0; i < 30; ++i)
    for (int j = i + 1; j < 30; ++j) {
      const headstart::Rgb x = headstart::paletteColor(i), y = headstart::paletteColor(j);
      const double d = std::hypot(x.r - y.r, x.g - y.g, x.b - y.b);
      if (d < closest) closest = d, a = i, b = j;
    }
  EXPECT_GT(closest, 0.15) << "colours " << a << " and " << b;
  const headstart::Rgb c11 = headstart::paletteColor(11);
  for (double v : {c11.r, c11.g, c11.b}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
}

TEST(Pages, TheViewerDrawsWhateverTheNamesHoldInABrowser) {
  // A schedule label, a task id and the title holding what would end or restart a script
  // element ("<!--<script>" made the parser swallow the rest of the page): the page still
  // draws, and shows the names as text.
  if (!haveChromium()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
  const fs::path inst = scratch("site.json"), sched = scratch("cedf.json"),
                 page = scratch("view.html");
  ASSERT_EQ(cli("generate --agents 3 --tasks 6 --seed 5 --out " + inst.string()).status, 0);
  nlohmann::json site = nlohmann::json::parse(headstart::readFile(inst.string()));
  const std::string hostile = "<!--<script>x</script><!--";
  // Every mention of the first task's id (order constraints, planned paths) is renamed.
  const std::string old = "\"" + site["tasks"][0]["id"].get<std::string>() + "\"";
  std::string text = site.dump();
  for (auto at = text.find(old); at != std::string::npos; at = text.find(old, at + 1))
    text.replace(at, old.size(), nlohmann::json(hostile).dump());
  headstart::writeFileAtomic(inst.string(), text);
  ASSERT_EQ(cli("solve " + inst.string() + " --method cedf --out " + sched.string()).status, 0);
  nlohmann::json doc = nlohmann::json::parse(headstart::readFile(sched.string()));
  doc["method"] = "<!--<script>label";
  headstart::writeFileAtomic(sched.string(), doc.dump());
  const Ran r = cli("view " + inst.string() + " " + sched.string() +
                    " --title '</script><!--' --out " + page.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = headstart::readFile(page.string());
  const auto data = html.find("headstart-data");
  ASSERT_NE(data, std::string::npos);
  EXPECT_EQ(html.find("<!--<script>", data), std::string::npos) << "raw markup in the data";
  const Page p = load(page);
  ASSERT_FALSE(p.dom.empty()) << p.console;
  EXPECT_EQ(consoleErrors(p.console), "");
  EXPECT_EQ(attribute(p.dom, "body", "data-error"), "");
  EXPECT_EQ(attribute(p.dom, "body", "data-ready"), "yes");
  EXPECT_EQ(count(p.dom, "class=\"task-bar\""), 6u);
  EXPECT_THAT(p.dom, HasSubstr("&lt;!--&lt;script&gt;label"));
}

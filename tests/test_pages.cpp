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

#include <cairo.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <sstream>
#include <vector>

#include "headstart/core/files.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/render/chart.hpp"
#include "headstart/render/render.hpp"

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

// Every page is laid out in a window of this size (the screenshots' size too).
constexpr int kWindowWidth = 1400, kWindowHeight = 1000;
const std::string kWindow = "--window-size=" + std::to_string(kWindowWidth) + "," +
                            std::to_string(kWindowHeight) + " --hide-scrollbars";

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
        profile.string() + " --enable-logging=stderr --v=0 --virtual-time-budget=5000 " + kWindow +
        " --dump-dom '" + url + "' > " + dom.string() + " 2> " + log.string());
  return {fs::exists(dom) ? headstart::readFile(dom.string()) : "",
          fs::exists(log) ? headstart::readFile(log.string()) : ""};
}

// What Chromium shows of a page in the window (PNG), as Cairo reads it back: ARGB32 pixels.
struct Shot {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;  ///< row by row
  headstart::Rgb at(int x, int y) const {
    const std::uint32_t p = pixels[static_cast<std::size_t>(y) * width + x];
    return {((p >> 16) & 255) / 255.0, ((p >> 8) & 255) / 255.0, (p & 255) / 255.0};
  }
};

Shot screenshot(const fs::path& page, const fs::path& png) {
  const fs::path profile = scratch("profile-shot");
  shell("timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir=" +
        profile.string() + " --virtual-time-budget=5000 " + kWindow + " --screenshot=" +
        png.string() + " 'file://" + fs::absolute(page).string() + "' > /dev/null 2>&1");
  Shot shot;
  if (!fs::exists(png)) return shot;
  cairo_surface_t* image = cairo_image_surface_create_from_png(png.string().c_str());
  if (cairo_surface_status(image) == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(image);
    shot.width = cairo_image_surface_get_width(image);
    shot.height = cairo_image_surface_get_height(image);
    const int stride = cairo_image_surface_get_stride(image);
    const unsigned char* data = cairo_image_surface_get_data(image);
    for (int y = 0; y < shot.height; ++y)
      for (int x = 0; x < shot.width; ++x)
        shot.pixels.push_back(*reinterpret_cast<const std::uint32_t*>(
            data + static_cast<std::size_t>(y) * stride + 4 * x));
  }
  cairo_surface_destroy(image);
  return shot;
}

// Every value of attribute `name` in the document, in order.
std::vector<std::string> attributes(const std::string& dom, const std::string& name) {
  std::vector<std::string> out;
  const std::string key = " " + name + "=\"";
  for (auto at = dom.find(key); at != std::string::npos; at = dom.find(key, at + 1)) {
    const auto begin = at + key.size();
    out.push_back(dom.substr(begin, dom.find('"', begin) - begin));
  }
  return out;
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

  // Two instances say little: the headline says so.
  EXPECT_THAT(p.dom, HasSubstr("n = 2 instances: too few to rank"));

  // The test can fail: a missing picture is named.
  fs::remove(out / "gantt-edf.png");
  const Page broken = load(out / "report.html");
  EXPECT_EQ(attribute(broken.dom, "body", "data-broken-images"), "gantt-edf.png");

  // Ties are named: with edf's runs as fast as cedf's (the run file edited, the bench resumed
  // to rewrite the report), the headline names both; with edf at the limit, only cedf.
  const auto rewrite = [&](bool tie) {
    std::map<std::string, nlohmann::json> cedf;
    std::vector<nlohmann::json> lines;
    std::istringstream in(headstart::readFile((out / "runs.jsonl").string()));
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
    auto key = [](const nlohmann::json& r) {
      return r.at("instance").get<std::string>() + "/" + std::to_string(r.at("seed").get<int>());
    };
    for (const auto& r : lines)
      if (r.at("method") == "cedf") cedf[key(r)] = r;
    std::string text;
    for (auto& r : lines) {
      if (r.at("method") == "edf")
        for (const char* f : {"seconds", "seconds_to_proof"})
          r[f] = tie ? cedf.at(key(r)).at(f).get<double>() : 4.9;
      text += r.dump() + "\n";
    }
    headstart::writeFileAtomic((out / "runs.jsonl").string(), text);
    const Ran again =
        cli("bench --generate 2 --agents 3 --tasks 6 --methods baseline,oracle,edf,cedf "
            "--time-limit 5 --quiet --out " +
            out.string());
    EXPECT_EQ(again.status, 0) << again.output;
    return load(out / "report.html").dom;
  };
  const std::string tied = rewrite(true);
  EXPECT_THAT(tied, HasSubstr("tie within 2% of each other's median"));
  EXPECT_THAT(tied, ::testing::ContainsRegex(
                        "<strong>(cedf|edf)</strong> [0-9.]+x, <strong>(cedf|edf)</strong>"));
  const std::string apart = rewrite(false);
  EXPECT_THAT(apart, Not(HasSubstr("tie within 2%")));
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

namespace {

// A fleet as spreadsheets give it: 12 agents (the palette's olive and pale hues among their
// colours), a matrix of travel times, clock times from 08:00, tasks 1 and 2 at one place, and
// task 3 of two seconds among tasks of ten minutes.
fs::path fleetFolder() {
  const fs::path dir = scratch("fleet");
  fs::create_directories(dir);
  std::string agents = "id,type,speed,start\n";
  for (int i = 1; i <= 12; ++i) agents += fmt::format("a{},x,1,L0\n", i);
  std::string tasks = "id,location,release,deadline,duration\n";
  for (int k = 1; k <= 14; ++k)
    tasks += fmt::format("t{},L{},08:00,12:00,{}\n", k, k <= 2 ? 1 : k % 4 + 2,
                         k == 3 ? "0:00:02" : "0:10:00");
  std::string travel = "from,L0,L1,L2,L3,L4,L5\n";
  for (int i = 0; i < 6; ++i) {
    travel += fmt::format("L{}", i);
    for (int j = 0; j < 6; ++j)
      travel += fmt::format(",{}", i == j ? 0 : 30 + 60 * std::abs(i - j));
    travel += "\n";
  }
  headstart::writeFileAtomic((dir / "agents.csv").string(), agents);
  headstart::writeFileAtomic((dir / "tasks.csv").string(), tasks);
  headstart::writeFileAtomic((dir / "travel.csv").string(), travel);
  return dir;
}

// The y attribute of the map's label of task `id`.
std::string taskLabelY(const std::string& dom, const std::string& id) {
  const auto at = dom.find("class=\"task-label\">" + id + "</text>");
  if (at == std::string::npos) return "";
  const auto open = dom.rfind("<text", at);
  return attribute(dom.substr(open), "text", "y");
}

headstart::Rgb cssColor(const std::string& style) {  // "color: rgb(12, 34, 56);"
  const auto at = style.find("rgb(");
  if (at == std::string::npos) return {1, 1, 1};
  std::istringstream in(style.substr(at + 4));
  int r = 0, g = 0, b = 0;
  char comma = 0;
  in >> r >> comma >> g >> comma >> b;
  return {r / 255.0, g / 255.0, b / 255.0};
}

}  // namespace

TEST(Pages, TheViewerIsReadableInABrowser) {
  if (!haveChromium()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
  const fs::path inst = scratch("fleet.json"), page = scratch("view.html");
  ASSERT_EQ(cli("import " + fleetFolder().string() + " --out " + inst.string()).status, 0);
  const Ran r = cli("view " + inst.string() + " cedf --out " + page.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Page p = load(page);
  ASSERT_FALSE(p.dom.empty()) << p.console;
  EXPECT_EQ(consoleErrors(p.console), "");
  ASSERT_EQ(attribute(p.dom, "body", "data-ready"), "yes");

  // A layout made from travel times says so, and shows no metres; times are clock times.
  EXPECT_THAT(p.dom, HasSubstr("a layout from your travel times (not to scale)"));
  EXPECT_THAT(p.dom, Not(HasSubstr("m x 100 m")));
  EXPECT_THAT(p.dom, HasSubstr(">clock time</text>"));
  EXPECT_THAT(p.dom, HasSubstr(">08:00</text>"));

  // The Gantt chart spans the window, its text at its true size.
  const double window = std::stod(attribute(p.dom, "body", "data-window-width"));
  EXPECT_EQ(window, kWindowWidth);
  EXPECT_GE(std::stod(attribute(p.dom, "body", "data-gantt-width")), 0.8 * window);
  EXPECT_GE(std::stod(attribute(p.dom, "body", "data-gantt-text-px")), 11.0);
  // Every box has its label inside, beside it or on hover; the two-second box's is not inside.
  const auto places = attributes(p.dom, "data-label");
  EXPECT_EQ(places.size(), 14u);
  for (const auto& place : places)
    EXPECT_TRUE(place == "inside" || place == "beside" || place == "hover") << place;
  EXPECT_GT(count(p.dom, "data-label=\"inside\""), 0u);
  // Tasks 1 and 2 share a place: their labels are stacked, not printed over each other.
  const std::string y1 = taskLabelY(p.dom, "t1"), y2 = taskLabelY(p.dom, "t2");
  ASSERT_FALSE(y1.empty());
  ASSERT_FALSE(y2.empty());
  EXPECT_GT(std::abs(std::stod(y1) - std::stod(y2)), 1.0);

  // Each agent's state is written in its colour darkened to read on white: above 4.5:1 as
  // the page says it, and above 3:1 on the screen (the darkest pixel of its line in a
  // screenshot). Undarkened, the palette's olive (agent 9) and its pale hues are below 3:1.
  const headstart::Rgb white{1, 1, 1};
  EXPECT_LT(headstart::contrastRatio(headstart::paletteColor(8), white), 3.0);
  EXPECT_LT(headstart::contrastRatio(headstart::paletteColor(11), white), 3.0);
  const auto styles = attributes(p.dom, "style");
  const auto rects = attributes(p.dom, "data-rect");
  ASSERT_EQ(rects.size(), 12u);
  int stated = 0;
  for (const auto& st : styles)
    if (st.find("color: rgb(") == 0) {
      ++stated;
      EXPECT_GE(headstart::contrastRatio(cssColor(st), white), 4.4) << st;
    }
  EXPECT_EQ(stated, 12);
  const Shot shot = screenshot(page, scratch("view.png"));
  ASSERT_EQ(shot.width, kWindowWidth);
  ASSERT_EQ(shot.height, kWindowHeight);
  for (const auto& rect : rects) {
    int x = 0, y = 0, w = 0, h = 0;
    char comma = 0;
    std::istringstream(rect) >> x >> comma >> y >> comma >> w >> comma >> h;
    ASSERT_GT(w, 0);
    double darkest = 1;  // the most contrast any pixel of the line has against white
    for (int yy = std::max(0, y); yy < std::min(shot.height, y + h); ++yy)
      for (int xx = std::max(0, x); xx < std::min(shot.width, x + w); ++xx)
        darkest = std::max(darkest, headstart::contrastRatio(shot.at(xx, yy), white));
    EXPECT_GT(darkest, 3.0) << "the state line at " << rect;
  }
}

TEST(Pages, TheGanttChartOfAPictureLabelsEveryBoxOrListsIt) {
  // Not a page, but the same promise for pictures: a label inside the box, beside it or in the
  // list under the chart, never lost; narrow pictures list more.
  const fs::path inst = scratch("site.json"), sched = scratch("cedf.json");
  ASSERT_EQ(cli("generate --agents 4 --tasks 12 --seed 8 --out " + inst.string()).status, 0);
  ASSERT_EQ(cli("solve " + inst.string() + " --method cedf --out " + sched.string()).status, 0);
  const headstart::Instance instance = headstart::readInstance(inst.string());
  headstart::Schedule schedule = headstart::readSchedule(sched.string(), instance).schedule;
  schedule.tasks[0].finish = schedule.tasks[0].start + 0.5;  // a box too narrow for its id
  headstart::RenderOptions options;
  options.schedule = &schedule;
  std::size_t listedWide = 0;
  for (const int width : {1100, 300}) {
    options.widthPixels = width;
    const auto plan = headstart::ganttLabelPlan(instance, options);
    ASSERT_EQ(plan.place.size(), 12u);
    EXPECT_NE(plan.place[0], headstart::GanttLabelPlace::Inside) << width;
    std::string listed;
    for (const auto& line : plan.listLines) listed += line + "\n";
    std::size_t n = 0;
    for (int k = 0; k < 12; ++k)
      if (plan.place[k] == headstart::GanttLabelPlace::Listed) {
        ++n;
        EXPECT_THAT(listed, HasSubstr(instance.task(k).id + " (")) << width;
      }
    EXPECT_EQ(plan.listLines.empty(), n == 0);
    if (width == 1100)
      listedWide = n;
    else
      EXPECT_GT(n, listedWide) << "a narrower picture lists more";
  }
  // The picture draws with its list (a taller chart than without one).
  options.widthPixels = 300;
  EXPECT_NO_THROW(headstart::renderInstance(instance, scratch("narrow.png").string(), options));
}

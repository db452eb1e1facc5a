#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "headstart/bench/bench.hpp"
#include "headstart/core/files.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/render/chart.hpp"
#include "headstart/render/render.hpp"
#include "headstart/render/viewer.hpp"
#include "headstart/schedule/validator.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string escape(const std::string& s) {
  return escapeHtml(s);
}

std::string rowLabel(const json& r, bool severalFormulations) {
  std::string m = r.at("method");
  return severalFormulations ? m + " (" + r.at("formulation").get<std::string>() + ")" : m;
}

double numberOr(const json& v, double otherwise = NAN) {
  return v.is_number() ? v.get<double>() : otherwise;
}

// Bars of `value` with whiskers from `low` to `high`, one series per formulation.
BarChart chartOf(const json& summary, const std::string& title, const std::string& yLabel,
                 const char* value, const char* low, const char* high) {
  BarChart chart;
  chart.title = title;
  chart.yLabel = yLabel;
  std::map<std::string, std::map<std::string, std::array<double, 3>>> byFormulation;
  for (const json& r : summary.at("rows")) {
    const std::string m = r.at("method"), f = r.at("formulation");
    if (!r.value(value, json()).is_number()) continue;
    if (std::find(chart.categories.begin(), chart.categories.end(), m) == chart.categories.end())
      chart.categories.push_back(m);
    byFormulation[f][m] = {numberOr(r.at(value)), numberOr(r.value(low, json())),
                           numberOr(r.value(high, json()))};
  }
  for (const auto& [f, values] : byFormulation) {
    BarSeries s;
    s.name = f + " formulation";
    for (const auto& c : chart.categories) {
      auto it = values.find(c);
      s.value.push_back(it == values.end() ? NAN : it->second[0]);
      s.low.push_back(it == values.end() ? NAN : it->second[1]);
      s.high.push_back(it == values.end() ? NAN : it->second[2]);
    }
    chart.series.push_back(std::move(s));
  }
  return chart;
}

constexpr int kFewInstances = 5;

// The result in one sentence per formulation: which start wins, by how much, against the cold
// solve and the oracle.
std::string headline(const json& summary) {
  std::map<std::string, std::vector<const json*>> byFormulation;
  for (const json& r : summary.at("rows"))
    byFormulation[r.at("formulation").get<std::string>()].push_back(&r);
  std::string out;
  for (const auto& [f, rows] : byFormulation) {
    const json* cold = nullptr;
    const json* oracle = nullptr;
    const json* best = nullptr;
    for (const json* r : rows) {
      const std::string m = r->at("method");
      if (m == "baseline")
        cold = r;
      else if (m == "oracle")
        oracle = r;
      else if (r->at("ratio_to_baseline_median").is_number() &&
               (!best || r->at("ratio_to_baseline_median").get<double>() <
                             best->at("ratio_to_baseline_median").get<double>()))
        best = r;
    }
    if (!cold) {
      out += fmt::format(
          "<p class=\"headline\">{} formulation: no cold (baseline) runs, so no "
          "ratios; see the table.</p>\n",
          escape(f));
      continue;
    }
    std::string sentence = fmt::format(
        "{} formulation: the cold solve proves {:.0f}% of its runs, median time to proof {:.2f} "
        "s (unproven runs count at the limit). ",
        escape(f), 100 * cold->at("proven_share").get<double>(),
        cold->at("median_seconds").get<double>());
    if (best) {
      const double ratio = best->at("ratio_to_baseline_median").get<double>();
      // Starts within 2% of the best's median ratio tie with it: named together, not one
      // picked by the order of the rows.
      std::vector<const json*> tied;
      for (const json* r : rows) {
        const std::string m = r->at("method");
        if (r != best && m != "baseline" && m != "oracle" &&
            r->at("ratio_to_baseline_median").is_number() &&
            r->at("ratio_to_baseline_median").get<double>() <= ratio * 1.02 + 1e-12)
          tied.push_back(r);
      }
      std::string tie;
      for (const json* r : tied)
        tie +=
            fmt::format(", <strong>{}</strong> {:.2f}x", escape(r->at("method").get<std::string>()),
                        r->at("ratio_to_baseline_median").get<double>());
      if (!tied.empty())
        sentence +=
            fmt::format("{} starts tie within 2% of each other's median: ",
                        ratio < 1 ? "The best" : "No start beats the cold solve; the best") +
            fmt::format("<strong>{}</strong> {:.2f}x{}. ",
                        escape(best->at("method").get<std::string>()), ratio, tie);
      sentence += fmt::format(
          "{} <strong>{}</strong>: {:.2f}x the cold solve's time on the median (interquartile "
          "range {:.2f} to {:.2f} over instance and seed), proving {:.0f}% of its runs",
          !tied.empty() ? "The first of them is"
          : ratio < 1   ? "The best start is"
                        : "No start beats the cold solve; the best is",
          escape(best->at("method").get<std::string>()), ratio,
          numberOr(best->at("ratio_to_baseline_q25")), numberOr(best->at("ratio_to_baseline_q75")),
          100 * best->at("proven_share").get<double>());
      if (best->at("ratio_to_oracle_median").is_number())
        sentence +=
            fmt::format(", {:.2f}x the oracle's", best->at("ratio_to_oracle_median").get<double>());
      sentence += ". ";
    }
    if (oracle && oracle->at("ratio_to_baseline_median").is_number())
      sentence += fmt::format(
          "The oracle start (the best known solution, what no start can beat) gives {:.2f}x.",
          oracle->at("ratio_to_baseline_median").get<double>());
    // Below five instances a ranking says little: the headline says so.
    const int instances = summary.value("instances", 0);
    if (instances > 0 && instances < kFewInstances)
      sentence += fmt::format(
          " <strong class=\"few\">n = {} instance{}: too few to rank</strong> (a ranking wants "
          "{} or more).",
          instances, instances == 1 ? "" : "s", kFewInstances);
    out += "<p class=\"headline\">" + sentence + "</p>\n";  // names escaped above
  }
  return out;
}

std::string relativeLink(const fs::path& target, const fs::path& dir) {
  std::error_code ec;
  const fs::path rel = fs::relative(target, dir, ec);
  return ec || rel.empty() ? fs::absolute(target).string() : rel.generic_string();
}

}  // namespace

namespace {

// Instances a bench skipped for want of a reference solution (bench.cpp records them in
// OUT/oracle/NAME.none.json), by name.
json skippedInstances(const fs::path& dir) {
  json skipped = json::array();
  if (fs::is_directory(dir / "oracle"))
    for (const auto& e : fs::directory_iterator(dir / "oracle")) {
      const std::string name = e.path().filename().string();
      const std::string suffix = ".none.json";
      if (name.size() <= suffix.size() ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      skipped.push_back({{"instance", name.substr(0, name.size() - suffix.size())},
                         {"status", readNoReferenceStatus(e.path().string())}});
    }
  std::sort(skipped.begin(), skipped.end(), [](const json& a, const json& b) {
    return a.at("instance").get<std::string>() < b.at("instance").get<std::string>();
  });
  return skipped;
}

// The charts: time to proof, the starts' quality score, the primal gap over time (SVG and
// PNG); which of the optional ones were drawn.
struct Charts {
  bool score = false, gap = false;
};
Charts writeCharts(const json& summary, bool several, const fs::path& dir) {
  const BarChart time = chartOf(summary, "Time to proof per method (censored at the limit)",
                                "seconds", "median_seconds", "q25_seconds", "q75_seconds");
  const BarChart score =
      chartOf(summary, "Quality score of each method's start (eq. 1, raw)", "score (0 .. |T|+1)",
              "median_start_score", "q25_start_score", "q75_start_score");
  LineChart gap;
  gap.title = "Primal gap to the best known solution over time";
  gap.xLabel = "seconds since the run began (log scale)";
  gap.yLabel = "primal gap (1 = no incumbent)";
  gap.logX = true;
  gap.yMin = 0;
  gap.yMax = 1;
  for (const json& r : summary.at("rows")) {
    const json& c = r.value("primal_gap_curve", json());
    if (!c.is_object()) continue;
    LineSeries s;
    s.name = rowLabel(r, several);
    s.x = c.at("seconds").get<std::vector<double>>();
    s.y = c.at("median").get<std::vector<double>>();
    s.low = c.at("q25").get<std::vector<double>>();
    s.high = c.at("q75").get<std::vector<double>>();
    s.onTop = r.at("method") == "baseline";  // the cold solve, which every start is measured by
    gap.series.push_back(std::move(s));
  }
  for (const char* ext : {".svg", ".png"}) {
    renderBarChart(time, (dir / (std::string("time") + ext)).string());
    if (!score.categories.empty())
      renderBarChart(score, (dir / (std::string("score") + ext)).string());
    if (!gap.series.empty()) renderLineChart(gap, (dir / (std::string("gap") + ext)).string());
  }

  return {!score.categories.empty(), !gap.series.empty()};
}

// One instance: its site, each method's schedule on it as a Gantt chart, and all of them in
// the interactive viewer.
struct ExampleStarts {
  std::string instanceName;
  std::vector<std::pair<std::string, std::string>> gantts;  // (method, picture)
  bool viewer = false;
};
ExampleStarts drawExampleStarts(const fs::path& dir, const std::string& exampleInstancePath,
                                const std::vector<BenchMethod>& methods,
                                const std::map<std::string, std::string>& models) {
  const Instance inst = readInstance(exampleInstancePath);
  RenderOptions siteOptions;
  siteOptions.widthPixels = 900;
  renderInstance(inst, (dir / "site.png").string(), siteOptions);
  ExampleStarts out;
  out.instanceName = inst.name();
  std::vector<ViewedSchedule> viewed;
  std::set<std::string> drawn;
  for (const BenchMethod& m : methods) {
    if (drawn.count(m.name) || m.start == BenchStart::Cold) continue;
    drawn.insert(m.name);
    Schedule s;
    if (m.start == BenchStart::Oracle) {
      const fs::path ref =
          dir / "oracle" / (fs::path(exampleInstancePath).stem().string() + ".json");
      if (!fs::exists(ref)) continue;
      s = readSchedule(ref.string(), inst).schedule;
    } else if (const auto info = findMethod(m.name);
               info && info->kind == MethodKind::Constructive) {
      s = constructivePolicy(m.name, models.count(m.name) ? models.at(m.name) : "")->schedule(inst);
    } else {
      continue;
    }
    RenderOptions ro;
    ro.schedule = &s;
    ro.method = m.name;
    ro.ganttOnly = true;
    ro.widthPixels = 900;
    const std::string pic = "gantt-" + m.name + ".png";
    renderInstance(inst, (dir / pic).string(), ro);
    out.gantts.emplace_back(m.name, pic);
    viewed.push_back({m.name, std::move(s)});
  }
  out.viewer = !viewed.empty();
  if (out.viewer)
    writeFileAtomic((dir / "view.html").string(),
                    viewerPage(inst, viewed, inst.name() + ": the starts of the bench's methods"));
  return out;
}

// A number in a table cell, or "-".
std::string numberCell(const json& v, const char* f) {
  return v.is_number() ? fmt::format(fmt::runtime(f), v.get<double>()) : std::string("-");
}

// The summary table, a row per formulation and method.
std::string summaryTable(const json& summary) {
  const auto num = numberCell;
  std::string html =
      "<h2>Summary</h2>\n<table><tr><th class=\"l\">formulation</th><th class=\"l\">method</th>"
      "<th>runs</th><th>proven</th><th>median time to proof (s)</th><th>IQR (s)</th><th>median "
      "nodes</th><th>time / baseline (median)</th><th>IQR</th><th>time / oracle (median)</th>"
      "<th>primal integral (mean)</th><th>start accepted</th><th>start score (median)</th>"
      "<th>final score (mean)</th><th>feasible</th><th>gap to its bound (median)</th><th "
      "class=\"l\">bounds (runs)</th></tr>\n";
  for (const json& r : summary.at("rows")) {
    const auto result = resultColumns(r);
    html += fmt::format(
        "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{:.0f}%</td><td>{}</td>"
        "<td>{} - {}</td><td>{}</td><td>{}</td><td>{} - {}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n",
        escape(r.at("formulation")), escape(r.at("method")), r.at("runs").get<int>(),
        100 * r.at("proven_share").get<double>(), num(r.at("median_seconds"), "{:.2f}"),
        num(r.value("q25_seconds", json()), "{:.2f}"),
        num(r.value("q75_seconds", json()), "{:.2f}"), num(r.at("median_nodes"), "{:.0f}"),
        num(r.at("ratio_to_baseline_median"), "{:.2f}"),
        num(r.at("ratio_to_baseline_q25"), "{:.2f}"), num(r.at("ratio_to_baseline_q75"), "{:.2f}"),
        num(r.at("ratio_to_oracle_median"), "{:.2f}"), num(r.at("mean_primal_integral"), "{:.2f}"),
        r.at("start_accepted_share").is_number()
            ? fmt::format("{:.0f}%", 100 * r.at("start_accepted_share").get<double>())
            : "-",
        num(r.value("median_start_score", json()), "{:.2f}"),
        num(r.at("mean_final_score"), "{:.2f}"), result[0], result[1], escape(result[2]));
  }
  html += "</table>\n";
  return html;
}

// The primal gap at fixed times (a table) and over time (the chart, when drawn).
std::string primalGapSection(const json& summary, bool gapChart) {
  const auto num = numberCell;
  const auto& rows = summary.at("rows");
  std::string html;
  if (!rows.empty() && !rows.front().value("mean_primal_gap_at", json::object()).empty()) {
    const std::vector<std::string> times = primalGapTimes(summary);
    html +=
        "<h2>Primal gap</h2>\n<p>Mean primal gap to the best known solution at fixed times "
        "(1 = no incumbent yet).</p>\n<table><tr><th class=\"l\">formulation</th><th "
        "class=\"l\">method</th>";
    for (const auto& t : times) html += "<th>" + escape(t) + " s</th>";
    html += "</tr>\n";
    for (const json& r : rows) {
      html += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\">{}</td>",
                          escape(r.at("formulation")), escape(r.at("method")));
      for (const auto& t : times)
        html += "<td>" + num(r.at("mean_primal_gap_at").value(t, json()), "{:.3f}") + "</td>";
      html += "</tr>\n";
    }
    html += "</table>\n";
  }
  if (gapChart)
    html +=
        "<p>Median primal gap over time per method (band: interquartile range over the runs "
        "that kept their incumbents).</p>\n<img src=\"gap.svg\" alt=\"primal gap over time\">\n";

  return html;
}

// Per instance: each method's median time to proof, the fastest in bold; the skipped ones.
std::string perInstanceTable(const json& summary, bool several,
                             const std::vector<std::string>& instancePaths, const fs::path& dir) {
  const auto num = numberCell;
  const auto& rows = summary.at("rows");
  std::vector<std::string> methodNames;
  for (const json& r : rows)
    if (std::find(methodNames.begin(), methodNames.end(), r.at("method").get<std::string>()) ==
        methodNames.end())
      methodNames.push_back(r.at("method"));
  std::map<std::string, std::string> instanceFiles;
  for (const auto& p : instancePaths) instanceFiles[fs::path(p).stem().string()] = p;
  std::string html =
      "<h2>Per instance</h2>\n<p>Median time to proof over the seeds (s; unproven at the "
      "limit); the fastest in bold.</p>\n<table><tr><th class=\"l\">instance</th>";
  if (several) html += "<th class=\"l\">formulation</th>";
  html += "<th>best known</th><th class=\"l\">reference</th>";
  for (const auto& m : methodNames) html += "<th>" + escape(m) + "</th>";
  html += "</tr>\n";
  for (const json& row : summary.at("per_instance")) {
    const std::string name = row.at("instance");
    const auto file = instanceFiles.find(name);
    html += "<tr><td class=\"l\">" +
            (file != instanceFiles.end() ? "<a href=\"" + escape(relativeLink(file->second, dir)) +
                                               "\">" + escape(name) + "</a>"
                                         : escape(name)) +
            "</td>";
    if (several) html += "<td class=\"l\">" + escape(row.at("formulation")) + "</td>";
    html += "<td>" + num(row.at("best_known"), "{:.2f}") + "</td>";
    const fs::path ref = dir / "oracle" / (name + ".json");
    html += "<td class=\"l\">" +
            (fs::exists(ref) ? "<a href=\"oracle/" + escape(name) + ".json\">schedule</a>"
                             : std::string("-")) +
            "</td>";
    double fastest = INFINITY;
    for (const auto& [m, v] : row.at("median_seconds").items())
      fastest = std::min(fastest, v.get<double>());
    for (const auto& m : methodNames) {
      const json v = row.at("median_seconds").value(m, json());
      const bool best = v.is_number() && v.get<double>() <= fastest + 1e-12;
      html += std::string(best ? "<td class=\"best\">" : "<td>") + num(v, "{:.2f}") + "</td>";
    }
    html += "</tr>\n";
  }
  html += "</table>\n";
  if (summary.contains("skipped")) {
    html += "<p>Skipped, without a reference solution:";
    for (const json& sk : summary.at("skipped"))
      html += " " + escape(sk.at("instance")) + " (" + escape(sk.at("status")) + ");";
    html += "</p>\n";
  }

  return html;
}

// The example instance's site beside the Gantt charts of the starts.
std::string exampleSection(const ExampleStarts& example) {
  std::string html = fmt::format(
      "<h2>One instance: {} (the paper's Fig. 1)</h2>\n<p>The site with its obstacles, agents "
      "(footprint to scale), tasks with their windows and order constraints; beside it each "
      "method's start as a Gantt chart. {}</p>\n<div class=\"pair\"><div><img src=\"site.png\" "
      "alt=\"site\"></div><div class=\"gantts\">\n",
      escape(example.instanceName),
      !example.viewer ? ""
                      : "The <a href=\"view.html\">interactive viewer</a> shows them on the map, "
                        "with a time slider.");
  for (const auto& [method, pic] : example.gantts)
    html += fmt::format("<img src=\"{}\" alt=\"Gantt chart of {}\">\n", pic, escape(method));
  html += "</div></div>\n";
  return html;
}

// Marks the page once every picture has loaded (or names those that did not), so that a
// browser test can check the report is whole.
const char* const kReadyScript =
    "<script>\n(function () {\n  function check() {\n    var imgs = document.images, broken = "
    "[];\n    for (var i = 0; i < imgs.length; ++i)\n      if (!imgs[i].complete || "
    "!imgs[i].naturalWidth) broken.push(imgs[i].getAttribute('src'));\n    "
    "document.body.setAttribute('data-images', imgs.length);\n    "
    "document.body.setAttribute('data-broken-images', broken.join(' '));\n    "
    "document.body.setAttribute('data-ready', 'yes');\n  }\n  if (document.readyState === "
    "'complete') check(); else window.addEventListener('load', check);\n})();\n</script>\n";

}  // namespace

std::string writeBenchReport(const std::string& outDir,
                             const std::vector<std::string>& instancePaths,
                             const std::vector<BenchMethod>& methods,
                             const std::map<std::string, std::string>& models) {
  if (instancePaths.empty()) throw std::invalid_argument("writeBenchReport: no instances");
  const fs::path dir(outDir);
  const auto runs = readRuns((dir / "runs.jsonl").string());
  json summary = summarizeRuns(runs);
  if (const json skipped = skippedInstances(dir); !skipped.empty()) summary["skipped"] = skipped;
  const std::string md = summaryMarkdown(summary);
  writeFileAtomic((dir / "summary.json").string(), prettyJson(summary));
  writeFileAtomic((dir / "summary.md").string(), md);

  std::set<std::string> formulations;
  for (const json& r : summary.at("rows")) formulations.insert(r.at("formulation"));
  const bool several = formulations.size() > 1;
  const Charts charts = writeCharts(summary, several, dir);
  const ExampleStarts example = drawExampleStarts(dir, instancePaths.front(), methods, models);

  std::string html =
      "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>headstart bench "
      "report</title>\n<style>body{font-family:sans-serif;max-width:1300px;margin:2em "
      "auto;color:#222}table{border-collapse:collapse;font-size:13px;margin:.5em 0}td,th{border:"
      "1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f0f0f0}td.l,th.l{text-"
      "align:left}td{white-space:nowrap}td.best{font-weight:bold;background:#eef7ee}img{max-width:"
      "100%}"
      ".headline{font-size:1.1em;background:#f6f6ff;border-left:4px solid #448;padding:.6em "
      "1em}.pair{display:grid;grid-template-columns:minmax(0,1fr) minmax(0,1fr);gap:1em;"
      "align-items:start}.gantts img{display:block;margin-bottom:.6em}nav a{margin-right:1.2em}"
      "</style></head><body>\n";
  html += "<h1>headstart bench report</h1>\n";
  html += headline(summary);
  if (summary.contains("provenance"))
    html += fmt::format(
        "<p>{} instances, {} runs, time limit {} s per run; commit {}, CPU {}, host {}. "
        "Unproven runs count at the time limit. Each warm-start method hands its own schedule to "
        "the solver; <em>oracle</em> hands it the best known solution (the most any warm start "
        "can give); <em>baseline</em> is the cold solver.</p>\n",
        summary.at("instances").get<int>(), summary.at("runs").get<int>(),
        summary["provenance"].value("time_limit", 0.0),
        escape(summary["provenance"].value("commit", "")),
        escape(summary["provenance"].value("cpu", "")),
        escape(summary["provenance"].value("host", "")));
  html +=
      "<nav>Files: <a href=\"runs.jsonl\">runs.jsonl</a> <a href=\"summary.json\">summary."
      "json</a> <a href=\"summary.md\">summary.md</a>";
  if (fs::is_directory(dir / "instances")) html += " <a href=\"instances/\">instances/</a>";
  if (fs::is_directory(dir / "oracle"))
    html += " <a href=\"oracle/\">oracle/ (reference schedules)</a>";
  if (example.viewer) html += " <a href=\"view.html\">interactive viewer</a>";
  html += "</nav>\n";
  html += summaryTable(summary);
  html +=
      "<h2>Time to proof (the paper's Fig. 3)</h2>\n<p>Bars: median over instance and seed; "
      "whiskers: the interquartile range (the table's figures).</p>\n<img src=\"time.svg\" "
      "alt=\"time to proof\">\n";
  if (charts.score)
    html +=
        "<h2>Quality score of the starts (the paper's Fig. 4)</h2>\n<img src=\"score.svg\" "
        "alt=\"score\">\n";

  html += primalGapSection(summary, charts.gap);
  html += perInstanceTable(summary, several, instancePaths, dir);
  html += exampleSection(example);
  html += kReadyScript;
  html += "</body></html>\n";
  const std::string report = (dir / "report.html").string();
  writeFileAtomic(report, html);
  return report;
}

}  // namespace headstart

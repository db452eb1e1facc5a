#include <fmt/format.h>
#include <algorithm>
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
#include "headstart/schedule/validator.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

BarChart chartOf(const json& summary, const std::string& title, const std::string& yLabel,
                 const char* mean, const char* sd, bool startsOnly) {
  BarChart chart;
  chart.title = title;
  chart.yLabel = yLabel;
  std::map<std::string, std::map<std::string, std::pair<double, double>>> byFormulation;
  for (const json& r : summary.at("rows")) {
    const std::string m = r.at("method"), f = r.at("formulation");
    if (startsOnly && !r.at(mean).is_number()) continue;
    if (std::find(chart.categories.begin(), chart.categories.end(), m) == chart.categories.end())
      chart.categories.push_back(m);
    const double v = r.at(mean).is_number() ? r.at(mean).get<double>() : NAN;
    const double e = sd && r.at(sd).is_number() ? r.at(sd).get<double>() : NAN;
    byFormulation[f][m] = {v, e};
  }
  for (const auto& [f, values] : byFormulation) {
    BarSeries s;
    s.name = f + " formulation";
    for (const auto& c : chart.categories) {
      auto it = values.find(c);
      s.means.push_back(it == values.end() ? NAN : it->second.first);
      s.errors.push_back(it == values.end() ? NAN : it->second.second);
    }
    chart.series.push_back(std::move(s));
  }
  return chart;
}

}  // namespace

std::string writeBenchReport(const std::string& outDir, const std::string& exampleInstancePath,
                             const std::vector<BenchMethod>& methods,
                             const std::map<std::string, std::string>& models) {
  const fs::path dir(outDir);
  const auto runs = readRuns((dir / "runs.jsonl").string());
  json summary = summarizeRuns(runs);
  // Instances a bench skipped for want of a reference solution (bench.cpp records them).
  json skipped = json::array();
  if (fs::is_directory(dir / "oracle"))
    for (const auto& e : fs::directory_iterator(dir / "oracle")) {
      const std::string name = e.path().filename().string();
      const std::string suffix = ".none.json";
      if (name.size() <= suffix.size() ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      const json none = parseJson(readFile(e.path().string()), e.path().string());
      skipped.push_back({{"instance", name.substr(0, name.size() - suffix.size())},
                         {"status", none.value("status", "unknown")}});
    }
  std::sort(skipped.begin(), skipped.end(), [](const json& a, const json& b) {
    return a.at("instance").get<std::string>() < b.at("instance").get<std::string>();
  });
  if (!skipped.empty()) summary["skipped"] = skipped;
  const std::string md = summaryMarkdown(summary);
  writeFileAtomic((dir / "summary.json").string(), prettyJson(summary));
  writeFileAtomic((dir / "summary.md").string(), md);

  const BarChart time =
      chartOf(summary, "Optimisation time per method (time to proof, censored at the limit)",
              "seconds", "mean_seconds", "std_seconds", false);
  const BarChart score =
      chartOf(summary, "Quality score of each method's warm-start schedule (eq. 1, raw)",
              "score (0 .. |T|+1)", "mean_start_score", "std_start_score", true);
  for (const char* ext : {".svg", ".png"}) {
    renderBarChart(time, (dir / (std::string("time") + ext)).string());
    if (!score.categories.empty())
      renderBarChart(score, (dir / (std::string("score") + ext)).string());
  }

  // One instance as the paper's Fig. 1, and each method's schedule on it.
  const Instance inst = readInstance(exampleInstancePath);
  renderInstance(inst, (dir / "site.png").string(), {});
  std::vector<std::pair<std::string, std::string>> gantts;  // (method, picture)
  std::set<std::string> drawn;
  for (const BenchMethod& m : methods) {
    if (drawn.count(m.name) || m.name == "baseline") continue;
    drawn.insert(m.name);
    Schedule s;
    if (m.name == "oracle") {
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
    const ValidationReport v = validateSchedule(inst, s);
    std::vector<std::string> violations;
    for (const auto& t : v.tasks) violations.push_back(t.feasible ? "" : t.reasons.front());
    RenderOptions ro;
    ro.schedule = &s;
    ro.violations = &violations;
    ro.title = fmt::format("{} on {}: {} of {} tasks feasible, makespan {:.1f} s, score {:.2f}",
                           m.name, inst.name(), v.numFeasible, inst.numTasks(), v.makespan,
                           qualityScore(inst, v).raw);
    const std::string pic = "gantt-" + m.name + ".png";
    renderInstance(inst, (dir / pic).string(), ro);
    gantts.emplace_back(m.name, pic);
  }

  std::string html =
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>headstart bench report</title>\n"
      "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
      "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;padding:4px "
      "8px;text-align:right}"
      "th{background:#f0f0f0}td:nth-child(-n+2){text-align:left}img{max-width:100%}</style></"
      "head><body>\n";
  html += "<h1>headstart bench report</h1>\n";
  if (summary.contains("provenance"))
    html += fmt::format(
        "<p>{} instances, {} runs, time limit {} s per run; commit {}, CPU {}, host {}. "
        "Unproven runs count at the time limit. Each warm-start method hands its own schedule to "
        "the "
        "solver; <em>oracle</em> hands it the best known solution (the most any warm start can "
        "give); "
        "<em>baseline</em> is the cold solver.</p>\n",
        summary.at("instances").get<int>(), summary.at("runs").get<int>(),
        summary["provenance"].value("time_limit", 0.0),
        escape(summary["provenance"].value("commit", "")),
        escape(summary["provenance"].value("cpu", "")),
        escape(summary["provenance"].value("host", "")));
  html +=
      "<h2>Summary</h2>\n<table><tr><th>formulation</th><th>method</th><th>runs</th><th>proven</th>"
      "<th>median time to proof (s)</th><th>mean (s)</th><th>sd (s)</th><th>median nodes</th>"
      "<th>time / baseline (median)</th><th>time / oracle (median)</th><th>primal integral "
      "(mean)</th>"
      "<th>start accepted</th><th>start score</th><th>final score</th></tr>\n";
  auto num = [](const json& v, const char* f) {
    return v.is_number() ? fmt::format(fmt::runtime(f), v.get<double>()) : std::string("-");
  };
  for (const json& r : summary.at("rows"))
    html += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.0f}%</td><td>{}</td><td>{}</td><td>{}</"
        "td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(r.at("formulation")), escape(r.at("method")), r.at("runs").get<int>(),
        100 * r.at("proven_share").get<double>(), num(r.at("median_seconds"), "{:.2f}"),
        num(r.at("mean_seconds"), "{:.2f}"), num(r.at("std_seconds"), "{:.2f}"),
        num(r.at("median_nodes"), "{:.0f}"), num(r.at("ratio_to_baseline_median"), "{:.2f}"),
        num(r.at("ratio_to_oracle_median"), "{:.2f}"), num(r.at("mean_primal_integral"), "{:.2f}"),
        r.at("start_accepted_share").is_number()
            ? fmt::format("{:.0f}%", 100 * r.at("start_accepted_share").get<double>())
            : "-",
        num(r.at("mean_start_score"), "{:.2f}"), num(r.at("mean_final_score"), "{:.2f}"));
  html +=
      "</table>\n<h2>Optimisation time (the paper's Fig. 3)</h2>\n<img src=\"time.svg\" "
      "alt=\"time\">\n";
  if (!score.categories.empty())
    html +=
        "<h2>Quality score of the warm starts (the paper's Fig. 4)</h2>\n<img src=\"score.svg\" "
        "alt=\"score\">\n";
  html += fmt::format(
      "<h2>One instance: {} (the paper's Fig. 1)</h2>\n<p>Obstacles, agents (footprint to scale), "
      "tasks with their windows, order constraints as arrows, and the planned paths.</p>\n"
      "<img src=\"site.png\" alt=\"site\">\n",
      escape(inst.name()));
  for (const auto& [method, pic] : gantts)
    html += fmt::format("<h3>{}</h3>\n<img src=\"{}\" alt=\"{}\">\n", escape(method), pic,
                        escape(method));
  html += "</body></html>\n";
  const std::string report = (dir / "report.html").string();
  writeFileAtomic(report, html);
  return report;
}

}  // namespace headstart

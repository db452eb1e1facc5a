#include "headstart/render/render.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "headstart/core/error.hpp"
#include "headstart/motion/planner.hpp"
#include "picture.hpp"

namespace headstart {

namespace {

struct Rgb {
  double r, g, b;
};

Rgb agentColor(int i) {
  // A qualitative palette that stays readable on white.
  static const Rgb palette[] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17},
                                {0.84, 0.15, 0.16}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29},
                                {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50}, {0.74, 0.74, 0.13},
                                {0.09, 0.75, 0.81}};
  return palette[i % 10];
}

class Canvas {
 public:
  Canvas(cairo_t* cr, const Instance& instance, double x0, double y0, double scale)
      : cr_(cr), height_(instance.data().siteHeightMeters), x0_(x0), y0_(y0), scale_(scale) {}
  double x(double mx) const { return x0_ + mx * scale_; }
  double y(double my) const { return y0_ + (height_ - my) * scale_; }
  void moveTo(Point p) { cairo_move_to(cr_, x(p.x), y(p.y)); }
  void lineTo(Point p) { cairo_line_to(cr_, x(p.x), y(p.y)); }
  void polyline(const std::vector<Point>& pts) {
    if (pts.empty()) return;
    moveTo(pts.front());
    for (std::size_t i = 1; i < pts.size(); ++i) lineTo(pts[i]);
  }
  double scale() const { return scale_; }

 private:
  cairo_t* cr_;
  double height_, x0_, y0_, scale_;
};

void setColor(cairo_t* cr, Rgb c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void text(cairo_t* cr, double px, double py, const std::string& s, double size) {
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, px, py);
  cairo_show_text(cr, s.c_str());
}

void arrow(cairo_t* cr, double x1, double y1, double x2, double y2, double head) {
  const double a = std::atan2(y2 - y1, x2 - x1);
  cairo_move_to(cr, x1, y1);
  cairo_line_to(cr, x2, y2);
  cairo_stroke(cr);
  cairo_move_to(cr, x2, y2);
  cairo_line_to(cr, x2 - head * std::cos(a - 0.4), y2 - head * std::sin(a - 0.4));
  cairo_line_to(cr, x2 - head * std::cos(a + 0.4), y2 - head * std::sin(a + 0.4));
  cairo_close_path(cr);
  cairo_fill(cr);
}

void drawSite(cairo_t* cr, const Instance& inst, Canvas& cv, const RenderOptions& opt) {
  const auto& d = inst.data();
  // Site.
  cairo_set_source_rgb(cr, 0.97, 0.97, 0.95);
  cairo_rectangle(cr, cv.x(0), cv.y(d.siteHeightMeters), d.siteWidthMeters * cv.scale(),
                  d.siteHeightMeters * cv.scale());
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_set_line_width(cr, 1.5);
  cairo_stroke(cr);

  // Planned paths: every task-to-task path of the smallest footprint, faintly, or the routes.
  if (opt.showPaths && inst.hasTravel()) {
    cairo_set_line_width(cr, 1.0);
    if (!opt.schedule) {
      int smallest = 0;
      const auto& radii = inst.travel().footprintRadiiMeters;
      for (int f = 1; f < static_cast<int>(radii.size()); ++f)
        if (radii[f] < radii[smallest]) smallest = f;
      int agent = 0;
      while (agent < inst.numAgents() && inst.travel().agentFootprint[agent] != smallest) ++agent;
      setColor(cr, {0.2, 0.4, 0.8}, 0.10);
      for (int j = 0; j < inst.numTasks(); ++j)
        for (int k = j + 1; k < inst.numTasks(); ++k) {
          cv.polyline(travelPath(inst, agent, j, k));
          cairo_stroke(cr);
        }
    } else {
      const auto seqs = agentSequences(*opt.schedule, inst.numAgents());
      cairo_set_line_width(cr, 2.2);
      for (int i = 0; i < inst.numAgents(); ++i) {
        if (seqs[i].empty()) continue;
        setColor(cr, agentColor(i), 0.85);
        std::vector<Point> route = startPath(inst, i, seqs[i][0]);
        for (std::size_t s = 1; s < seqs[i].size(); ++s) {
          auto leg = travelPath(inst, i, seqs[i][s - 1], seqs[i][s]);
          route.insert(route.end(), leg.begin() + (leg.empty() ? 0 : 1), leg.end());
        }
        cv.polyline(route);
        cairo_stroke(cr);
      }
    }
  }

  // Obstacles.
  for (const Obstacle& ob : d.obstacles) {
    if (ob.kind == ObstacleKind::Building)
      cairo_set_source_rgb(cr, 0.45, 0.47, 0.52);
    else if (ob.kind == ObstacleKind::Stockpile)
      cairo_set_source_rgb(cr, 0.80, 0.66, 0.42);
    else
      cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cv.polyline(ob.polygon);
    cairo_close_path(cr);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    const Box b = boundingBox(ob.polygon);
    cairo_set_source_rgb(cr, 1, 1, 1);
    text(cr, cv.x((b.minX + b.maxX) / 2) - 6, cv.y((b.minY + b.maxY) / 2) + 4, ob.id, 11);
  }

  // Order constraints as arrows.
  cairo_set_line_width(cr, 1.6);
  for (const OrderConstraint& oc : d.order) {
    const Point a = d.tasks[oc.before].location, b = d.tasks[oc.after].location;
    const double len = distance(a, b);
    if (len <= 0) continue;
    const double shrink = std::min(0.45, 1.8 / len);
    setColor(cr, {0.85, 0.33, 0.10}, 0.9);
    arrow(cr, cv.x(a.x + (b.x - a.x) * shrink), cv.y(a.y + (b.y - a.y) * shrink),
          cv.x(b.x - (b.x - a.x) * shrink), cv.y(b.y - (b.y - a.y) * shrink), 9);
  }

  // Tasks with their windows.
  for (int k = 0; k < inst.numTasks(); ++k) {
    const Task& t = inst.task(k);
    const double px = cv.x(t.location.x), py = cv.y(t.location.y);
    Rgb fill{0.1, 0.1, 0.1};
    if (opt.schedule && opt.schedule->tasks[k].agent >= 0)
      fill = agentColor(opt.schedule->tasks[k].agent);
    setColor(cr, fill);
    cairo_rectangle(cr, px - 4.5, py - 4.5, 9, 9);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, px + 6, py - 3, t.id, 11);
    cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
    text(cr, px + 6, py + 9, fmt::format("[{:.0f}, {:.0f}]", t.releaseSeconds, t.deadlineSeconds),
         9);
  }

  // Agents: footprint to scale (at least a few pixels), id and speed.
  for (int i = 0; i < inst.numAgents(); ++i) {
    const Agent& a = inst.agent(i);
    const double px = cv.x(a.start.x), py = cv.y(a.start.y);
    setColor(cr, agentColor(i));
    cairo_arc(cr, px, py, std::max(4.0, a.radiusMeters * cv.scale()), 0, 2 * std::numbers::pi);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, px + 7, py + 4, fmt::format("{} ({:.2f} m/s)", a.id, a.speedMps), 10);
  }
}

void drawGantt(cairo_t* cr, const Instance& inst, const RenderOptions& opt, double x0, double y0,
               double width, double rowHeight) {
  const Schedule& s = *opt.schedule;
  double horizon = std::max(inst.latestDeadline(), makespan(s));
  if (horizon <= 0) horizon = 1;
  const double labelWidth = 60;
  const double scale = (width - labelWidth - 10) / horizon;
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  text(cr, x0, y0 - 8, fmt::format("Gantt chart (makespan {:.1f} s)", makespan(s)), 13);
  for (int i = 0; i < inst.numAgents(); ++i) {
    const double ry = y0 + i * rowHeight;
    cairo_set_source_rgb(cr, i % 2 ? 0.96 : 0.92, i % 2 ? 0.96 : 0.92, i % 2 ? 0.96 : 0.92);
    cairo_rectangle(cr, x0 + labelWidth, ry, width - labelWidth - 10, rowHeight);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, x0, ry + rowHeight * 0.65, inst.agent(i).id, 11);
  }
  for (int k = 0; k < inst.numTasks(); ++k) {
    const ScheduledTask& t = s.tasks[k];
    if (t.agent < 0) continue;
    const double ry = y0 + t.agent * rowHeight;
    const bool bad = opt.violations && !(*opt.violations)[k].empty();
    setColor(cr, agentColor(t.agent), 0.85);
    cairo_rectangle(cr, x0 + labelWidth + t.start * scale, ry + 3, (t.finish - t.start) * scale,
                    rowHeight - 6);
    cairo_fill_preserve(cr);
    if (bad) {
      cairo_set_source_rgb(cr, 0.9, 0.0, 0.0);
      cairo_set_line_width(cr, 2.5);
    } else {
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      cairo_set_line_width(cr, 0.8);
    }
    cairo_stroke(cr);
    // The task's window as a thin bar under the box.
    cairo_set_source_rgba(cr, 0.1, 0.1, 0.1, 0.5);
    cairo_set_line_width(cr, 1.0);
    const Task& task = inst.task(k);
    cairo_move_to(cr, x0 + labelWidth + task.releaseSeconds * scale, ry + rowHeight - 2);
    cairo_line_to(cr, x0 + labelWidth + task.deadlineSeconds * scale, ry + rowHeight - 2);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, bad ? 0.8 : 0.05, 0.05, 0.05);
    text(cr, x0 + labelWidth + t.start * scale + 2, ry + rowHeight * 0.62,
         inst.task(k).id + (bad ? "!" : ""), 10);
  }
  // Time axis.
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  const double axisY = y0 + inst.numAgents() * rowHeight + 14;
  const double step = std::pow(10.0, std::floor(std::log10(horizon))) /
                      (horizon / std::pow(10.0, std::floor(std::log10(horizon))) < 3 ? 4 : 1);
  for (double tick = 0; tick <= horizon + 1e-9; tick += step)
    text(cr, x0 + labelWidth + tick * scale - 6, axisY, fmt::format("{:.0f}", tick), 9);
}

}  // namespace

void renderInstance(const Instance& given, const std::string& path, const RenderOptions& opt) {
  const Instance inst = opt.showPaths && given.hasTravel() && !given.travel().pathsStored
                            ? withStoredPaths(given)
                            : given;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".svg" && ext != ".png" && ext != ".pdf")
    throw InputError(path + ": unknown picture format \"" + ext + "\" (use .svg, .png or .pdf)");
  const auto& d = inst.data();
  const double margin = 30, titleHeight = 30;
  const double width = opt.widthPixels;
  const double scale = (width - 2 * margin) / d.siteWidthMeters;
  const double mapHeight = d.siteHeightMeters * scale;
  const double rowHeight = 22;
  const double ganttHeight = opt.schedule ? 50 + inst.numAgents() * rowHeight + 20 : 0;
  const double height = titleHeight + mapHeight + 2 * margin + ganttHeight;

  detail::PictureFile picture(path, width, height);
  cairo_t* cr = picture.context();
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  const std::string title =
      opt.title.empty()
          ? fmt::format("{}: {} agents, {} tasks, {} obstacles, {} order constraints", d.name,
                        inst.numAgents(), inst.numTasks(), d.obstacles.size(), d.order.size())
          : opt.title;
  text(cr, margin, margin, title, 15);
  Canvas canvas(cr, inst, margin, margin + titleHeight, scale);
  drawSite(cr, inst, canvas, opt);
  if (opt.schedule)
    drawGantt(cr, inst, opt, margin, margin + titleHeight + mapHeight + 50, width - 2 * margin,
              rowHeight);
  picture.save();
}

}  // namespace headstart

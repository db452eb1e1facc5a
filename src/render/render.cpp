#include "headstart/render/render.hpp"

#include <cairo.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "headstart/core/error.hpp"
#include "headstart/motion/planner.hpp"
#include "headstart/render/chart.hpp"
#include "headstart/schedule/validator.hpp"
#include "picture.hpp"

namespace headstart {

namespace {

constexpr Rgb kOrderColor{0.85, 0.33, 0.10};
constexpr Rgb kBuilding{0.45, 0.47, 0.52};
constexpr Rgb kStockpile{0.80, 0.66, 0.42};
constexpr Rgb kOther{0.60, 0.60, 0.60};
constexpr Rgb kViolation{0.90, 0.0, 0.0};

void setColor(cairo_t* cr, Rgb c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void text(cairo_t* cr, double px, double py, const std::string& s, double size) {
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, px, py);
  cairo_show_text(cr, s.c_str());
}

double textWidth(cairo_t* cr, const std::string& s, double size) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  return ext.x_advance;
}

void arrowHead(cairo_t* cr, double x1, double y1, double x2, double y2, double head) {
  const double a = std::atan2(y2 - y1, x2 - x1);
  cairo_move_to(cr, x2, y2);
  cairo_line_to(cr, x2 - head * std::cos(a - 0.4), y2 - head * std::sin(a - 0.4));
  cairo_line_to(cr, x2 - head * std::cos(a + 0.4), y2 - head * std::sin(a + 0.4));
  cairo_close_path(cr);
  cairo_fill(cr);
}

void arrow(cairo_t* cr, double x1, double y1, double x2, double y2, double head) {
  cairo_move_to(cr, x1, y1);
  cairo_line_to(cr, x2, y2);
  cairo_stroke(cr);
  arrowHead(cr, x1, y1, x2, y2, head);
}

void triangle(cairo_t* cr, double cx, double top, double size) {
  cairo_move_to(cr, cx, top);
  cairo_line_to(cr, cx + size * 0.6, top + size);
  cairo_line_to(cr, cx - size * 0.6, top + size);
  cairo_close_path(cr);
  cairo_fill(cr);
}

Rgb obstacleColor(ObstacleKind k) {
  return k == ObstacleKind::Building    ? kBuilding
         : k == ObstacleKind::Stockpile ? kStockpile
                                        : kOther;
}

class Canvas {
 public:
  Canvas(const Instance& instance, double x0, double y0, double scale)
      : height_(instance.data().siteHeightMeters), x0_(x0), y0_(y0), scale_(scale) {}
  double x(double mx) const { return x0_ + mx * scale_; }
  double y(double my) const { return y0_ + (height_ - my) * scale_; }
  void polyline(cairo_t* cr, const std::vector<Point>& pts) const {
    if (pts.empty()) return;
    cairo_move_to(cr, x(pts.front().x), y(pts.front().y));
    for (std::size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr, x(pts[i].x), y(pts[i].y));
  }
  double scale() const { return scale_; }

 private:
  double height_, x0_, y0_, scale_;
};

struct Rect {
  double x0, y0, x1, y1;
  double overlap(const Rect& o) const {
    const double w = std::min(x1, o.x1) - std::max(x0, o.x0);
    const double h = std::min(y1, o.y1) - std::max(y0, o.y0);
    return w > 0 && h > 0 ? w * h : 0.0;
  }
};

// Greedy label placement: each label takes the first of eight places around its anchor that
// overlaps nothing placed so far (markers and labels), else the one that overlaps least.
class LabelPlacer {
 public:
  LabelPlacer(cairo_t* cr, Rect bounds) : cr_(cr), bounds_(bounds) {}
  void block(Rect r) { taken_.push_back(r); }
  /// Places a block of lines (the first `size`, the rest `size2`) next to (ax, ay), a marker of
  /// half-size `gap`; returns the top-left corner chosen.
  void place(double ax, double ay, double gap, const std::vector<std::string>& lines, double size,
             double size2, Rgb first, Rgb rest) {
    double w = 0;
    for (std::size_t i = 0; i < lines.size(); ++i)
      w = std::max(w, textWidth(cr_, lines[i], i ? size2 : size));
    const double h = size + static_cast<double>(lines.size() - 1) * (size2 + 1);
    const std::pair<double, double> offsets[] = {
        {gap + 2, -h / 2},   {-gap - 2 - w, -h / 2},   {-w / 2, -gap - 2 - h}, {-w / 2, gap + 2},
        {gap + 2, -gap - h}, {-gap - 2 - w, -gap - h}, {gap + 2, gap},         {-gap - 2 - w, gap}};
    Rect best{};
    double bestOverlap = INFINITY;
    for (const auto& [dx, dy] : offsets) {
      Rect r{ax + dx, ay + dy, ax + dx + w, ay + dy + h};
      double o = 0;
      for (const Rect& t : taken_) o += t.overlap(r);
      // Leaving the picture counts as overlapping.
      o += (r.x1 - r.x0) * (r.y1 - r.y0) - Rect{r}.overlap(bounds_);
      if (o < bestOverlap) bestOverlap = o, best = r;
      if (o <= 0) break;
    }
    taken_.push_back(best);
    double y = best.y0 + size * 0.85;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      setColor(cr_, i ? rest : first);
      text(cr_, best.x0, y, lines[i], i ? size2 : size);
      y += size2 + 1;
    }
  }

 private:
  cairo_t* cr_;
  Rect bounds_;
  std::vector<Rect> taken_;
};

struct Layout {
  double width, margin, font, titleHeight, mapTop, scale, mapHeight, legendTop, legendHeight,
      ganttTop, ganttHeight, rowHeight, height;
};

void drawSite(cairo_t* cr, const Instance& inst, const Canvas& cv, const Layout& L,
              const RenderOptions& opt, const ValidationReport* report, const TimeScale& time) {
  const auto& d = inst.data();
  cairo_set_source_rgb(cr, 0.97, 0.97, 0.95);
  cairo_rectangle(cr, cv.x(0), cv.y(d.siteHeightMeters), d.siteWidthMeters * cv.scale(),
                  d.siteHeightMeters * cv.scale());
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_set_line_width(cr, 1.5);
  cairo_stroke(cr);

  const double f = L.font;
  if (inst.hasTravel()) {
    if (!opt.schedule && opt.allPaths) {
      int smallest = 0;
      const auto& radii = inst.travel().footprintRadiiMeters;
      for (int r = 1; r < static_cast<int>(radii.size()); ++r)
        if (radii[r] < radii[smallest]) smallest = r;
      int agent = 0;
      while (agent < inst.numAgents() && inst.travel().agentFootprint[agent] != smallest) ++agent;
      setColor(cr, {0.2, 0.4, 0.8}, 0.10);
      cairo_set_line_width(cr, 1.0);
      for (int j = 0; j < inst.numTasks(); ++j)
        for (int k = j + 1; k < inst.numTasks(); ++k) {
          cv.polyline(cr, travelPath(inst, agent, j, k));
          cairo_stroke(cr);
        }
    } else if (opt.schedule && opt.showPaths) {
      const auto seqs = agentSequences(*opt.schedule, inst.numAgents());
      cairo_set_line_width(cr, std::max(1.6, f / 5));
      for (int i = 0; i < inst.numAgents(); ++i) {
        if (seqs[i].empty()) continue;
        setColor(cr, paletteColor(i), 0.85);
        std::vector<Point> route = startPath(inst, i, seqs[i][0]);
        for (std::size_t s = 1; s < seqs[i].size(); ++s) {
          auto leg = travelPath(inst, i, seqs[i][s - 1], seqs[i][s]);
          route.insert(route.end(), leg.begin() + (leg.empty() ? 0 : 1), leg.end());
        }
        cv.polyline(cr, route);
        cairo_stroke(cr);
      }
    }
  }

  LabelPlacer labels(cr, {cv.x(0), cv.y(d.siteHeightMeters), cv.x(d.siteWidthMeters), cv.y(0)});
  for (const Obstacle& ob : d.obstacles) {
    setColor(cr, obstacleColor(ob.kind));
    cv.polyline(cr, ob.polygon);
    cairo_close_path(cr);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    const Box b = boundingBox(ob.polygon);
    const double w = textWidth(cr, ob.id, f * 0.9);
    if (w < (b.maxX - b.minX) * cv.scale()) {  // the id inside, when it fits
      cairo_set_source_rgb(cr, 1, 1, 1);
      text(cr, cv.x((b.minX + b.maxX) / 2) - w / 2, cv.y((b.minY + b.maxY) / 2) + f * 0.35, ob.id,
           f * 0.9);
    }
  }

  cairo_set_line_width(cr, std::max(1.2, f / 7));
  for (const OrderConstraint& oc : d.order) {
    const Point a = d.tasks[oc.before].location, b = d.tasks[oc.after].location;
    const double len = distance(a, b);
    if (len <= 0) continue;
    const double shrink = std::min(0.45, (f * 0.8 / cv.scale()) / len);
    setColor(cr, kOrderColor, 0.9);
    arrow(cr, cv.x(a.x + (b.x - a.x) * shrink), cv.y(a.y + (b.y - a.y) * shrink),
          cv.x(b.x - (b.x - a.x) * shrink), cv.y(b.y - (b.y - a.y) * shrink), f * 0.8);
  }

  // Markers first (labels must avoid them), then the labels.
  const double half = std::max(3.5, f * 0.4);
  for (int k = 0; k < inst.numTasks(); ++k) {
    const Point p = inst.task(k).location;
    const double px = cv.x(p.x), py = cv.y(p.y);
    const bool assigned = opt.schedule && opt.schedule->tasks[k].agent >= 0;
    setColor(cr, assigned ? paletteColor(opt.schedule->tasks[k].agent) : Rgb{0.1, 0.1, 0.1});
    cairo_rectangle(cr, px - half, py - half, 2 * half, 2 * half);
    cairo_fill(cr);
    if (report && !report->tasks[k].feasible) {
      setColor(cr, kViolation);
      cairo_set_line_width(cr, 2.2);
      cairo_rectangle(cr, px - half - 2, py - half - 2, 2 * half + 4, 2 * half + 4);
      cairo_stroke(cr);
    }
    labels.block({px - half, py - half, px + half, py + half});
  }
  for (int i = 0; i < inst.numAgents(); ++i) {
    const Agent& a = inst.agent(i);
    const double px = cv.x(a.start.x), py = cv.y(a.start.y);
    const double r = std::max(half, a.radiusMeters * cv.scale());
    setColor(cr, paletteColor(i));
    cairo_arc(cr, px, py, r, 0, 2 * std::numbers::pi);
    cairo_fill(cr);
    labels.block({px - r, py - r, px + r, py + r});
  }
  // Windows as whole seconds (a tenth of a minute or hour), or by the clock.
  auto label = [&](double t) {
    if (time.clock) return time.moment(t);
    const double v = t / time.unitSeconds;
    return time.unitSeconds == 1.0 ? fmt::format("{:.0f}", v) : fmt::format("{:.1f}", v);
  };
  for (int k = 0; k < inst.numTasks(); ++k) {
    const Task& t = inst.task(k);
    const bool bad = report && !report->tasks[k].feasible;
    labels.place(cv.x(t.location.x), cv.y(t.location.y), half,
                 {t.id + (bad ? " !" : ""),
                  fmt::format("[{}, {}]{}", label(t.releaseSeconds), label(t.deadlineSeconds),
                              time.clock ? "" : " " + time.unitName)},
                 f, f * 0.8, bad ? kViolation : Rgb{0.1, 0.1, 0.1}, {0.35, 0.35, 0.35});
  }
  for (int i = 0; i < inst.numAgents(); ++i) {
    const Agent& a = inst.agent(i);
    labels.place(cv.x(a.start.x), cv.y(a.start.y), std::max(half, a.radiusMeters * cv.scale()),
                 {inst.travelGiven() ? a.id : fmt::format("{} {:.2f} m/s", a.id, a.speedMps)},
                 f * 0.9, f * 0.9, {0.1, 0.1, 0.1}, {0.1, 0.1, 0.1});
  }
}

// A scale bar of a round length near a fifth of the site's width, and the site's size.
void drawScaleBar(cairo_t* cr, const Instance& inst, const Canvas& cv, const Layout& L) {
  if (!inst.positionsToScale()) {  // no metres to show
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, cv.x(0), L.legendTop + L.font * 0.95,
         "layout from your travel times (not to scale): nearer is quicker to reach", L.font * 0.9);
    return;
  }
  const double target = inst.data().siteWidthMeters / 5;
  const double m = std::pow(10.0, std::floor(std::log10(target)));
  double len = m;
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * m <= target) len = f * m;
  const double y = L.legendTop + L.font * 0.6, x0 = cv.x(0);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_set_line_width(cr, 2.5);
  cairo_move_to(cr, x0, y);
  cairo_line_to(cr, x0 + len * cv.scale(), y);
  cairo_stroke(cr);
  for (double at : {0.0, len * cv.scale()}) {
    cairo_move_to(cr, x0 + at, y - 4);
    cairo_line_to(cr, x0 + at, y + 4);
    cairo_stroke(cr);
  }
  text(cr, x0 + len * cv.scale() + 6, y + L.font * 0.35,
       fmt::format("{:g} m (site {:g} m x {:g} m)", len, inst.data().siteWidthMeters,
                   inst.data().siteHeightMeters),
       L.font * 0.9);
}

// The key: one entry per kind of mark, wrapping at the picture's width.
void drawLegend(cairo_t* cr, const Instance& inst, const Layout& L, const RenderOptions& opt,
                const TimeScale& time) {
  const double f = L.font * 0.9, right = L.width - L.margin;
  double x = L.margin, y = L.legendTop + L.font * 2.2;
  auto entry = [&](const std::string& name, auto&& swatch) {
    const double w = 26 + textWidth(cr, name, f);
    if (x + w > right && x > L.margin) x = L.margin, y += f * 1.6;
    swatch(x, y - f * 0.35);
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    text(cr, x + 22, y, name, f);
    x += w + 14;
  };
  auto square = [&](Rgb c) {
    return [&, c](double sx, double sy) {
      setColor(cr, c);
      cairo_rectangle(cr, sx, sy - f * 0.45, f * 0.9, f * 0.9);
      cairo_fill(cr);
    };
  };
  entry("building", square(kBuilding));
  entry("stockpile", square(kStockpile));
  const std::string window =
      time.clock ? "[release, deadline]" : "[release, deadline] " + time.unitName;
  entry(opt.schedule ? "task, its agent's colour; " + window : "task; " + window,
        square(opt.schedule ? paletteColor(0) : Rgb{0.1, 0.1, 0.1}));
  entry("order constraint (before -> after)", [&](double sx, double sy) {
    setColor(cr, kOrderColor);
    cairo_set_line_width(cr, 1.6);
    arrow(cr, sx, sy, sx + 16, sy, f * 0.6);
  });
  entry(inst.positionsToScale() ? "agent at its start, footprint to scale" : "agent at its start",
        [&](double sx, double sy) {
          setColor(cr, paletteColor(1));
          cairo_arc(cr, sx + 7, sy, f * 0.45, 0, 2 * std::numbers::pi);
          cairo_fill(cr);
        });
  if (opt.schedule) {
    entry(inst.travelGiven() ? "route (your travel times; not the way taken)"
                             : "route along the planned paths",
          [&](double sx, double sy) {
            setColor(cr, paletteColor(2));
            cairo_set_line_width(cr, 2.2);
            cairo_move_to(cr, sx, sy);
            cairo_line_to(cr, sx + 16, sy);
            cairo_stroke(cr);
          });
    entry("violated (red edge, !)", [&](double sx, double sy) {
      setColor(cr, kViolation);
      cairo_set_line_width(cr, 2.0);
      cairo_rectangle(cr, sx, sy - f * 0.45, f * 0.9, f * 0.9);
      cairo_stroke(cr);
    });
  } else if (opt.allPaths) {
    entry("planned path (smallest footprint)", [&](double sx, double sy) {
      setColor(cr, {0.2, 0.4, 0.8}, 0.5);
      cairo_set_line_width(cr, 1.5);
      cairo_move_to(cr, sx, sy);
      cairo_line_to(cr, sx + 16, sy);
      cairo_stroke(cr);
    });
  }
}

// Where the Gantt chart's pieces go: the plot's left edge and scale, the time shown.
struct GanttFrame {
  double x0, labelWidth, plotW, horizon, scale, top, axisY, font, rowH;
  TimeScale time;
  double gx(double t) const { return x0 + labelWidth + t * scale; }
};

GanttFrame ganttFrame(cairo_t* cr, const Instance& inst, const Schedule& s, const Layout& L,
                      const TimeScale& time) {
  // The axis ends just after the schedule (windows running past it are cut, an arrow says
  // so); without a finite makespan, at the latest finish or deadline.
  const double ms = makespan(s);
  double horizon = 0;
  if (std::isfinite(ms) && ms > 0) {
    horizon = ms * 1.04;
  } else {
    for (const auto& t : s.tasks)
      if (std::isfinite(t.finish)) horizon = std::max(horizon, t.finish);
    horizon = std::max(horizon, inst.latestDeadline());
  }
  if (horizon <= 0) horizon = 1;
  GanttFrame g{};
  g.font = L.font;
  g.rowH = L.rowHeight;
  g.x0 = L.margin;
  for (int i = 0; i < inst.numAgents(); ++i)
    g.labelWidth = std::max(g.labelWidth, textWidth(cr, inst.agent(i).id, g.font));
  g.labelWidth += 12;
  g.plotW = L.width - 2 * L.margin - g.labelWidth - 10;
  g.horizon = horizon;
  g.scale = g.plotW / horizon;
  g.top = L.ganttTop + g.font * 2.4;
  g.axisY = g.top + inst.numAgents() * g.rowH;
  g.time = time;
  return g;
}

// Each box's label: inside the box where it fits, else just right of it where the row is free
// until the next box, else in the list below the chart ("narrow boxes: ..."), wrapped at the
// chart's width. The same pass sizes the picture (with a scratch surface) and draws it.
struct GanttLabels {
  struct Placed {
    int task;
    double x;
  };
  std::vector<Placed> placed;
  std::vector<GanttLabelPlace> place;  ///< per task (Listed also for a task without an agent)
  std::vector<std::string> listLines;
};

GanttLabels placeGanttLabels(cairo_t* cr, const Instance& inst, const Schedule& s,
                             const ValidationReport& report, const GanttFrame& g) {
  GanttLabels out;
  out.place.assign(static_cast<std::size_t>(inst.numTasks()), GanttLabelPlace::Listed);
  const double f = g.font * 0.8;
  std::vector<std::string> narrow;
  const auto seqs = agentSequences(s, inst.numAgents());
  for (int i = 0; i < inst.numAgents(); ++i)
    for (std::size_t n = 0; n < seqs[i].size(); ++n) {
      const int k = seqs[i][n];
      const ScheduledTask& t = s.tasks[k];
      const std::string id = inst.task(k).id + (report.tasks[k].feasible ? "" : "!");
      const double w = textWidth(cr, id, f);
      const double left = g.gx(t.start), right = g.gx(t.finish);
      const double next =
          n + 1 < seqs[i].size() ? g.gx(s.tasks[seqs[i][n + 1]].start) : g.gx(0) + g.plotW;
      if (w + 3 < right - left) {
        out.placed.push_back({k, left + 2});
        out.place[k] = GanttLabelPlace::Inside;
      } else if (right + 2 + w + 3 < next) {
        out.placed.push_back({k, right + 2});
        out.place[k] = GanttLabelPlace::Beside;
      } else {
        narrow.push_back(fmt::format("{} ({}, {})", id, inst.agent(i).id, g.time.moment(t.start)));
      }
    }
  if (narrow.empty()) return out;
  std::string line = "narrow boxes (task, agent, start):";
  const double width = g.labelWidth + g.plotW;
  for (const auto& item : narrow) {
    const std::string longer = line + " " + item;
    if (textWidth(cr, longer, g.font * 0.85) > width && !line.empty()) {
      out.listLines.push_back(line);
      line = item;
    } else {
      line = longer;
    }
  }
  out.listLines.push_back(line);
  return out;
}

// The chart's frame and its labels' places, measured once on a scratch surface: the picture's
// height follows from the list of narrow boxes, and the drawing uses the same places.
struct GanttPlan {
  GanttFrame frame;
  GanttLabels labels;
};

GanttPlan planGantt(const Instance& inst, const Schedule& s, const ValidationReport& report,
                    const Layout& L, const TimeScale& time) {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
  cairo_t* cr = cairo_create(surface);
  GanttPlan plan{};
  plan.frame = ganttFrame(cr, inst, s, L, time);
  plan.labels = placeGanttLabels(cr, inst, s, report, plan.frame);
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  return plan;
}

void drawGanttAxis(cairo_t* cr, const Instance& inst, const GanttFrame& g) {
  const double f = g.font;
  for (int i = 0; i < inst.numAgents(); ++i) {
    const double ry = g.top + i * g.rowH;
    const double shade = i % 2 ? 0.96 : 0.92;
    cairo_set_source_rgb(cr, shade, shade, shade);
    cairo_rectangle(cr, g.gx(0), ry, g.plotW, g.rowH);
    cairo_fill(cr);
    setColor(cr, textColor(paletteColor(i)));
    text(cr, g.x0, ry + g.rowH * 0.62, inst.agent(i).id, f);
  }
  const double step = g.time.tickStep(g.horizon);
  cairo_set_line_width(cr, 0.6);
  for (double tick = g.time.firstTick(step); tick <= g.horizon + 1e-9; tick += step) {
    cairo_set_source_rgb(cr, 0.78, 0.78, 0.78);
    cairo_move_to(cr, g.gx(tick), g.top);
    cairo_line_to(cr, g.gx(tick), g.axisY + 4);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = g.time.moment(tick);
    text(cr, g.gx(tick) - textWidth(cr, label, f * 0.85) / 2, g.axisY + f * 1.2, label, f * 0.85);
  }
  const std::string title = g.time.axisTitle();
  text(cr, g.gx(g.horizon / 2) - textWidth(cr, title, f) / 2, g.axisY + f * 2.5, title, f);
}

// One agent's row: windows along its foot, travel (solid), waiting (dashed), work (boxes),
// violations (a red edge and a triangle).
void drawGanttRow(cairo_t* cr, const Instance& inst, const Schedule& s,
                  const ValidationReport& report, const GanttFrame& g, int i,
                  const std::vector<int>& seq) {
  const double ry = g.top + i * g.rowH, rowH = g.rowH, f = g.font;
  double freeAt = 0.0;
  int prev = -1;
  for (const int k : seq) {
    const ScheduledTask& t = s.tasks[k];
    const Task& task = inst.task(k);
    cairo_set_source_rgba(cr, 0.1, 0.1, 0.1, 0.55);
    cairo_set_line_width(cr, 1.2);
    const double wy = ry + rowH - 2;
    const double from = std::min(task.releaseSeconds, g.horizon);
    const double to = std::min(task.deadlineSeconds, g.horizon);
    cairo_move_to(cr, g.gx(from), wy);
    cairo_line_to(cr, g.gx(to), wy);
    cairo_stroke(cr);
    if (task.deadlineSeconds > g.horizon)  // the window goes on past the axis's end
      arrowHead(cr, g.gx(to) - 6, wy, g.gx(to), wy, 5);
    if (inst.hasTravel()) {
      const double travel = prev < 0 ? inst.travelFromStart(i, k) : inst.travelBetween(i, prev, k);
      const double arrive = std::isfinite(travel) ? std::min(freeAt + travel, t.start) : t.start;
      setColor(cr, paletteColor(i));
      cairo_set_line_width(cr, 2.0);
      cairo_move_to(cr, g.gx(freeAt), ry + rowH / 2);
      cairo_line_to(cr, g.gx(arrive), ry + rowH / 2);
      cairo_stroke(cr);
      if (t.start > arrive + 1e-9) {
        const double dash[] = {3.0, 3.0};
        cairo_set_dash(cr, dash, 2, 0);
        cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
        cairo_move_to(cr, g.gx(arrive), ry + rowH / 2);
        cairo_line_to(cr, g.gx(t.start), ry + rowH / 2);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
      }
    }
    const bool bad = !report.tasks[k].feasible;
    setColor(cr, paletteColor(i), 0.85);
    cairo_rectangle(cr, g.gx(t.start), ry + 3, std::max(1.0, (t.finish - t.start) * g.scale),
                    rowH - 8);
    cairo_fill_preserve(cr);
    if (bad) {
      setColor(cr, kViolation);
      cairo_set_line_width(cr, 2.5);
    } else {
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      cairo_set_line_width(cr, 0.8);
    }
    cairo_stroke(cr);
    if (bad) {  // shape as well as colour: a triangle over the box's end
      setColor(cr, kViolation);
      triangle(cr, g.gx(t.finish), ry - 1, f * 0.7);
    }
    freeAt = std::max(freeAt, t.finish);
    prev = k;
  }
}

void drawGanttKey(cairo_t* cr, const GanttFrame& g, const GanttLabels& labels) {
  const double f = g.font;
  double kx = g.x0 + g.labelWidth;
  const double ky = g.axisY + f * 4.0;
  auto key = [&](const std::string& name, auto&& swatch) {
    swatch(kx, ky - f * 0.35);
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    text(cr, kx + 22, ky, name, f * 0.85);
    kx += 40 + textWidth(cr, name, f * 0.85);
  };
  key("work", [&](double sx, double sy) {
    setColor(cr, paletteColor(0), 0.85);
    cairo_rectangle(cr, sx, sy - f * 0.4, 16, f * 0.8);
    cairo_fill(cr);
  });
  key("travel", [&](double sx, double sy) {
    setColor(cr, paletteColor(0));
    cairo_set_line_width(cr, 2);
    cairo_move_to(cr, sx, sy);
    cairo_line_to(cr, sx + 16, sy);
    cairo_stroke(cr);
  });
  key("waiting", [&](double sx, double sy) {
    const double dash[] = {3.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
    cairo_set_line_width(cr, 2);
    cairo_move_to(cr, sx, sy);
    cairo_line_to(cr, sx + 16, sy);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  });
  key("window [release, deadline]", [&](double sx, double sy) {
    cairo_set_source_rgba(cr, 0.1, 0.1, 0.1, 0.55);
    cairo_set_line_width(cr, 1.2);
    cairo_move_to(cr, sx, sy + f * 0.4);
    cairo_line_to(cr, sx + 16, sy + f * 0.4);
    cairo_stroke(cr);
  });
  key("violated", [&](double sx, double sy) {
    setColor(cr, kViolation);
    triangle(cr, sx + 8, sy - f * 0.4, f * 0.8);
  });
  double ly = ky + f * 1.6;
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  for (const auto& line : labels.listLines) {
    text(cr, g.x0 + g.labelWidth, ly, line, f * 0.85);
    ly += f * 1.3;
  }
}

void drawGantt(cairo_t* cr, const Instance& inst, const RenderOptions& opt,
               const ValidationReport& report, const Layout& L, const GanttPlan& plan) {
  const Schedule& s = *opt.schedule;
  const double ms = makespan(s);
  const GanttFrame& g = plan.frame;
  const TimeScale& time = g.time;
  const double f = g.font;
  const int late = inst.numTasks() - report.numFeasible;
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  text(cr, g.x0, L.ganttTop + f * 1.1,
       fmt::format("{}{}, makespan {}", opt.method.empty() ? "" : opt.method + ": ",
                   report.feasible
                       ? "feasible"
                       : fmt::format("infeasible ({} of {} tasks violated)", late, inst.numTasks()),
                   std::isfinite(ms) ? time.length(ms) : std::string("-")),
       f * 1.2);
  drawGanttAxis(cr, inst, g);
  const auto seqs = agentSequences(s, inst.numAgents());
  for (int i = 0; i < inst.numAgents(); ++i) drawGanttRow(cr, inst, s, report, g, i, seqs[i]);
  const GanttLabels& labels = plan.labels;
  for (const auto& p : labels.placed) {
    const bool bad = !report.tasks[p.task].feasible;
    const int agent = s.tasks[p.task].agent;
    setColor(cr, bad ? Rgb{0.7, 0.0, 0.0} : Rgb{0.05, 0.05, 0.05});
    text(cr, p.x, g.top + agent * g.rowH + g.rowH * 0.58, inst.task(p.task).id + (bad ? "!" : ""),
         f * 0.8);
  }
  if (std::isfinite(ms)) {
    const double dash[] = {6.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0);
    setColor(cr, {0.8, 0.0, 0.0});
    cairo_set_line_width(cr, 1.5);
    cairo_move_to(cr, g.gx(ms), g.top - 4);
    cairo_line_to(cr, g.gx(ms), g.axisY);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    const std::string label =
        time.clock ? fmt::format("makespan {} (ends {})", time.length(ms), time.moment(ms))
                   : "makespan " + time.length(ms);
    const double w = textWidth(cr, label, f * 0.85);
    text(cr, std::min(g.gx(ms) + 3, g.x0 + g.labelWidth + g.plotW + 10 - w), g.top - 5, label,
         f * 0.85);
  }
  drawGanttKey(cr, g, labels);
}

// Where the title, the site, its legend and the Gantt chart go; the chart's height includes
// the list of labels too narrow for their boxes.
// With a schedule (and its report), `gantt` gets the chart's plan.
Layout pictureLayout(const Instance& inst, const RenderOptions& opt, const ValidationReport* report,
                     const TimeScale& time, std::optional<GanttPlan>& gantt) {
  const auto& d = inst.data();
  Layout L{};
  L.width = opt.widthPixels;
  L.font = std::clamp(L.width / 100.0, 8.0, 22.0);
  L.margin = std::max(20.0, L.font * 2.5);
  L.titleHeight = opt.ganttOnly ? 0 : L.font * 2.6;
  L.mapTop = L.margin + L.titleHeight;
  L.scale = (L.width - 2 * L.margin) / d.siteWidthMeters;
  L.mapHeight = opt.ganttOnly ? 0 : d.siteHeightMeters * L.scale;
  L.legendTop = L.mapTop + L.mapHeight + L.font;
  L.legendHeight = opt.ganttOnly ? 0 : L.font * (opt.schedule ? 6.5 : 5.0);
  L.rowHeight = std::max(18.0, L.font * 2.0);
  L.ganttTop = opt.ganttOnly ? L.margin * 0.6 : L.legendTop + L.legendHeight;
  L.ganttHeight = 0;
  if (opt.schedule && report) {
    gantt = planGantt(inst, *opt.schedule, *report, L, time);
    L.ganttHeight = L.font * 9 + inst.numAgents() * L.rowHeight +
                    static_cast<double>(gantt->labels.listLines.size()) * L.font * 1.3;
  }
  L.height = L.ganttTop + L.ganttHeight + L.margin * 0.5;
  if (opt.ganttOnly) L.legendTop = L.ganttTop;
  return L;
}

}  // namespace

GanttLabelPlan ganttLabelPlan(const Instance& inst, const RenderOptions& opt) {
  if (!opt.schedule) throw std::invalid_argument("ganttLabelPlan: no schedule");
  const ValidationReport report = validateSchedule(inst, *opt.schedule);
  const TimeScale time = TimeScale::of(inst, opt.timeAxis);
  std::optional<GanttPlan> gantt;
  pictureLayout(inst, opt, &report, time, gantt);
  return {std::move(gantt->labels.place), std::move(gantt->labels.listLines)};
}

void renderInstance(const Instance& given, const std::string& path, const RenderOptions& opt) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".svg" && ext != ".png" && ext != ".pdf")
    throw InputError(path + ": unknown picture format \"" + ext + "\" (use .svg, .png or .pdf)");
  if (opt.ganttOnly && !opt.schedule)
    throw std::invalid_argument("renderInstance: a Gantt chart needs a schedule");
  if (opt.schedule && static_cast<int>(opt.schedule->tasks.size()) != given.numTasks())
    throw std::invalid_argument("renderInstance: the schedule has another number of tasks");
  const bool needPaths = given.hasTravel() && !given.travel().pathsStored && !opt.ganttOnly &&
                         (opt.schedule ? opt.showPaths : opt.allPaths);
  const Instance inst = needPaths ? withStoredPaths(given) : given;
  std::optional<ValidationReport> report;
  if (opt.schedule) report = validateSchedule(inst, *opt.schedule);

  const auto& d = inst.data();
  const TimeScale time = TimeScale::of(inst, opt.timeAxis);
  std::optional<GanttPlan> gantt;
  const Layout L = pictureLayout(inst, opt, report ? &*report : nullptr, time, gantt);
  detail::PictureFile picture(path, L.width, L.height);
  cairo_t* cr = picture.context();
  if (!opt.ganttOnly) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    const std::string title =
        opt.title.empty()
            ? fmt::format("{}: {} agents, {} tasks, {} obstacles, {} order constraints", d.name,
                          inst.numAgents(), inst.numTasks(), d.obstacles.size(), d.order.size())
            : opt.title;
    text(cr, L.margin, L.margin + L.font * 0.6, title, L.font * 1.35);
    const Canvas canvas(inst, L.margin, L.mapTop, L.scale);
    drawSite(cr, inst, canvas, L, opt, report ? &*report : nullptr, time);
    drawScaleBar(cr, inst, canvas, L);
    drawLegend(cr, inst, L, opt, time);
  }
  if (gantt) drawGantt(cr, inst, opt, *report, L, *gantt);
  picture.save();
}

}  // namespace headstart

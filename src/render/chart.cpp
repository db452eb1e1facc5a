#include "headstart/render/chart.hpp"

#include <cairo.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "picture.hpp"

namespace headstart {

Rgb paletteColor(int i) {
  static const Rgb base[] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17},
                             {0.84, 0.15, 0.16}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29},
                             {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50}, {0.74, 0.74, 0.13},
                             {0.09, 0.75, 0.81}};
  if (i < 0) return {0.13, 0.13, 0.13};
  if (i < 10) return base[i];
  // HSL to RGB, hue by the golden angle (the same rule as the viewer's script).
  const double h = std::fmod(i * 137.508 + 325.0, 360.0) / 360.0, s = 0.90;
  const double l = (i % 3 == 0 ? 35 : i % 3 == 1 ? 60 : 80) / 100.0;
  const double q = l < 0.5 ? l * (1 + s) : l + s - l * s, p = 2 * l - q;
  auto channel = [&](double t) {
    t -= std::floor(t);
    if (t < 1.0 / 6) return p + (q - p) * 6 * t;
    if (t < 0.5) return q;
    if (t < 2.0 / 3) return p + (q - p) * (2.0 / 3 - t) * 6;
    return p;
  };
  return {channel(h + 1.0 / 3), channel(h), channel(h - 1.0 / 3)};
}

namespace {

double luminance(Rgb c) {
  auto linear = [](double v) {
    return v <= 0.03928 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  return 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b);
}

}  // namespace

double contrastRatio(Rgb a, Rgb b) {
  const double la = luminance(a), lb = luminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

Rgb textColor(Rgb c, Rgb background, double minRatio) {
  for (double k = 1.0; k > 0.0; k -= 0.05) {
    const Rgb d{c.r * k, c.g * k, c.b * k};
    if (contrastRatio(d, background) >= minRatio) return d;
  }
  return {0, 0, 0};
}

namespace {

void setColor(cairo_t* cr, Rgb c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void label(cairo_t* cr, double x, double y, const std::string& s, double size,
           bool centred = false) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  cairo_move_to(cr, centred ? x - ext.width / 2 : x, y);
  cairo_show_text(cr, s.c_str());
}

double textWidth(cairo_t* cr, const std::string& s, double size) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  return ext.x_advance;
}

// The y axis's label, turned a quarter and centred at (x, y): translate first, so that the
// rotated text is drawn where the axis is.
void verticalLabel(cairo_t* cr, double x, double y, const std::string& s, double size) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -std::numbers::pi / 2);
  label(cr, 0, 0, s, size, true);
  cairo_restore(cr);
}

// A "nice" axis maximum and tick step for values up to `top`.
std::pair<double, double> niceAxis(double top) {
  if (!(top > 0)) return {1.0, 0.25};
  const double magnitude = std::pow(10.0, std::floor(std::log10(top)));
  for (double step : {0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 2.5, 5.0}) {
    const double s = step * magnitude;
    if (top / s <= 6) return {std::ceil(top / s) * s, s};
  }
  return {std::ceil(top / magnitude) * magnitude, magnitude};
}

bool finiteAt(const std::vector<double>& v, std::size_t i) {
  return i < v.size() && std::isfinite(v[i]);
}

// Legend entries in rows that wrap at the picture's width.
void legend(cairo_t* cr, const std::vector<std::string>& names, double left, double y, double right,
            bool lines) {
  double x = left;
  for (std::size_t s = 0; s < names.size(); ++s) {
    const double w = 24 + textWidth(cr, names[s], 11);
    if (x + w > right && x > left) x = left, y += 16;
    setColor(cr, paletteColor(static_cast<int>(s)));
    if (lines) {
      cairo_set_line_width(cr, 2.5);
      cairo_move_to(cr, x, y - 4);
      cairo_line_to(cr, x + 14, y - 4);
      cairo_stroke(cr);
    } else {
      cairo_rectangle(cr, x, y - 10, 12, 12);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    label(cr, x + 18, y, names[s], 11);
    x += w + 12;
  }
}

}  // namespace

void renderBarChart(const BarChart& chart, const std::string& path, int widthPixels,
                    int heightPixels) {
  const double W = widthPixels, H = heightPixels;
  detail::PictureFile picture(path, W, H);
  cairo_t* cr = picture.context();

  const double left = 80, right = 20, top = 50, bottom = 100;
  const double plotW = W - left - right, plotH = H - top - bottom;
  double maxValue = 0.0;
  for (const auto& s : chart.series)
    for (std::size_t c = 0; c < s.value.size(); ++c) {
      if (finiteAt(s.value, c)) maxValue = std::max(maxValue, s.value[c]);
      if (finiteAt(s.high, c)) maxValue = std::max(maxValue, s.high[c]);
    }
  const auto [axisMax, step] = niceAxis(maxValue);

  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  label(cr, W / 2, 28, chart.title, 16, true);
  cairo_set_line_width(cr, 1.0);
  for (double v = 0; v <= axisMax + 1e-9; v += step) {
    const double y = top + plotH * (1 - v / axisMax);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, y);
    cairo_line_to(cr, left + plotW, y);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string tick = fmt::format("{:.3g}", v);
    label(cr, left - 8 - textWidth(cr, tick, 11), y + 4, tick, 11);
  }
  verticalLabel(cr, 22, top + plotH / 2, chart.yLabel, 12);

  const std::size_t nc = chart.categories.size(),
                    ns = std::max<std::size_t>(1, chart.series.size());
  const double groupW = plotW / static_cast<double>(std::max<std::size_t>(1, nc));
  const double barW = groupW * 0.7 / static_cast<double>(ns);
  // Category names shrink to fit their group, and alternate rows when still too wide.
  const double categorySize = std::clamp(groupW / 7.0, 8.0, 11.0);
  bool stagger = false;
  for (const auto& c : chart.categories)
    stagger = stagger || textWidth(cr, c, categorySize) > groupW * 0.95;
  for (std::size_t c = 0; c < nc; ++c) {
    const double gx = left + groupW * static_cast<double>(c) + groupW * 0.15;
    for (std::size_t s = 0; s < chart.series.size(); ++s) {
      const auto& series = chart.series[s];
      if (!finiteAt(series.value, c)) continue;
      const double v = series.value[c];
      const double x = gx + barW * static_cast<double>(s);
      const double y = top + plotH * (1 - v / axisMax);
      setColor(cr, paletteColor(static_cast<int>(s)));
      cairo_rectangle(cr, x, y, barW * 0.92, top + plotH - y);
      cairo_fill(cr);
      double labelY = y;
      if (finiteAt(series.low, c) && finiteAt(series.high, c) && series.high[c] > series.low[c]) {
        const double y1 = top + plotH * (1 - std::max(0.0, series.low[c]) / axisMax),
                     y2 = top + plotH * (1 - series.high[c] / axisMax);
        const double cx = x + barW * 0.46;
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_set_line_width(cr, 1.4);
        cairo_move_to(cr, cx, y1);
        cairo_line_to(cr, cx, y2);
        cairo_move_to(cr, cx - 5, y1);
        cairo_line_to(cr, cx + 5, y1);
        cairo_move_to(cr, cx - 5, y2);
        cairo_line_to(cr, cx + 5, y2);
        cairo_stroke(cr);
        labelY = std::min(labelY, y2);
      }
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      label(cr, x + barW * 0.46, labelY - 4, fmt::format("{:.3g}", v), 9, true);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    label(cr, left + groupW * (static_cast<double>(c) + 0.5),
          top + plotH + 16 + (stagger && c % 2 ? 13 : 0), chart.categories[c], categorySize, true);
  }
  std::vector<std::string> names;
  for (const auto& s : chart.series) names.push_back(s.name);
  legend(cr, names, left, H - 42, W - right, false);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  label(cr, W - right - textWidth(cr, chart.whiskers, 10), H - 12, chart.whiskers, 10);
  picture.save();
}

void renderLineChart(const LineChart& chart, const std::string& path, int widthPixels,
                     int heightPixels) {
  const double W = widthPixels, H = heightPixels;
  detail::PictureFile picture(path, W, H);
  cairo_t* cr = picture.context();
  const double left = 80, right = 20, top = 50, bottom = 90;
  const double plotW = W - left - right, plotH = H - top - bottom;

  double xMin = INFINITY, xMax = -INFINITY, yMax = chart.yMax;
  for (const auto& s : chart.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || (chart.logX && s.x[i] <= 0)) continue;
      xMin = std::min(xMin, s.x[i]);
      xMax = std::max(xMax, s.x[i]);
      if (std::isnan(chart.yMax) && finiteAt(s.y, i)) yMax = std::max(yMax, s.y[i]);
    }
  if (!(xMax > xMin)) xMin = chart.logX ? 0.1 : 0.0, xMax = 1.0;
  if (!(yMax > chart.yMin)) yMax = chart.yMin + 1;
  auto fx = [&](double x) {
    const double f =
        chart.logX ? (std::log10(x) - std::log10(xMin)) / (std::log10(xMax) - std::log10(xMin))
                   : (x - xMin) / (xMax - xMin);
    return left + plotW * f;
  };
  auto fy = [&](double y) { return top + plotH * (1 - (y - chart.yMin) / (yMax - chart.yMin)); };

  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  label(cr, W / 2, 28, chart.title, 16, true);
  cairo_set_line_width(cr, 1.0);
  const auto [yTop, yStep] = niceAxis(yMax - chart.yMin);
  (void)yTop;
  for (double v = chart.yMin; v <= yMax + 1e-9; v += yStep) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, fy(v));
    cairo_line_to(cr, left + plotW, fy(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string tick = fmt::format("{:.3g}", v);
    label(cr, left - 8 - textWidth(cr, tick, 11), fy(v) + 4, tick, 11);
  }
  // x ticks: powers of ten (and 2, 5 between) on a log axis, nice steps otherwise.
  std::vector<double> ticks;
  if (chart.logX) {
    for (double d = std::pow(10.0, std::floor(std::log10(xMin))); d <= xMax * 1.0001; d *= 10)
      for (double f : {1.0, 2.0, 5.0})
        if (d * f >= xMin * 0.9999 && d * f <= xMax * 1.0001) ticks.push_back(d * f);
  } else {
    const auto [xTop, xStep] = niceAxis(xMax - xMin);
    (void)xTop;
    for (double v = xMin; v <= xMax + 1e-9; v += xStep) ticks.push_back(v);
  }
  for (double t : ticks) {
    cairo_set_source_rgb(cr, 0.92, 0.92, 0.92);
    cairo_move_to(cr, fx(t), top);
    cairo_line_to(cr, fx(t), top + plotH);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    label(cr, fx(t), top + plotH + 16, fmt::format("{:g}", t), 11, true);
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  label(cr, left + plotW / 2, top + plotH + 36, chart.xLabel, 12, true);
  verticalLabel(cr, 22, top + plotH / 2, chart.yLabel, 12);

  cairo_save(cr);
  cairo_rectangle(cr, left, top, plotW, plotH);
  cairo_clip(cr);
  std::vector<std::size_t> order;  // the series on top last; the legend keeps their colours
  for (std::size_t s = 0; s < chart.series.size(); ++s)
    if (!chart.series[s].onTop) order.push_back(s);
  for (std::size_t s = 0; s < chart.series.size(); ++s)
    if (chart.series[s].onTop) order.push_back(s);
  for (const std::size_t s : order) {
    const auto& series = chart.series[s];
    const Rgb col = paletteColor(static_cast<int>(s));
    if (series.low.size() == series.x.size() && series.high.size() == series.x.size() &&
        !series.x.empty()) {
      setColor(cr, col, 0.10);
      cairo_move_to(cr, fx(series.x[0]), fy(series.high[0]));
      for (std::size_t i = 1; i < series.x.size(); ++i)
        cairo_line_to(cr, fx(series.x[i]), fy(series.high[i]));
      for (std::size_t i = series.x.size(); i-- > 0;)
        cairo_line_to(cr, fx(series.x[i]), fy(series.low[i]));
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    bool started = false;
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      if (!finiteAt(series.y, i) || (chart.logX && series.x[i] <= 0)) continue;
      if (!started)
        cairo_move_to(cr, fx(series.x[i]), fy(series.y[i])), started = true;
      else
        cairo_line_to(cr, fx(series.x[i]), fy(series.y[i]));
    }
    if (series.onTop) {  // a white edge first, then the line itself, wider
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_set_line_width(cr, 6.0);
      cairo_stroke_preserve(cr);
      setColor(cr, col);
      cairo_set_line_width(cr, 3.2);
    } else {
      setColor(cr, col);
      cairo_set_line_width(cr, 2.2);
    }
    cairo_stroke(cr);
  }
  cairo_restore(cr);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_rectangle(cr, left, top, plotW, plotH);
  cairo_stroke(cr);
  std::vector<std::string> names;
  for (const auto& s : chart.series) names.push_back(s.name);
  legend(cr, names, left, H - 30, W - right, true);
  picture.save();
}

}  // namespace headstart

#include "headstart/render/chart.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "headstart/core/error.hpp"
#include "picture.hpp"

namespace headstart {

namespace {

struct Color {
  double r, g, b;
};
const Color kSeriesColors[] = {
    {0.20, 0.45, 0.70}, {0.90, 0.55, 0.15}, {0.30, 0.65, 0.35}, {0.70, 0.30, 0.55}};

void label(cairo_t* cr, double x, double y, const std::string& s, double size,
           bool centred = false) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  cairo_move_to(cr, centred ? x - ext.width / 2 : x, y);
  cairo_show_text(cr, s.c_str());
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

}  // namespace

void renderBarChart(const BarChart& chart, const std::string& path, int widthPixels,
                    int heightPixels) {
  const double W = widthPixels, H = heightPixels;
  detail::PictureFile picture(path, W, H);
  cairo_t* cr = picture.context();

  const double left = 80, right = 20, top = 50, bottom = 90;
  const double plotW = W - left - right, plotH = H - top - bottom;
  double maxValue = 0.0;
  for (const auto& s : chart.series)
    for (std::size_t c = 0; c < s.means.size(); ++c)
      if (std::isfinite(s.means[c]))
        maxValue = std::max(
            maxValue,
            s.means[c] + (c < s.errors.size() && std::isfinite(s.errors[c]) ? s.errors[c] : 0.0));
  const auto [axisMax, step] = niceAxis(maxValue);

  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  label(cr, W / 2, 28, chart.title, 16, true);
  // Axis and grid.
  cairo_set_line_width(cr, 1.0);
  for (double v = 0; v <= axisMax + 1e-9; v += step) {
    const double y = top + plotH * (1 - v / axisMax);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, y);
    cairo_line_to(cr, left + plotW, y);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    label(cr, left - 45, y + 4, fmt::format("{:.3g}", v), 11);
  }
  cairo_save(cr);
  cairo_move_to(cr, 20, top + plotH / 2);
  cairo_rotate(cr, -M_PI / 2);
  label(cr, 0, 0, chart.yLabel, 12, true);
  cairo_restore(cr);

  const std::size_t nc = chart.categories.size(),
                    ns = std::max<std::size_t>(1, chart.series.size());
  const double groupW = plotW / static_cast<double>(std::max<std::size_t>(1, nc));
  const double barW = groupW * 0.7 / static_cast<double>(ns);
  for (std::size_t c = 0; c < nc; ++c) {
    const double gx = left + groupW * static_cast<double>(c) + groupW * 0.15;
    for (std::size_t s = 0; s < chart.series.size(); ++s) {
      const auto& series = chart.series[s];
      if (c >= series.means.size() || !std::isfinite(series.means[c])) continue;
      const double v = series.means[c];
      const double x = gx + barW * static_cast<double>(s);
      const double y = top + plotH * (1 - v / axisMax);
      const Color col = kSeriesColors[s % 4];
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
      cairo_rectangle(cr, x, y, barW * 0.92, top + plotH - y);
      cairo_fill(cr);
      if (c < series.errors.size() && std::isfinite(series.errors[c]) && series.errors[c] > 0) {
        const double e = series.errors[c];
        const double y1 = top + plotH * (1 - std::max(0.0, v - e) / axisMax),
                     y2 = top + plotH * (1 - (v + e) / axisMax);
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
      }
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      label(cr, x + barW * 0.46,
            y - 4 - (c < series.errors.size() && std::isfinite(series.errors[c]) ? 0 : 0),
            fmt::format("{:.3g}", v), 9, true);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    label(cr, left + groupW * (static_cast<double>(c) + 0.5), top + plotH + 18, chart.categories[c],
          11, true);
  }
  // Legend.
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const Color col = kSeriesColors[s % 4];
    const double lx = left + 10 + 150 * static_cast<double>(s), ly = H - 30;
    cairo_set_source_rgb(cr, col.r, col.g, col.b);
    cairo_rectangle(cr, lx, ly - 10, 12, 12);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    label(cr, lx + 18, ly, chart.series[s].name, 11);
  }
  label(cr, W - right - 230, H - 30, "bars: mean; whiskers: one standard deviation", 10);
  picture.save();
}

}  // namespace headstart

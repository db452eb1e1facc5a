// Charts drawn with Cairo as SVG, PNG or PDF (by extension), written atomically: bar charts
// with whiskers (the paper's Fig. 3, optimisation time, and Fig. 4, quality score, as
// medians with interquartile ranges) and line charts with bands (primal gap over time).
#pragma once

#include <string>
#include <vector>

namespace headstart {

struct BarSeries {
  std::string name;           ///< legend entry (e.g. a formulation)
  std::vector<double> value;  ///< bar height, one per category; NaN leaves a gap
  std::vector<double> low;    ///< whisker ends (e.g. quartiles); NaN or empty: no whisker
  std::vector<double> high;
};

struct BarChart {
  std::string title;
  std::string yLabel;
  std::string whiskers = "bars: median; whiskers: interquartile range";  ///< the key's text
  std::vector<std::string> categories;                                   ///< e.g. methods
  std::vector<BarSeries> series;
};

void renderBarChart(const BarChart& chart, const std::string& path, int widthPixels = 900,
                    int heightPixels = 500);

struct LineSeries {
  std::string name;
  std::vector<double> x, y;       ///< same length
  std::vector<double> low, high;  ///< a shaded band (empty: none)
  /// Drawn after the others, wider and with a white edge, so that lines lying on it (or under
  /// it) cannot hide it: the reference a chart compares with (bench's cold solve).
  bool onTop = false;
};

struct LineChart {
  std::string title, xLabel, yLabel;
  bool logX = false;  ///< a logarithmic x axis (x must be > 0)
  double yMin = 0.0;  ///< the y axis's range; NaN yMax: from the data
  double yMax = 1.0;
  std::vector<LineSeries> series;
};

void renderLineChart(const LineChart& chart, const std::string& path, int widthPixels = 900,
                     int heightPixels = 500);

/// The colour of series or agent `i`: ten qualitative colours, then golden-angle hues at
/// three lightnesses (chosen so that no two of the first 30 are closer than 0.2 in RGB). r, g, b in
/// [0, 1].
struct Rgb {
  double r, g, b;
};
Rgb paletteColor(int i);

/// WCAG 2's contrast ratio of two colours (1 to 21; text wants 4.5, large text 3).
double contrastRatio(Rgb a, Rgb b);
/// `c` darkened (towards black, keeping its hue) until it reads on `background` with at least
/// `minRatio`: agents' names and states written in their colour (yellow and beige on white
/// are unreadable as they are). The viewer's script has the same rule.
Rgb textColor(Rgb c, Rgb background = {1, 1, 1}, double minRatio = 4.5);

}  // namespace headstart

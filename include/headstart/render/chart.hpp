// Bar charts with error bars (mean and standard deviation per category), drawn with Cairo as
// SVG, PNG or PDF: the paper's Fig. 3 (optimisation time) and Fig. 4 (quality score).
#pragma once

#include <string>
#include <vector>

namespace headstart {

struct BarSeries {
  std::string name;            ///< legend entry (e.g. a formulation)
  std::vector<double> means;   ///< one per category; NaN leaves a gap
  std::vector<double> errors;  ///< standard deviations, same length
};

struct BarChart {
  std::string title;
  std::string yLabel;
  std::vector<std::string> categories;  ///< e.g. methods
  std::vector<BarSeries> series;
};

/// Writes the chart atomically; the format follows the extension (.svg, .png, .pdf).
void renderBarChart(const BarChart& chart, const std::string& path, int widthPixels = 900,
                    int heightPixels = 500);

}  // namespace headstart

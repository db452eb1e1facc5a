// The statistics every summary uses, defined once: on an empty sample each is NaN (written
// as null in JSON records), never a number that looks measured.
#pragma once

#include <vector>

namespace headstart {

/// The middle value (the mean of the two middle ones for an even count).
double median(std::vector<double> values);
/// The q-quantile, 0 <= q <= 1, by linear interpolation between the order statistics.
double quantile(std::vector<double> values, double q);
double mean(const std::vector<double>& values);
/// The sample standard deviation (n - 1); 0 for fewer than two values.
double stddev(const std::vector<double>& values);

}  // namespace headstart

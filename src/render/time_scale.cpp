// How pictures and the viewer show times: seconds, the import's minutes or hours, or the
// import's clock times (render.hpp, TimeScale).
#include <fmt/format.h>
#include <cmath>

#include "headstart/io/import.hpp"
#include "headstart/render/render.hpp"

namespace headstart {

namespace {

TimeScale inUnit(TimeUnit unit) {
  TimeScale s;
  s.unitName = enumName(unit);
  s.unitSeconds = unit == TimeUnit::Hours ? 3600.0 : unit == TimeUnit::Minutes ? 60.0 : 1.0;
  return s;
}

// The number as short as it reads well: 12, 12.5, 0.25.
std::string shortNumber(double v) {
  if (std::abs(v - std::round(v)) < 1e-9) return fmt::format("{:.0f}", v);
  if (std::abs(v * 10 - std::round(v * 10)) < 1e-6) return fmt::format("{:.1f}", v);
  return fmt::format("{:.2f}", v);
}

}  // namespace

TimeScale TimeScale::of(const Instance& instance, TimeAxis axis) {
  const auto imported = importedTime(instance.data().provenance);
  switch (axis) {
    case TimeAxis::Seconds:
      return inUnit(TimeUnit::Seconds);
    case TimeAxis::Minutes:
      return inUnit(TimeUnit::Minutes);
    case TimeAxis::Hours:
      return inUnit(TimeUnit::Hours);
    case TimeAxis::Clock: {
      TimeScale s = inUnit(imported ? imported->unit : TimeUnit::Seconds);
      s.clock = true;
      s.originSeconds = imported ? imported->originSeconds : 0.0;
      return s;
    }
    case TimeAxis::Auto:
      break;
  }
  if (!imported) return inUnit(TimeUnit::Seconds);
  TimeScale s = inUnit(imported->unit);
  if (imported->originSeconds > 0) {
    s.clock = true;
    s.originSeconds = imported->originSeconds;
  }
  return s;
}

std::string TimeScale::moment(double seconds) const {
  if (!clock) return shortNumber(seconds / unitSeconds);
  const long long whole = std::llround(originSeconds + seconds);
  if (whole % 60 == 0) return fmt::format("{:02}:{:02}", whole / 3600, whole / 60 % 60);
  return clockText(static_cast<double>(whole));
}

std::string TimeScale::length(double seconds) const {
  return fmt::format("{:.1f} {}", seconds / unitSeconds, unitName);
}

std::string TimeScale::axisTitle() const {
  return clock ? "clock time" : "time (" + unitName + ")";
}

double TimeScale::tickStep(double horizonSeconds) const {
  const double raw = std::max(horizonSeconds, 1e-9) / 8;
  if (clock) {  // round clock steps: 1, 2, 5, 10, 15, 30 minutes, 1, 2, 3, 6, 12 hours
    for (double m : {1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0, 180.0, 360.0, 720.0})
      if (m * 60 >= raw * 0.77) return m * 60;
    return 1440.0 * 60;
  }
  const double inUnit = raw / unitSeconds;
  const double mag = std::pow(10.0, std::floor(std::log10(inUnit)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag <= inUnit * 1.3) step = m * mag;
  return step * unitSeconds;
}

double TimeScale::firstTick(double step) const {
  if (!clock) return 0.0;
  const double next = std::ceil(originSeconds / step - 1e-9) * step;
  return next - originSeconds;
}

}  // namespace headstart

#include "headstart/core/error.hpp"

#include <fmt/format.h>
#include <cmath>

namespace headstart {

void failField(const std::string& field, const std::string& message) {
  throw InputError(field + ": " + message);
}

std::string formatNumber(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "infinity" : "-infinity";
  return fmt::format("{}", value);
}

}  // namespace headstart

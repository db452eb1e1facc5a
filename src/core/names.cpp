#include "headstart/core/names.hpp"

#include <algorithm>

namespace headstart {

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearestName(std::string_view word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t bestD = std::max<std::size_t>(2, word.size() / 4) + 1;
  for (const auto& n : names)
    if (const std::size_t d = editDistance(word, n); d < bestD) bestD = d, best = n;
  return best;
}

std::string didYouMean(std::string_view word, const std::vector<std::string>& names) {
  const std::string n = nearestName(word, names);
  return n.empty() ? std::string() : " (did you mean " + n + "?)";
}

}  // namespace headstart

#include <ostream>

#include "headstart/core/stop_reason.hpp"

namespace headstart {

std::ostream& operator<<(std::ostream& out, StopReason reason) {
  return out << enumName(reason);
}

}  // namespace headstart

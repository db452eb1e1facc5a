#include "headstart/milp/model.hpp"

#include <cmath>

namespace headstart {

int MilpModel::addColumn(std::string name, double lower, double upper, double objective,
                         bool integer) {
  columns.push_back({std::move(name), lower, upper, objective, integer});
  return static_cast<int>(columns.size()) - 1;
}

void MilpModel::addRow(std::string name, std::vector<std::pair<int, double>> terms, double lower,
                       double upper) {
  MilpRow row;
  row.name = std::move(name);
  row.lower = lower;
  row.upper = upper;
  for (auto [c, v] : terms) {
    if (v == 0.0) continue;
    row.columns.push_back(c);
    row.coefficients.push_back(v);
  }
  rows.push_back(std::move(row));
}

int MilpModel::numIntegers() const {
  int n = 0;
  for (const auto& c : columns) n += c.integer;
  return n;
}

std::size_t MilpModel::numNonzeros() const {
  std::size_t n = 0;
  for (const auto& r : rows) n += r.columns.size();
  return n;
}

double MilpModel::objectiveValue(const std::vector<double>& x) const {
  double v = 0.0;
  for (std::size_t c = 0; c < columns.size(); ++c) v += columns[c].objective * x[c];
  return v;
}

std::pair<double, std::string> MilpModel::worstViolation(const std::vector<double>& x) const {
  double worst = 0.0;
  std::string where;
  auto consider = [&](double v, const std::string& name) {
    if (v > worst) worst = v, where = name;
  };
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const auto& col = columns[c];
    consider(col.lower - x[c], col.name + " (lower bound)");
    consider(x[c] - col.upper, col.name + " (upper bound)");
    if (col.integer) consider(std::abs(x[c] - std::round(x[c])), col.name + " (integrality)");
  }
  for (const auto& row : rows) {
    double a = 0.0;
    for (std::size_t e = 0; e < row.columns.size(); ++e)
      a += row.coefficients[e] * x[row.columns[e]];
    const double scale = 1.0 + std::abs(row.lower == -kInf ? 0.0 : row.lower) * 1e-9;
    consider((row.lower - a) / scale, row.name);
    consider((a - row.upper) / scale, row.name);
  }
  return {worst, where};
}

}  // namespace headstart

// A solver-neutral mixed-integer linear program: named columns and rows with bounds. The
// scheduling formulation builds one; each solver backend loads it into its own library.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace headstart {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct MilpColumn {
  std::string name;
  double lower = 0.0;
  double upper = kInf;
  double objective = 0.0;
  bool integer = false;
};

struct MilpRow {
  std::string name;
  std::vector<int> columns;
  std::vector<double> coefficients;
  double lower = -kInf;
  double upper = kInf;
};

struct MilpModel {
  std::vector<MilpColumn> columns;
  std::vector<MilpRow> rows;

  int addColumn(std::string name, double lower, double upper, double objective, bool integer);
  void addRow(std::string name, std::vector<std::pair<int, double>> terms, double lower,
              double upper);

  int numIntegers() const;
  std::size_t numNonzeros() const;
  double objectiveValue(const std::vector<double>& x) const;

  /// The largest violation of a bound, integrality or row by x (0 when x is feasible), and
  /// the name of the worst offender.
  std::pair<double, std::string> worstViolation(const std::vector<double>& x) const;
};

/// A (possibly partial) assignment of values to columns: what a warm start hands a solver.
using MilpStart = std::vector<std::pair<int, double>>;

}  // namespace headstart

#include "headstart/milp/solver.hpp"

#include <CbcConfig.h>
#include <fmt/format.h>
#include <glpk.h>
#include <CoinMpsIO.hpp>
#include <CoinPackedMatrix.hpp>
#include <OsiClpSolverInterface.hpp>

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "solvers.hpp"

namespace headstart {

const char* toString(SolveStatus s) {
  return enumName(s);
}

std::string solverVersions() {
  const std::string highs = highsVersion();
  const std::string cpsat = cpsatVersion();
  return fmt::format(
      "CBC {}, GLPK {}, HiGHS {}, CP-SAT {}", CBC_VERSION, glp_version(),
      highs.empty() ? "not installed (" + highsUnavailable() + ")" : highs,
      cpsat.empty() ? "not installed (" + cpsatUnavailable() + ")" : "(OR-Tools " + cpsat + ")");
}

std::unique_ptr<MilpSolver> makeSolver(const std::string& name, bool isolate) {
  std::unique_ptr<MilpSolver> s;
  if (name == "cbc") s = detail::makeCbcSolver();
  if (name == "glpk") s = detail::makeGlpkSolver();
  if (s && isolate) s = detail::isolated(std::move(s));
  if (name == "highs") s = detail::makeHighsSolver();  // a process of its own already
  return s;
}

namespace detail {
void loadIntoClp(const MilpModel& m, OsiClpSolverInterface& osi) {
  const int n = static_cast<int>(m.columns.size());
  std::vector<double> colLb(n), colUb(n), obj(n), rowLb(m.rows.size()), rowUb(m.rows.size());
  for (int c = 0; c < n; ++c) {
    colLb[c] = m.columns[c].lower;
    colUb[c] = m.columns[c].upper == kInf ? COIN_DBL_MAX : m.columns[c].upper;
    obj[c] = m.columns[c].objective;
  }
  // Row-ordered arrays in one go: appending rows one by one reallocates (quadratic time).
  std::vector<double> elements;
  std::vector<int> indices, lengths;
  std::vector<CoinBigIndex> starts;
  elements.reserve(m.numNonzeros());
  indices.reserve(m.numNonzeros());
  for (std::size_t r = 0; r < m.rows.size(); ++r) {
    const MilpRow& row = m.rows[r];
    starts.push_back(static_cast<CoinBigIndex>(elements.size()));
    lengths.push_back(static_cast<int>(row.columns.size()));
    elements.insert(elements.end(), row.coefficients.begin(), row.coefficients.end());
    indices.insert(indices.end(), row.columns.begin(), row.columns.end());
    rowLb[r] = row.lower == -kInf ? -COIN_DBL_MAX : row.lower;
    rowUb[r] = row.upper == kInf ? COIN_DBL_MAX : row.upper;
  }
  const CoinPackedMatrix matrix(false, n, static_cast<int>(m.rows.size()),
                                static_cast<CoinBigIndex>(elements.size()), elements.data(),
                                indices.data(), starts.data(), lengths.data());
  osi.messageHandler()->setLogLevel(0);
  osi.loadProblem(matrix, colLb.data(), colUb.data(), obj.data(), rowLb.data(), rowUb.data());
  for (int c = 0; c < n; ++c) {
    if (m.columns[c].integer) osi.setInteger(c);
    osi.setColName(c, m.columns[c].name);
  }
  for (std::size_t r = 0; r < m.rows.size(); ++r)
    osi.setRowName(static_cast<int>(r), m.rows[r].name);
}

void reportWhileSilent(const SolverOptions& options, const ProgressEvent& last, double now,
                       double& lastReport) {
  if (!options.onProgress || now - lastReport < 1.5 * options.progressIntervalSeconds) return;
  lastReport = now;
  ProgressEvent event = last;
  event.seconds = now;
  options.onProgress(event);
}

void finishTimes(SolveResult& result) {
  if (result.trajectory.empty()) return;
  result.secondsToFirst = result.trajectory.front().seconds;
  result.secondsToBest = result.trajectory.back().seconds;
}
}  // namespace detail

void writeModelFile(const MilpModel& m, const std::string& path) {
  // "-" writes MPS to standard output.
  const std::string ext = path == "-" ? ".mps" : std::filesystem::path(path).extension().string();
  if (ext != ".mps" && ext != ".lp")
    throw InputError(path + ": unknown model format \"" + ext + "\" (use .mps or .lp)");
  const int n = static_cast<int>(m.columns.size());
  OsiClpSolverInterface osi;
  detail::loadIntoClp(m, osi);
  std::vector<std::string> colNames, rowNames;
  for (int c = 0; c < n; ++c) colNames.push_back(m.columns[c].name);
  for (const auto& r : m.rows) rowNames.push_back(r.name);
  // COIN's writers neither report write errors nor write atomically: write into a private
  // temporary folder, check that the file is complete, then hand it to writeFileAtomic,
  // which checks every write and resolves symlinks, devices and "-".
  namespace fs = std::filesystem;
  std::string dirTemplate = (fs::temp_directory_path() / "headstart-model-XXXXXX").string();
  if (!::mkdtemp(dirTemplate.data()))
    throw InputError("cannot write " + path + ": no temporary folder: " + std::strerror(errno));
  const fs::path dir(dirTemplate);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  const std::string tmp = (dir / ("model" + ext)).string();
  std::vector<const char*> cn, rn;
  for (auto& s : colNames) cn.push_back(s.c_str());
  for (auto& s : rowNames) rn.push_back(s.c_str());
  rn.push_back("objective");  // the LP writer takes the objective's name after the rows
  try {
    if (ext == ".mps") {
      CoinMpsIO writer;
      std::vector<char> integer(n);
      for (int c = 0; c < n; ++c) integer[c] = m.columns[c].integer;
      writer.setMpsData(*osi.getMatrixByRow(), COIN_DBL_MAX, osi.getColLower(), osi.getColUpper(),
                        osi.getObjCoefficients(), integer.data(), osi.getRowLower(),
                        osi.getRowUpper(), colNames, rowNames);
      writer.setProblemName("headstart");
      if (writer.writeMps(tmp.c_str(), 0, 1, 2) != 0)
        throw InputError("cannot write " + path + ": the MPS writer failed");
    } else {
      osi.writeLpNative(tmp.c_str(), rn.data(), cn.data(), 1e-12, 10, 15, 1.0, true);
    }
  } catch (const CoinError& e) {
    throw InputError("cannot write " + path + ": " + e.message());
  }
  const std::string content = readFile(tmp);
  // Both formats end with a fixed last line; a short file means the writer ran out of space.
  const std::string trailer = ext == ".mps" ? "ENDATA" : "End";
  const auto last = content.find_last_not_of("\r\n ");
  if (last == std::string::npos || last + 1 < trailer.size() ||
      content.compare(last + 1 - trailer.size(), trailer.size(), trailer) != 0)
    throw InputError("cannot write " + path + ": the model file came out incomplete (disk full?)");
  writeFileAtomic(path, content);
}

}  // namespace headstart

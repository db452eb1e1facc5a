// headstart-highs: one MILP solve per process with native HiGHS (the C API of highsbox's
// libhighs.so), for `--solver highs`. src/milp/highs_solver.cpp starts it and is its only
// client; a crash in HiGHS ends this process only, and the parent names it.
//
// Input, on standard input: one line of JSON (the sizes and the solver's settings), then the
// model's arrays as little-endian binary, in this order: column costs, lower and upper bounds
// (f64 each), integrality (i32), row lower and upper bounds (f64), the row-wise matrix's
// starts (i32, rows + 1), column indices (i32) and values (f64); then the start: dense (f64
// per column) or sparse (i32 indices, f64 values), or nothing.
//
// Output, on file descriptor 4: frames of a u32 kind, a u32 byte length and the payload:
//   1 an incumbent: f64 seconds, objective, bound, then one f64 per column
//   2 progress: f64 seconds, objective, bound, nodes
//   3 the result: JSON
//   4 the final solution: one f64 per column
// File descriptor 3 is the control socket, non-blocking: any byte there, or its end, asks the
// solve to stop (HiGHS returns its best at its next interrupt check). Standard output and
// standard error carry HiGHS's log (with `log: 1`) and this program's errors.
//
// `headstart-highs --version` prints the HiGHS version and exits.
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "frames.hpp"
#include "interfaces/highs_c_api.h"

namespace {

using headstart::worker::seconds;
using headstart::worker::writeFrame;

std::string readAll(int fd) {
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) throw std::runtime_error(std::string("read the model: ") + std::strerror(errno));
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

class Cursor {
 public:
  Cursor(const std::string& bytes, std::size_t at) : bytes_(bytes), at_(at) {}
  template <class T>
  std::vector<T> take(std::size_t count) {
    const std::size_t size = count * sizeof(T);
    if (at_ + size > bytes_.size()) throw std::runtime_error("the model arrived truncated");
    std::vector<T> out(count);
    if (size) std::memcpy(out.data(), bytes_.data() + at_, size);
    at_ += size;
    return out;
  }

 private:
  const std::string& bytes_;
  std::size_t at_;
};

struct State {
  bool logToStderr = false;
  bool haveStart = false;
  double progressInterval = 0.0;
  double lastProgress = 0.0;
  double lastControlCheck = -1.0;
  bool stopAsked = false;
  double bestObjective = std::numeric_limits<double>::infinity();
  double bestBound = -std::numeric_limits<double>::infinity();
  double nodes = 0.0;
  bool startAccepted = false;
  bool startCompleting = false;
  double startCost = std::numeric_limits<double>::quiet_NaN();
};

bool stopRequested(State& s) {
  if (s.stopAsked) return true;
  const double now = seconds();
  if (now - s.lastControlCheck < 0.02) return false;
  s.lastControlCheck = now;
  char buf[64];
  const ssize_t n = ::read(3, buf, sizeof buf);
  if (n >= 0 || (errno != EAGAIN && errno != EINTR)) s.stopAsked = true;  // a byte, or its end
  return s.stopAsked;
}

void progress(State& s, const HighsCallbackDataOut* d) {
  if (!d) return;
  if (std::isfinite(d->mip_dual_bound)) s.bestBound = std::max(s.bestBound, d->mip_dual_bound);
  s.nodes = static_cast<double>(d->mip_node_count);
  const double t = seconds();
  if (s.progressInterval > 0 && t - s.lastProgress >= s.progressInterval) {
    s.lastProgress = t;
    writeFrame(2, std::vector<double>{t, s.bestObjective, s.bestBound, s.nodes});
  }
}

void callback(int type, const char* message, const HighsCallbackDataOut* out,
              HighsCallbackDataIn* in, void* user) {
  State& s = *static_cast<State*>(user);
  if (type == kHighsCallbackLogging) {
    if (!message) return;
    if (s.logToStderr) std::fputs(message, stderr);
    if (!s.haveStart) return;
    static const std::regex feasible(
        "MIP start solution is feasible, objective value is\\s*(\\S+)");
    std::cmatch m;
    if (std::regex_search(message, m, feasible)) {
      s.startAccepted = true;
      s.startCost = std::strtod(m[1].str().c_str(), nullptr);
    }
    if (std::strstr(message, "Attempting to find feasible solution")) s.startCompleting = true;
  } else if (type == kHighsCallbackSimplexInterrupt || type == kHighsCallbackIpmInterrupt ||
             type == kHighsCallbackMipInterrupt) {
    if (in && stopRequested(s)) in->user_interrupt = 1;
    if (type == kHighsCallbackMipInterrupt) progress(s, out);
  } else if (type == kHighsCallbackMipLogging) {
    progress(s, out);
  } else if (type == kHighsCallbackMipImprovingSolution && out && out->mip_solution) {
    if (std::isfinite(out->mip_dual_bound))
      s.bestBound = std::max(s.bestBound, out->mip_dual_bound);
    s.bestObjective = out->objective_function_value;
    std::vector<double> v{seconds(), s.bestObjective, s.bestBound};
    v.insert(v.end(), out->mip_solution, out->mip_solution + out->mip_solution_size);
    writeFrame(1, v);
  }
}

int solve() {
  const std::string bytes = readAll(0);
  const std::size_t newline = bytes.find('\n');
  if (newline == std::string::npos) throw std::runtime_error("no settings line");
  const nlohmann::json s = nlohmann::json::parse(bytes.substr(0, newline));
  Cursor cur(bytes, newline + 1);
  const auto n = s.at("numCols").get<std::size_t>(), m = s.at("numRows").get<std::size_t>();
  const auto nnz = s.at("nnz").get<std::size_t>();
  const auto cost = cur.take<double>(n), lower = cur.take<double>(n), upper = cur.take<double>(n);
  const auto integrality = cur.take<int32_t>(n);
  const auto rowLower = cur.take<double>(m), rowUpper = cur.take<double>(m);
  const auto starts = cur.take<int32_t>(m + 1);
  const auto indices = cur.take<int32_t>(nnz);
  const auto values = cur.take<double>(nnz);
  const std::string startKind = s.value("start", "none");
  std::vector<double> dense, sparseValue;
  std::vector<int32_t> sparseIndex;
  if (startKind == "dense") dense = cur.take<double>(n);
  if (startKind == "sparse") {
    const auto k = s.at("startCount").get<std::size_t>();
    sparseIndex = cur.take<int32_t>(k);
    sparseValue = cur.take<double>(k);
  }
  static_assert(sizeof(HighsInt) == sizeof(int32_t), "libhighs is built with 32-bit HighsInt");

  State state;
  state.logToStderr = s.value("log", 0) > 0;
  state.haveStart = startKind != "none";
  state.progressInterval = s.value("progressInterval", 0.0);
  void* h = Highs_create();
  if (!h) throw std::runtime_error("Highs_create failed");
  // The log always goes to the callback (HiGHS calls it only with output_flag on): it is
  // where HiGHS says what became of the start; on stderr with `log: 1`.
  Highs_setBoolOptionValue(h, "output_flag", 1);
  Highs_setBoolOptionValue(h, "log_to_console", 0);
  Highs_setIntOptionValue(h, "random_seed",
                          static_cast<HighsInt>(s.value("seed", std::uint64_t{0}) % 2147483647u));
  Highs_setDoubleOptionValue(h, "mip_rel_gap", s.value("relativeGap", 0.0));
  Highs_setDoubleOptionValue(h, "mip_abs_gap", 1e-6);
  Highs_setStringOptionValue(h, "presolve", s.value("presolve", true) ? "choose" : "off");
  if (const int threads = s.value("threads", 1); threads > 0)
    Highs_setIntOptionValue(h, "threads", threads);
  Highs_setDoubleOptionValue(h, "time_limit",
                             std::max(0.01, s.value("timeLimit", 1e9) - seconds()));
  if (const long long nodes = s.value("nodeLimit", 0LL); nodes > 0)
    Highs_setIntOptionValue(h, "mip_max_nodes",
                            static_cast<HighsInt>(std::min<long long>(nodes, 0x7fffffff)));
  if (s.contains("cutoff") && s["cutoff"].is_number())
    Highs_setDoubleOptionValue(h, "objective_bound", s["cutoff"].get<double>());
  std::vector<HighsInt> type(n);
  for (std::size_t c = 0; c < n; ++c) type[c] = integrality[c] ? kHighsVarTypeInteger : 0;
  HighsInt status =
      Highs_passMip(h, static_cast<HighsInt>(n), static_cast<HighsInt>(m),
                    static_cast<HighsInt>(nnz), kHighsMatrixFormatRowwise, kHighsObjSenseMinimize,
                    0.0, cost.data(), lower.data(), upper.data(), rowLower.data(), rowUpper.data(),
                    starts.data(), indices.data(), values.data(), type.data());
  if (status == kHighsStatusError) throw std::runtime_error("HiGHS refused the model (passMip)");
  if (startKind == "dense") Highs_setSolution(h, dense.data(), nullptr, nullptr, nullptr);
  if (startKind == "sparse")
    Highs_setSparseSolution(h, static_cast<HighsInt>(sparseIndex.size()), sparseIndex.data(),
                            sparseValue.data());
  Highs_setCallback(h, callback, &state);
  for (const HighsInt t :
       {kHighsCallbackLogging, kHighsCallbackSimplexInterrupt, kHighsCallbackIpmInterrupt,
        kHighsCallbackMipInterrupt, kHighsCallbackMipLogging, kHighsCallbackMipImprovingSolution})
    Highs_startCallback(h, t);
  if (state.logToStderr)
    std::fprintf(stderr, "headstart-highs: HiGHS %s, model passed after %.3f s\n", Highs_version(),
                 seconds());
  Highs_run(h);
  const HighsInt modelStatus = Highs_getModelStatus(h);
  HighsInt primal = 0;
  Highs_getIntInfoValue(h, "primal_solution_status", &primal);
  const bool haveSolution = primal == kHighsSolutionStatusFeasible;
  double objective = 0.0, bound = 0.0, gap = 0.0;
  int64_t nodes = 0;
  Highs_getDoubleInfoValue(h, "objective_function_value", &objective);
  Highs_getDoubleInfoValue(h, "mip_dual_bound", &bound);
  Highs_getDoubleInfoValue(h, "mip_gap", &gap);
  Highs_getInt64InfoValue(h, "mip_node_count", &nodes);
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  nlohmann::json result = {
      {"status", modelStatus},
      {"stopAsked", state.stopAsked},
      {"haveSolution", haveSolution},
      {"objective", haveSolution ? finite(objective) : nlohmann::json()},
      {"bound", finite(bound)},
      {"gap", finite(gap)},
      {"nodes", nodes},
      {"runTime", Highs_getRunTime(h)},
      {"version", Highs_version()},
      {"startAccepted", state.haveStart ? nlohmann::json(state.startAccepted) : nlohmann::json()},
      {"startCost", finite(state.startCost)},
      {"startCompleting", state.startCompleting},
  };
  writeFrame(3, result.dump());
  if (haveSolution) {
    std::vector<double> col(n), colDual(n), row(m), rowDual(m);
    Highs_getSolution(h, col.data(), colDual.data(), row.data(), rowDual.data());
    writeFrame(4, col);
  }
  Highs_destroy(h);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  (void)headstart::worker::seconds();  // the clock starts with the program
  if (argc > 1 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("%s\n", Highs_version());
    return 0;
  }
  if (argc > 1) {
    std::fprintf(stderr,
                 "headstart-highs: headstart's HiGHS worker (one solve per process, started by "
                 "headstart --solver highs); takes only --version\n");
    return 2;
  }
  try {
    return solve();
  } catch (const std::exception& e) {
    try {
      writeFrame(3, nlohmann::json{{"error", e.what()}}.dump());
    } catch (...) {
    }
    std::fprintf(stderr, "headstart-highs: %s\n", e.what());
    return 1;
  }
}

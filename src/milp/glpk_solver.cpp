// GLPK backend. GLPK does not check a start it is given (an infeasible one was taken and the
// reported optimum was wrong), so a start is checked against the model first and handed over
// only when feasible, through the GLP_IHEUR callback. Starts need presolve off; the LP
// relaxation is solved by glp_simplex first.
#include <glpk.h>

#include <fmt/format.h>
#include <chrono>
#include <cmath>

#include "headstart/core/interrupt.hpp"
#include "solvers.hpp"

namespace headstart::detail {

namespace {

using Clock = std::chrono::steady_clock;

struct CallbackState {
  Clock::time_point start;
  std::vector<double> startValues;  // 1-based, size n + 1; empty when no start
  bool startOffered = false;
  bool startTaken = false;
  std::vector<IncumbentEvent> trajectory;
  long long nodes = 0;
  bool interrupted = false;
  long long nodeLimit = 0;
  bool nodeLimitHit = false;
  double timeLimitSeconds = kInf;  ///< wall clock, from `start` (GLPK's tm_lim is per call)
  std::function<bool(const IncumbentEvent&)> onIncumbent;
  std::function<void(const ProgressEvent&)> onProgress;
  std::function<void(const std::vector<double>&)> onSolution;
  double progressInterval = 5.0;
  double lastProgress = 0.0;
  bool stoppedByCallback = false;
  double lastBound = -kInf;  ///< the best node's bound when the callback last ran
};

// GLPK's bound kind for [lower, upper] (infinite ends allowed), with the values it wants.
struct GlpkBounds {
  int type;
  double lower, upper;
};
GlpkBounds glpkBounds(double lower, double upper) {
  const bool lo = lower != -kInf, hi = upper != kInf;
  const int type = lo && hi ? (lower == upper ? GLP_FX : GLP_DB)
                   : lo     ? GLP_LO
                   : hi     ? GLP_UP
                            : GLP_FR;
  return {type, lo ? lower : 0.0, hi ? upper : 0.0};
}

void callback(glp_tree* tree, void* info) {
  auto* s = static_cast<CallbackState*>(info);
  int active = 0, current = 0, total = 0;
  glp_ios_tree_size(tree, &active, &current, &total);
  // Explored nodes: those created less those still waiting (the current one included).
  const long long explored = static_cast<long long>(total) - active;
  s->nodes = std::max<long long>(s->nodes, explored);
  if (const int best = glp_ios_best_node(tree)) s->lastBound = glp_ios_node_bound(tree, best);
  if (s->onProgress) {
    const double t = std::chrono::duration<double>(Clock::now() - s->start).count();
    if (t - s->lastProgress >= s->progressInterval) {
      s->lastProgress = t;
      s->onProgress({t, s->trajectory.empty() ? kInf : s->trajectory.back().objective, s->lastBound,
                     static_cast<double>(s->nodes)});
    }
  }
  if (interruptRequested()) {
    s->interrupted = true;
    glp_ios_terminate(tree);
    return;
  }
  if (std::chrono::duration<double>(Clock::now() - s->start).count() > s->timeLimitSeconds) {
    glp_ios_terminate(tree);  // ends as GLP_ESTOP: a time limit, like GLP_ETMLIM
    return;
  }
  // The limit is on explored nodes (GLPK's own count includes the children branching has
  // created but not solved: 3 after the root).
  if (s->nodeLimit > 0 && explored >= s->nodeLimit) {
    s->nodeLimitHit = true;
    glp_ios_terminate(tree);
    return;
  }
  switch (glp_ios_reason(tree)) {
    case GLP_IHEUR:
      if (!s->startValues.empty() && !s->startOffered) {
        s->startOffered = true;
        s->startTaken = glp_ios_heur_sol(tree, s->startValues.data()) == 0;
      }
      break;
    case GLP_IBINGO: {
      glp_prob* p = glp_ios_get_prob(tree);
      const double t = std::chrono::duration<double>(Clock::now() - s->start).count();
      const int best = glp_ios_best_node(tree);
      const double bound = best ? glp_ios_node_bound(tree, best) : -kInf;
      s->trajectory.push_back({t, glp_mip_obj_val(p), bound});
      if (s->onSolution) {
        std::vector<double> x(static_cast<std::size_t>(glp_get_num_cols(p)));
        for (std::size_t c = 0; c < x.size(); ++c)
          x[c] = glp_get_col_prim(p, static_cast<int>(c) + 1);
        s->onSolution(x);
      }
      if (s->onIncumbent && !s->onIncumbent(s->trajectory.back())) {
        s->stoppedByCallback = true;
        glp_ios_terminate(tree);
      }
      break;
    }
    default:
      break;
  }
}

class GlpkSolverBackend : public MilpSolver {
 public:
  std::string name() const override { return "glpk"; }

  SolveResult solve(const MilpModel& m, const SolverOptions& options,
                    const MilpStart* start) override {
    SolveResult result;
    const int n = static_cast<int>(m.columns.size());
    glp_term_out(options.logLevel > 0 ? GLP_ON : GLP_OFF);
    glp_prob* lp = glp_create_prob();
    glp_set_obj_dir(lp, GLP_MIN);
    glp_add_cols(lp, n);
    for (int c = 0; c < n; ++c) {
      const MilpColumn& col = m.columns[c];
      const auto [type, lo, hi] = glpkBounds(col.lower, col.upper);
      glp_set_col_bnds(lp, c + 1, type, lo, hi);
      glp_set_obj_coef(lp, c + 1, col.objective);
      if (col.integer)
        glp_set_col_kind(lp, c + 1, col.lower == 0 && col.upper == 1 ? GLP_BV : GLP_IV);
    }
    const int rows = static_cast<int>(m.rows.size());
    if (rows > 0) glp_add_rows(lp, rows);
    std::vector<int> ia{0}, ja{0};
    std::vector<double> ar{0.0};
    for (int r = 0; r < rows; ++r) {
      const MilpRow& row = m.rows[r];
      const auto [type, lo, hi] = glpkBounds(row.lower, row.upper);
      glp_set_row_bnds(lp, r + 1, type, lo, hi);
      for (std::size_t e = 0; e < row.columns.size(); ++e) {
        ia.push_back(r + 1);
        ja.push_back(row.columns[e] + 1);
        ar.push_back(row.coefficients[e]);
      }
    }
    glp_load_matrix(lp, static_cast<int>(ar.size()) - 1, ia.data(), ja.data(), ar.data());

    CallbackState state;
    if (start && !start->empty()) {
      result.startGiven = true;
      // GLPK takes complete solutions only, and trusts them: check first.
      std::vector<double> x(n, std::nan(""));
      for (auto [c, v] : *start) x[c] = v;
      bool complete = true;
      for (double v : x) complete = complete && !std::isnan(v);
      if (!complete) {
        result.startAccepted = false;
        result.startNote = "GLPK takes complete starts only (use --warm-start-mode full)";
      } else if (const auto [worst, where] = m.worstViolation(x); worst > 1e-6) {
        result.startAccepted = false;
        result.startNote =
            fmt::format("start not handed to GLPK: it violates {} by {:.3g}", where, worst);
      } else {
        state.startValues.assign(n + 1, 0.0);
        for (int c = 0; c < n; ++c) state.startValues[c + 1] = x[c];
      }
    }

    state.start = Clock::now();
    glp_smcp lpParm;
    glp_init_smcp(&lpParm);
    lpParm.msg_lev = options.logLevel > 0 ? GLP_MSG_ON : GLP_MSG_OFF;
    lpParm.tm_lim = static_cast<int>(std::min(2e9, options.timeLimitSeconds * 1000.0));
    const int lpRc = glp_simplex(lp, &lpParm);
    const double lpSeconds = std::chrono::duration<double>(Clock::now() - state.start).count();
    int rc = lpRc;
    if (lpRc == 0 && glp_get_status(lp) == GLP_NOFEAS) {
      result.status = SolveStatus::Infeasible;
    } else if (lpRc == 0 && glp_get_status(lp) == GLP_OPT) {
      // The root LP's optimum bounds every integer solution: the bound of a search stopped
      // before any node had one of its own.
      state.lastBound = glp_get_obj_val(lp);
      glp_iocp parm;
      glp_init_iocp(&parm);
      parm.msg_lev = options.logLevel > 0 ? GLP_MSG_ON : GLP_MSG_OFF;
      parm.presolve = GLP_OFF;
      parm.tm_lim = static_cast<int>(
          std::max(1.0, std::min(2e9, (options.timeLimitSeconds - lpSeconds) * 1000.0)));
      if (options.relativeGap > 0) parm.mip_gap = options.relativeGap;
      parm.cb_func = callback;
      parm.cb_info = &state;
      state.nodeLimit = options.nodeLimit;
      state.onIncumbent = options.onIncumbent;
      state.onProgress = options.onProgress;
      state.onSolution = options.onSolution;
      state.progressInterval = options.progressIntervalSeconds;
      state.timeLimitSeconds = options.timeLimitSeconds;
      rc = glp_intopt(lp, &parm);
    }
    result.seconds = std::chrono::duration<double>(Clock::now() - state.start).count();
    result.nodes = state.nodes;
    result.trajectory = state.trajectory;
    if (result.status != SolveStatus::Infeasible) {
      const int mipStatus = glp_mip_status(lp);
      const bool haveSolution = mipStatus == GLP_OPT || mipStatus == GLP_FEAS;
      if (haveSolution) {
        result.solution.resize(n);
        for (int c = 0; c < n; ++c) result.solution[c] = glp_mip_col_val(lp, c + 1);
        result.objective = glp_mip_obj_val(lp);
      }
      if (mipStatus == GLP_OPT && rc == 0) {
        result.status = SolveStatus::Optimal;
        result.bound = result.objective;
        result.secondsToProof = result.seconds;
      } else if (mipStatus == GLP_NOFEAS) {
        result.status = SolveStatus::Infeasible;
      } else if (state.stoppedByCallback) {
        result.stoppedByCallback = true;
        result.status = haveSolution ? SolveStatus::Feasible : SolveStatus::NoSolution;
        result.message = "stopped by the incumbent callback";
      } else if (state.interrupted) {
        result.status = SolveStatus::Interrupted;
      } else if (rc == GLP_EMIPGAP) {
        result.status = haveSolution ? SolveStatus::Feasible : SolveStatus::NoSolution;
        result.stoppedByGap = haveSolution;
        result.message = fmt::format("stopped within the relative gap {}", options.relativeGap);
      } else if (rc == GLP_ETMLIM || rc == GLP_ESTOP || lpRc == GLP_ETMLIM) {
        result.status = haveSolution ? SolveStatus::Feasible : SolveStatus::NoSolution;
      } else if (rc != 0) {
        result.status = SolveStatus::Error;
        result.message = fmt::format("GLPK returned error code {}", rc);
      } else {
        result.status = haveSolution ? SolveStatus::Feasible : SolveStatus::NoSolution;
      }
      if (result.status != SolveStatus::Optimal && result.status != SolveStatus::Infeasible)
        result.bound =
            std::max(result.trajectory.empty() ? -kInf : result.trajectory.back().bound,
                     haveSolution ? std::min(state.lastBound, result.objective) : state.lastBound);
      if (haveSolution && std::isfinite(result.bound))
        result.gap = std::max(
            0.0, (result.objective - result.bound) / std::max(1e-9, std::abs(result.objective)));
    }
    if (result.startGiven && !result.startAccepted.has_value()) {
      result.startAccepted = state.startTaken;
      result.startNote = state.startTaken ? "GLPK took the (checked) start as its first incumbent"
                                          : "GLPK did not take the start";
    }
    glp_delete_prob(lp);
    finishTimes(result);
    return result;
  }
};

}  // namespace

std::unique_ptr<MilpSolver> makeGlpkSolver() {
  return std::make_unique<GlpkSolverBackend>();
}

}  // namespace headstart::detail

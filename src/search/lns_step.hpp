// One step of the large-neighbourhood search, shared by the sequential search (lns.cpp) and
// the parallel one's workers (parallel_lns.cpp): a neighbourhood's sub-MILP on the incumbent,
// then insertion steps, each candidate offered to whoever keeps the incumbent.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "headstart/search/lns.hpp"

namespace headstart::detail {

using LnsClock = std::chrono::steady_clock;

inline double secondsSince(LnsClock::time_point t0) {
  return std::chrono::duration<double>(LnsClock::now() - t0).count();
}

struct LnsHood {
  std::string name;
  NeighbourhoodChooser choose;
  NeighbourhoodStats stats;
};

/// The options' neighbourhoods (all built-in ones when it names none, then the learned one).
std::vector<LnsHood> lnsHoods(const LnsOptions& options);

/// The neighbourhood of the next sub-MILP among the first `among`: one not tried yet when
/// there is one (each is tried once before any is tried twice), else uniformly.
int drawHood(const std::vector<LnsHood>& hoods, std::size_t among, Rng& rng);

/// The search's incumbent, or a worker's copy of it: accepts a feasible candidate no worse in
/// makespan, then in total finish time (the validator has the last word).
struct LnsIncumbent {
  enum class Verdict { Rejected, Tie, Better };
  explicit LnsIncumbent(const Schedule& s);
  Verdict offer(const Instance& instance, const Schedule& candidate);
  Schedule schedule;
  double makespan = 0.0;
  double total = 0.0;
};

/// What every step of one search shares.
struct LnsSettings {
  LnsSettings(const Instance& instance, const LnsOptions& options);
  /// How many tasks a neighbourhood frees now: its difficulty's share of [minFreed, maxFreed].
  int sizeOf(const LnsHood& h) const;
  const Instance& instance;
  const LnsOptions& options;
  int minFreed = 1, maxFreed = 1, insertions = 0;
};

/// What both searches begin with (the neighbourhoods, the settings, the incumbent, the
/// generator, the result so far) and how they end (the result filled in).
struct LnsSearch {
  LnsSearch(const Instance& instance, const Schedule& start, const LnsOptions& options);
  LnsResult finish(double seconds);
  std::vector<LnsHood> hoods;
  LnsSettings settings;
  LnsIncumbent best;
  Rng rng;
  LnsResult result;
};

struct LnsStepOutcome {
  bool solved = false;  ///< the sub-MILP was solved to optimality within its caps
  bool stop = false;    ///< an offer asked the search to stop
  long long insertionSteps = 0;
};

/// Takes a candidate for neighbourhood `hood`; true when the search must stop.
using LnsOffer = std::function<bool(const Schedule& candidate, int hood)>;

/// One step on `incumbent` (which `offer` may replace as the step goes on): neighbourhood
/// `hood`'s sub-MILP, then the insertion steps, drawing from `rng`; `secondsLeft` is the
/// search's time left. Updates `hoods[hood]`'s difficulty and solved count after the sub-MILP
/// (before the insertion steps, which draw their sizes from it); its improvements and tries
/// are the caller's to count. `between` (if set) runs after the sub-MILP and before each
/// insertion step: where a parallel worker takes a newer incumbent.
LnsStepOutcome lnsStep(const LnsSettings& settings, std::vector<LnsHood>& hoods, int hood,
                       const Schedule& incumbent, Rng& rng,
                       const std::function<double()>& secondsLeft, const LnsOffer& offer,
                       long long iteration, const std::function<void()>& between = {});

/// Why the search stops before its next sub-MILP (the target reached, a stall, a signal, the
/// iteration cap), or None; the time limit is the caller's.
StopReason lnsShouldStop(const LnsOptions& options, double makespan, long long stall,
                         long long iterations);

/// A neighbourhood's difficulty after a sub-MILP solved to optimality (up) or not (down).
double nextDifficulty(double difficulty, bool solved);

/// improveByLns with options.workers > 1 (or MPI ranks): parallel_lns.cpp.
LnsResult improveByParallelLns(const Instance& instance, const Schedule& start,
                               const LnsOptions& options);

}  // namespace headstart::detail

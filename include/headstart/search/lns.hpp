// Repair and large-neighbourhood search: what turns any schedule (a policy's, a heuristic's,
// a user's file) into a feasible one, and a feasible one into a better one, by small
// sub-MILPs around it (SubproblemMilp). CBC 2.10 drops a start it cannot complete and gains
// little from a start 9% above the optimum; a repaired and polished start is what pays.
#pragma once

#include "headstart/core/stop_reason.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "headstart/core/random.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/search/subproblem.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;

struct RepairOptions {
  SubproblemOptions sub = {2000, 2.0, 1, 1e-4, 1e-3, false};  ///< caps of each sub-solve
  /// The largest neighbourhood tried; the instance's task count when that is smaller (then
  /// the last round is the whole problem, and its infeasibility is a proof).
  int maxFreed = 60;
  double timeLimitSeconds = 30.0;  ///< for the whole repair
  /// Above 40 tasks: ruin and recreate on lateness (insertion only, no MILP) before the
  /// soft-deadline sub-MILPs, for at most 60% of the time limit and until this many steps
  /// in a row bring no less late schedule. 0 turns it off.
  long long descentStall = 3000;
  /// Processes that race the ruin-and-recreate descent, each on its own random path; the
  /// first to reach a feasible schedule stops the others (not deterministic above 1).
  int workers = 1;
  /// When set, the odd-numbered racers (1, 3, ...) descend from the schedule this returns for
  /// their number, in their own process, instead of from the start (its broken tasks freed
  /// and re-inserted first, as the start's are): a second start for the second core, since
  /// which start a descent begins from matters more than its random path. An answer without
  /// one entry per task, or an exception, leaves that racer on the start.
  std::function<Schedule(int racer)> racerStart;
  /// Sub-solves end on their node caps, never on their own wall-clock caps (only what is left
  /// of timeLimitSeconds bounds them), and the descent is not raced and cools by its steps,
  /// not the clock: the same schedule on any machine and under any load while the whole
  /// limit (and the descent's share of it) does not bite. Set by `--deterministic`.
  bool deterministic = false;
  /// Deterministic: the fixed budget (seconds, not what the clock has left) that CP-SAT's
  /// work limits are shares of (0: timeLimitSeconds).
  double workBudgetSeconds = 0.0;
};

struct RepairResult {
  std::optional<Schedule> schedule;  ///< feasible (the validator agrees); empty on failure
  /// On failure, from the soft rounds (instances above 40 tasks): the least-late complete
  /// schedule they reached (every task placed, some late).
  std::optional<Schedule> leastLate;
  bool startFeasible = false;       ///< the start needed no repair
  bool provenInfeasible = false;    ///< every task was freed and the sub-MILP is infeasible
  int violatedTasks = 0;            ///< tasks of the start that broke a constraint
  int freedTasks = 0;               ///< tasks re-inserted in the last round
  int reassignedTasks = 0;          ///< tasks on another agent than in the start
  int retimedTasks = 0;             ///< tasks whose start time changed
  int rounds = 0;                   ///< sub-solves tried (the neighbourhood widens each time)
  long long descentIterations = 0;  ///< ruin-and-recreate steps on lateness (large instances)
  double seconds = 0.0;
  std::string message;  ///< why it failed, or what it did
};

/// Frees the tasks that break their windows or order constraints (and those the start leaves
/// unscheduled or cannot time), keeps the rest in order, and re-inserts the freed tasks by a
/// sub-MILP (makespan, ties to the start's assignment); when that is infeasible, frees the
/// tasks nearest in time to them as well, doubling each round, up to every task.
RepairResult repairSchedule(const Instance& instance, const Schedule& start,
                            const RepairOptions& options = {});

/// Chooses which tasks to free: the incumbent, how many, and the search's generator.
using NeighbourhoodChooser =
    std::function<std::vector<int>(const Instance&, const Schedule&, int count, Rng&)>;

struct LnsOptions {
  double timeLimitSeconds = 10.0;  ///< wall clock for the whole search
  long long maxIterations = 0;     ///< 0: until the time limit
  /// Stop after this many iterations in a row without a better makespan (0: never). A head
  /// start that has stalled is better handed to the proof than polished on.
  long long maxStall = 0;
  /// Stop as soon as the makespan is at most this (e.g. makespanLowerBound: the incumbent is
  /// then optimal); stop reason "target".
  double targetMakespan = -kInf;
  std::uint64_t seed = 1;
  SubproblemOptions sub = {500, 2.0, 1, 1e-4, 1e-3, false};  ///< caps of each sub-solve
  int minFreed = 3;
  int maxFreed = 25;
  /// Starting difficulty of every neighbourhood, in [0, 1]: the share of [minFreed, maxFreed]
  /// freed. It grows when a sub-problem is solved to optimality within its caps and shrinks
  /// when not (as CP-SAT's neighbourhood generators do).
  double initialDifficulty = 0.3;
  /// Neighbourhoods by name: random, agents, time-slice, related, critical (all by default).
  /// Each sub-MILP draws one uniformly (with the learned and selector ones), except that each
  /// is tried once before any is tried twice.
  std::vector<std::string> neighbourhoods;
  /// An extra neighbourhood ("learned"), e.g. from a policy's predictions.
  NeighbourhoodChooser learned;
  /// Another ("selector"): a trained neighbourhood selector's (HoodSelector::chooser).
  NeighbourhoodChooser selector;
  /// Insertion steps after each sub-MILP: the same neighbourhoods, freed and put back by
  /// insertCheapest (no MILP; about a hundred times cheaper than a sub-MILP at 50 x 500).
  /// -1: 50 above 40 tasks, none below (where the sub-MILPs are fast).
  int insertionsPerMilp = -1;
  /// Called on each new incumbent (seconds since the start, makespan); return false to stop.
  std::function<bool(double, double)> onIncumbent;
  /// Called with each new incumbent's schedule, after onIncumbent, in the calling thread (the
  /// CLI writes it to --out as the search improves it).
  std::function<void(const Schedule&)> onBetterSchedule;
  /// Called about every progressSeconds, between iterations: seconds since the start,
  /// sub-MILPs so far, the makespan.
  std::function<void(double seconds, long long iterations, double makespan)> onProgress;
  double progressSeconds = 5.0;
  /// Worker processes that solve sub-MILPs at once (`--threads`): each takes a neighbourhood
  /// of the shared incumbent and the adaptive sizes, solves its sub-MILP and insertion steps,
  /// and offers what it found; this process keeps the one incumbent. 1: the sequential search.
  /// Under mpirun, every rank's workers join rank 0's search.
  int workers = 1;
  /// Synchronous rounds (one job per worker on the same incumbent, results merged in worker
  /// order), each sub-solve capped by its nodes only (sub.timeLimitSeconds is not applied,
  /// the search's time limit is): the same schedule for the same seed and workers, on any
  /// machine and under any load, when maxIterations bounds the search. Off: asynchronous (a
  /// worker gets its next neighbourhood as soon as it answers).
  bool deterministic = false;
  /// Under mpirun, on rank 0: the other ranks (in serveLnsRanks) join the search as one worker
  /// each. Only for a process whose ranks work on one instance (solve), not on many (bench).
  bool acrossRanks = false;
  /// Called when a worker process starts (worker index, its process id), e.g. to watch it.
  std::function<void(int worker, long pid)> onWorkerStart;
};

struct NeighbourhoodStats {
  std::string name;
  int tries = 0, improvements = 0, solvedOptimal = 0;
  double difficulty = 0.0;
};

/// One worker of a parallel search, as the process that keeps the incumbent saw it.
struct LnsWorkerStats {
  int worker = 0;
  int rank = 0;            ///< the MPI rank it ran on (0 without mpirun)
  long long jobs = 0;      ///< neighbourhoods it answered
  int improvements = 0;    ///< answers that improved the incumbent's makespan
  long long stale = 0;     ///< answers built on an incumbent replaced meanwhile
  long long lost = 0;      ///< neighbourhoods lost with the process (it died or was killed)
  long long cut = 0;       ///< still running when the search ended, and not awaited
  int restarts = 0;        ///< times it was started anew after dying
  double busySeconds = 0;  ///< from handing it a neighbourhood to its answer
  double idleSeconds = 0;  ///< the rest of the search's time
};

struct LnsResult {
  Schedule schedule;  ///< never worse than the start
  double makespan = 0.0;
  double startMakespan = 0.0;
  std::vector<IncumbentEvent> trajectory;  ///< (seconds, makespan) of each improvement
  long long iterations = 0;                ///< sub-MILPs
  long long insertionSteps = 0;            ///< insertion steps between them
  int improvements = 0;
  double seconds = 0.0;
  /// TimeLimit, Iterations, Stall, Target, Callback or Interrupted.
  StopReason stopReason = StopReason::None;
  std::vector<NeighbourhoodStats> neighbourhoods;
  int workers = 1;             ///< worker processes of a parallel search (1: sequential)
  bool deterministic = false;  ///< synchronous rounds
  std::vector<LnsWorkerStats> workerStats;  ///< empty for the sequential search
};

/// The LNS's insertion step (between its sub-MILPs): the freed tasks taken out of the
/// incumbent and put back one by one, by deadline with noise, each where it costs least
/// (insertCheapest); the re-timed schedule, none when a task cannot be placed or ends late.
std::optional<Schedule> reinsertFreed(const Instance& instance, const Schedule& incumbent,
                                      const std::vector<int>& freed, Rng& rng);

/// The names LnsOptions::neighbourhoods accepts.
std::vector<std::string> lnsNeighbourhoodNames();
/// The neighbourhood of that name (std::invalid_argument for another); repair's descent uses
/// "random" and "time-slice" too.
NeighbourhoodChooser lnsNeighbourhood(const std::string& name);

/// A neighbourhood from a predicted assignment (row-major agents x tasks, e.g. a learned
/// policy's AssignmentPrediction): a task drawn with weight 1.05 - p(the incumbent's agent
/// of it) (where the prediction disagrees with the incumbent or is unsure), then the tasks
/// nearest to it in place and window, those the prediction doubts first. LnsOptions::learned.
NeighbourhoodChooser predictedNeighbourhood(std::vector<double> probability, int numAgents,
                                            int numTasks);

/// Improves a feasible schedule by destroy-and-repair with sub-MILPs; accepts a neighbour
/// that is no worse in makespan (then in total finish time). Deterministic for a seed when
/// the sub-solves stop on their node caps (not on time) and maxIterations bounds the search.
/// Throws std::invalid_argument when `start` is not feasible (repair it first).
LnsResult improveByLns(const Instance& instance, const Schedule& start, const LnsOptions& options);

/// Under mpirun, on every rank but 0: does the neighbourhoods of rank 0's searches (those with
/// acrossRanks) until rank 0 calls releaseLnsRanks. Returns at once on rank 0 or alone.
void serveLnsRanks();
/// On rank 0: lets the ranks in serveLnsRanks go (call once, when no search will follow).
void releaseLnsRanks();

}  // namespace headstart

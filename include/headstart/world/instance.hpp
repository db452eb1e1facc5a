// The problem model: a site with obstacles, heterogeneous agents, tasks with time windows,
// order constraints, and the travel data the MILP needs. Immutable and validated once, at
// construction; everything downstream trusts it.
#pragma once

#include "headstart/core/names.hpp"

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "headstart/core/geometry.hpp"
#include "headstart/world/schedule.hpp"

namespace headstart {

/// Size limits: beyond them travel data alone (tasks^2 distances per footprint) outgrows a
/// workstation, so instances are refused with a clear message. See docs/limits.md.
inline constexpr int kMaxAgents = 1000;
inline constexpr int kMaxTasks = 5000;
inline constexpr int kMaxObstacles = 2000;

/// Magnitude limits: the MILP's coefficients are the instance's times and distances, and a
/// solver's tolerances (1e-6 to 1e-9) make values much beyond these unreliable (CBC has called
/// feasible instances infeasible with a duration of 1e30). See docs/limits.md.
inline constexpr double kMaxSiteMeters = 1e6;      ///< site width and height
inline constexpr double kMaxDistanceMeters = 1e7;  ///< any finite planned distance
inline constexpr double kMaxTimeSeconds = 1e7;     ///< releases, deadlines, durations, waits
inline constexpr double kMinSpeedMps = 1e-6;       ///< agent speeds, both ends
inline constexpr double kMaxSpeedMps = 1e6;

inline constexpr double kUnreachable = std::numeric_limits<double>::infinity();
inline constexpr double kCannotDo = std::numeric_limits<double>::infinity();

enum class ObstacleKind { Building, Stockpile, Other };
template <>
struct EnumNames<ObstacleKind> {
  static constexpr std::array table = {std::pair{ObstacleKind::Building, "building"},
                                       std::pair{ObstacleKind::Stockpile, "stockpile"},
                                       std::pair{ObstacleKind::Other, "other"}};
};
const char* toString(ObstacleKind kind);
std::optional<ObstacleKind> obstacleKindFromString(const std::string& name);

struct Obstacle {
  std::string id;
  ObstacleKind kind = ObstacleKind::Other;
  Polygon polygon;  ///< normalised to counter-clockwise at construction
};

struct Agent {
  std::string id;
  Point start;                ///< start position, metres
  double speedMps = 1.0;      ///< metres per second, > 0
  double radiusMeters = 0.5;  ///< footprint radius, >= 0; obstacles are inflated by it
};

struct Task {
  std::string id;
  Point location;
  double releaseSeconds = 0.0;   ///< s_k: earliest start
  double deadlineSeconds = 0.0;  ///< e_k: latest finish
  /// t^E_ik per agent, seconds; kCannotDo (JSON null) when agent i cannot do the task.
  std::vector<double> durationSeconds;
};

/// O_jk = 1 with wait W_jk: `after` may start only W_jk seconds after `before` finishes.
struct OrderConstraint {
  int before = -1;
  int after = -1;
  double waitSeconds = 0.0;
};

/// A collision-free path that bends; straight paths are not stored, and a path between two
/// tasks is stored once, from the lower task index to the higher (the reverse is the same).
struct PlannedPath {
  int footprint = -1;  ///< index into TravelData::footprintRadiiMeters
  int fromAgent = -1;  ///< >= 0: the path leaves this agent's start; else fromTask is used
  int fromTask = -1;
  int toTask = -1;
  std::vector<Point> via;  ///< intermediate corners, endpoints excluded
};

/// Travel distances per footprint (what scales); times are distance / speed.
struct TravelData {
  std::string planner;  ///< "visibility" or "roadmap"
  std::uint64_t plannerSeed = 0;
  int plannerMilestones = 0;                 ///< roadmap size (roadmap planner), 0 otherwise
  std::vector<double> footprintRadiiMeters;  ///< distinct agent radii
  std::vector<int> agentFootprint;           ///< per agent, index into footprintRadiiMeters
  /// Per footprint, row-major T x T distances in metres; kUnreachable where no path exists.
  std::vector<std::vector<double>> taskDistanceMeters;
  /// Row-major A x T distances from each agent's start (with its own footprint).
  std::vector<double> startDistanceMeters;
  /// Whether `paths` holds every bending path. Large instances leave them out (they would
  /// dominate the file); the planner is deterministic, so they can be rebuilt exactly.
  bool pathsStored = true;
  std::vector<PlannedPath> paths;
};

/// Where an instance came from: its file's `provenance` member (io/instance_json.hpp reads
/// and writes it; written back as read).
struct Provenance {
  std::optional<std::uint64_t> seed;   ///< "seed": the generator's
  std::string generator;               ///< "generator": its settings, as JSON text
  std::optional<int> obstaclesPlaced;  ///< "obstacles_placed": by the generator
  std::string importedFrom;            ///< "imported_from": the imported file's name
  std::string travel;                  ///< "travel": how an import's travel times came
  std::string layout;                  ///< "layout": how an import's positions were made
  /// Any other entry of a file's provenance (or one of the above of another type), by name,
  /// its value as JSON text: kept as read.
  std::map<std::string, std::string> other;
};

/// Everything an instance holds, as plain data; Instance validates it.
struct InstanceData {
  std::string name;
  double siteWidthMeters = 100.0;
  double siteHeightMeters = 100.0;
  std::vector<Obstacle> obstacles;
  std::vector<Agent> agents;
  std::vector<Task> tasks;
  std::vector<OrderConstraint> order;
  std::optional<TravelData> travel;
  /// How the instance was made (generator parameters, seed; the imported file).
  Provenance provenance;
  /// Accept tasks that can never be on time (a window shorter than the task's fastest
  /// duration: a deadline typed wrong, a job promised too early) instead of refusing the
  /// instance: for the on-time objective, which schedules them late (Instance::neverOnTime).
  /// A reading option, not part of the file or the fingerprint.
  bool bestEffort = false;
};

class Instance {
 public:
  /// Validates everything; throws InputError naming the field and the value.
  explicit Instance(InstanceData data);

  const InstanceData& data() const { return data_; }
  const std::string& name() const { return data_.name; }
  int numAgents() const { return static_cast<int>(data_.agents.size()); }
  int numTasks() const { return static_cast<int>(data_.tasks.size()); }
  const Agent& agent(int i) const { return data_.agents[i]; }
  const Task& task(int k) const { return data_.tasks[k]; }
  const std::vector<OrderConstraint>& order() const { return data_.order; }
  const std::vector<Obstacle>& obstacles() const { return data_.obstacles; }

  bool hasTravel() const { return data_.travel.has_value(); }
  /// Travel times from a user's matrix, used as given (an import's planner "given"): the
  /// agents' speeds play no part.
  bool travelGiven() const { return hasTravel() && data_.travel->planner == "given"; }
  /// False where the positions are a layout made from travel times (an import's
  /// provenance.layout): no metres, scale bar or speeds mean anything then.
  bool positionsToScale() const { return data_.provenance.layout.empty(); }
  const TravelData& travel() const { return *data_.travel; }

  /// t^E_ik, or kCannotDo.
  double duration(int agent, int task) const { return data_.tasks[task].durationSeconds[agent]; }
  /// The agent has the skill and (with travel data) can reach the task from its start.
  bool canDo(int agent, int task) const { return canDo_[agent * numTasks() + task]; }
  /// t^T_ik: from agent i's start to task k, seconds (kUnreachable when no path). Needs travel.
  double travelFromStart(int agent, int task) const;
  /// t^T_ijk: agent i from task j to task k, seconds. Needs travel.
  double travelBetween(int agent, int from, int to) const;
  double travelDistanceBetween(int agent, int from, int to) const;

  /// Indices into order() of the constraints whose `after` is `task`.
  const std::vector<int>& incomingOrder(int task) const { return incoming_[task]; }
  const std::vector<int>& outgoingOrder(int task) const { return outgoing_[task]; }
  /// Tasks in an order compatible with the order constraints.
  const std::vector<int>& topologicalOrder() const { return topo_; }
  /// The latest deadline over all tasks (t_ddl of the quality score).
  double latestDeadline() const { return latestDeadline_; }
  /// The tasks whose window is shorter than their fastest duration, in index order: empty
  /// unless the data asked for bestEffort.
  const std::vector<int>& neverOnTime() const { return neverOnTime_; }
  /// The smallest duration over agents able to do the task.
  double fastestDuration(int task) const;

  std::optional<int> agentIndex(const std::string& id) const;
  std::optional<int> taskIndex(const std::string& id) const;

  /// A 16-hex-digit hash of the problem (site, agents, tasks, order), to tie schedules to it.
  const std::string& fingerprint() const { return fingerprint_; }

  /// The same problem with other travel data (validated again).
  Instance withTravel(TravelData travel) const;

 private:
  void validate();
  InstanceData data_;
  std::vector<char> canDo_;
  std::vector<std::vector<int>> incoming_, outgoing_;
  std::vector<int> topo_;
  std::vector<double> fastest_;  ///< fastestDuration, per task (the rollouts ask it per candidate)
  double latestDeadline_ = 0.0;
  std::vector<int> neverOnTime_;
  std::string fingerprint_;
};

/// The instance restricted to some of its tasks (`keep`: task indices, any order, no
/// repeats): those tasks in the instance's order, the order constraints between two of
/// them, every agent, and their travel (the same distances and paths). A subset of a
/// feasible instance is feasible: dropping a task drops only constraints.
Instance taskSubset(const Instance& instance, const std::vector<int>& keep);

// Times as the user wrote them (an import's unit and clock), recorded in the provenance
// (`time_unit`, `time_origin`) so that every message can speak them (io/import.hpp reads them).

/// The unit of a CSV folder's plain time numbers (releases, deadlines, durations, waits,
/// travel times).
enum class TimeUnit { Seconds, Minutes, Hours };
template <>
struct EnumNames<TimeUnit> {
  static constexpr std::array table = {std::pair{TimeUnit::Seconds, "s"},
                                       std::pair{TimeUnit::Minutes, "min"},
                                       std::pair{TimeUnit::Hours, "h"}};
};

/// How an imported CSV folder's times were read (provenance `time_unit` and `time_origin`),
/// so that pictures and tables can show times as the user wrote them.
struct ImportedTime {
  TimeUnit unit = TimeUnit::Seconds;  ///< the unit of the folder's plain numbers
  double originSeconds = 0.0;         ///< the clock time (seconds after midnight) of second 0
};
/// Nothing for an instance not imported from CSV (or whose provenance says other things).
std::optional<ImportedTime> importedTime(const Provenance& provenance);

/// A clock time of day as HH:MM:SS (hours past 23 go on counting: 25:10:00).
std::string clockText(double secondsAfterMidnight);
/// "H:MM", "HH:MM" or "HH:MM:SS" (seconds may have a fraction): seconds; nothing otherwise.
std::optional<double> clockSeconds(const std::string& text);

/// A length of time as the user's import wrote times: "12.50 min" for a folder read in
/// minutes, "1.250 h" in hours, "750.00 s" otherwise (any instance not imported in a unit).
std::string userLength(const Provenance& provenance, double seconds);
/// A moment as the user's import shows it: its clock time (HH:MM:SS) where the folder had
/// clock times from an origin after 00:00, else a length from second 0 in its unit
/// (userLength).
std::string userMoment(const Provenance& provenance, double seconds);

}  // namespace headstart

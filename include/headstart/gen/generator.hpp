// Seeded generator of construction-like worksites: building footprints and stockpiles as
// non-overlapping polygons, heterogeneous agents, tasks in free space, order constraints as a
// DAG, and time windows derived from a witness schedule so that they bind and stay feasible.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "headstart/core/random.hpp"
#include "headstart/motion/planner.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

/// Every parameter has a documented default; the defaults are the paper's size, 10 x 20.
struct GeneratorParams {
  int numAgents = 10;
  int numTasks = 20;
  int numObstacles = 8;        ///< buildings and stockpiles together
  double buildingShare = 0.6;  ///< share of obstacles that are buildings (the rest stockpiles)
  double siteWidthMeters = 100.0;
  double siteHeightMeters = 100.0;
  double speedMinMps = 0.5;  ///< agent speeds are uniform in [min, max]
  double speedMaxMps = 1.5;
  std::vector<double> radiiMeters = {0.5, 1.0, 1.5};  ///< each agent draws one footprint
  double skillProbability = 0.8;                      ///< chance that an agent can do a given task
  double baseDurationMinSeconds = 5.0;                ///< base_k uniform in [min, max]
  double baseDurationMaxSeconds = 20.0;
  double durationSpreadMin = 0.7;  ///< t^E_ik = base_k * uniform(spreadMin, spreadMax)
  double durationSpreadMax = 1.3;
  double precedenceDensity = 0.2;  ///< chance that a task gets a predecessor
  double waitMaxSeconds = 5.0;     ///< W_jk uniform in [0, waitMax]
  /// Releases: max(0, witness start - U * releaseSlack * witness makespan).
  double releaseSlack = 0.3;
  /// Deadlines: witness finish + U * deadlineSlack * witness makespan.
  double deadlineSlack = 0.3;
  PlannerOptions planner;
  /// The family the knobs came from (siteFamilies; recorded, never read by a method).
  std::string family = "default";

  /// Throws InputError naming the parameter when a value is out of range.
  void validate() const;
  nlohmann::json toJson() const;
};

/// A named family of sites: a set of the generator's knobs, and what it models.
struct SiteFamily {
  std::string name;
  double releaseSlack, deadlineSlack, precedenceDensity, skillProbability;
  std::string models;
};
/// default, tight, ordered, specialists, rush (docs/guide.md, "Families of sites").
const std::vector<SiteFamily>& siteFamilies();
/// Sets the family's knobs in `params` (and its name); InputError naming the families for an
/// unknown name.
void applySiteFamily(GeneratorParams& params, const std::string& family);

/// A generated instance and its witness: the randomised list schedule its time windows were
/// drawn around, feasible by construction (instance files keep it: io/instance_json.hpp).
struct GeneratedInstance {
  Instance instance;
  Schedule witness;
};

/// One instance; every random choice comes from `rng`.
GeneratedInstance generateWithWitness(const GeneratorParams& params, Rng& rng,
                                      const std::string& name = "");
/// Instance number `index` of a batch started at `seed` (seed + index, so any one instance
/// can be regenerated alone). The seed is recorded in the instance's provenance.
GeneratedInstance generateWithWitness(const GeneratorParams& params, std::uint64_t seed);

/// The same instances without their witness.
Instance generateInstance(const GeneratorParams& params, Rng& rng, const std::string& name = "");
Instance generateInstance(const GeneratorParams& params, std::uint64_t seed);

}  // namespace headstart

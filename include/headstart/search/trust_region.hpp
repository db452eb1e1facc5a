// Predict-and-search (Han et al., ICLR 2023): a trust region around a predicted assignment.
// The tasks whose predicted agent is most certain keep that agent, all but at most `delta` of
// them: one row, sum over the region of A[agent][task] >= |region| - delta, added to the full
// MILP. Its solution is a feasible schedule of the whole problem (the row only restricts), so
// it can be the incumbent of the exact solve, which stays exact.
#pragma once

#include <string>
#include <vector>

#include "headstart/milp/formulation.hpp"
#include "headstart/milp/model.hpp"

namespace headstart {

struct TrustRegion {
  std::vector<int> tasks;         ///< the region, most certain first
  std::vector<int> agents;        ///< the predicted agent of each
  std::vector<double> certainty;  ///< its probability
  int delta = 0;                  ///< how many of them may change agent
};

/// The `count` tasks whose most probable agent (probability row-major agents x tasks, e.g. a
/// learned policy's AssignmentPrediction) is most probable, skipping assignments `milp` fixed
/// to zero; delta is clamped to [0, count]. Ties go to the lower task index.
TrustRegion trustRegionFrom(const SchedulingMilp& milp, const std::vector<double>& probability,
                            int numAgents, int numTasks, int count, int delta);

/// The MILP with the trust-region row ("trust_region").
MilpModel withTrustRegion(const SchedulingMilp& milp, const TrustRegion& region);

}  // namespace headstart

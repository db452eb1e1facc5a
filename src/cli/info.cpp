#include "info.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <numeric>

#include "headstart/schedule/validator.hpp"

namespace headstart::cli {

std::string describeInstance(const Instance& inst) {
  const auto& d = inst.data();
  std::string out;
  out += fmt::format("instance {} (fingerprint {})\n", d.name.empty() ? "(unnamed)" : d.name,
                     inst.fingerprint());
  if (d.provenance.contains("seed"))
    out += fmt::format("  seed         {}\n", d.provenance["seed"].dump());
  out += fmt::format("  site         {} x {} m, {} obstacles\n", d.siteWidthMeters,
                     d.siteHeightMeters, d.obstacles.size());
  double smin = INFINITY, smax = 0;
  for (const auto& a : d.agents)
    smin = std::min(smin, a.speedMps), smax = std::max(smax, a.speedMps);
  out += fmt::format("  agents       {} (speeds {:.2f} to {:.2f} m/s)\n", inst.numAgents(), smin,
                     smax);
  int capable = 0;
  for (int i = 0; i < inst.numAgents(); ++i)
    for (int k = 0; k < inst.numTasks(); ++k) capable += inst.canDo(i, k);
  out += fmt::format("  tasks        {} ({:.0f}% of agent-task pairs possible)\n", inst.numTasks(),
                     100.0 * capable / (inst.numAgents() * inst.numTasks()));
  double wmin = INFINITY, wmax = 0, wsum = 0;
  for (const auto& t : d.tasks) {
    const double w = t.deadlineSeconds - t.releaseSeconds;
    wmin = std::min(wmin, w), wmax = std::max(wmax, w), wsum += w;
  }
  out += fmt::format(
      "  windows      {:.1f} to {:.1f} s wide (mean {:.1f}), latest deadline {:.1f} s\n", wmin,
      wmax, wsum / inst.numTasks(), inst.latestDeadline());
  out += fmt::format("  order        {} constraints\n", d.order.size());
  if (inst.hasTravel()) {
    const auto& tr = inst.travel();
    out += fmt::format("  travel       {} planner, {} footprints, {} bending paths\n", tr.planner,
                       tr.footprintRadiiMeters.size(), tr.paths.size());
  } else {
    out += "  travel       none (a site file: run `headstart plan` to add it)\n";
  }
  if (d.witness && inst.hasTravel()) {
    const ValidationReport r = validateSchedule(inst, *d.witness);
    out += fmt::format("  witness      makespan {:.1f} s, {}\n", r.makespan,
                       r.feasible ? "feasible" : "INFEASIBLE");
  }
  return out;
}

}  // namespace headstart::cli

// The options of a method run: MethodContext's own (budget, seeds, stopping rules, the MILP
// engine's settings, the start's form) and every stage's OptionSet, nested. The command
// line, Python and the records read this one list.
#include "headstart/core/option_set.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/milp/formulation.hpp"

namespace headstart {

const OptionSet<MethodContext>& methodOptions() {
  static const OptionSet<MethodContext> set = [] {
    using C = MethodContext;
    OptionSet<C> s("budget");
    s.shared<double>("time-limit", &C::timeLimitSeconds, "the whole method's budget")
        .shared<double>("gap", &C::relativeGap, "stop reason \"gap\"")
        .shared<long long>(
            "node-limit", [](C& c) -> long long& { return c.milp.solverOptions.nodeLimit; },
            "stop reason \"node-limit\"")
        .flag("first-feasible", &C::firstFeasible,
              "stop at the first feasible schedule of any stage; stop reason \"first-feasible\"")
        .shared<double>("progress-every", &C::progressSeconds)
        .group("seeds")
        .number("lns-seed", &C::seed, 0, 9e18,
                "seed of the large-neighbourhood search, of repair's restarts and of the "
                "sampled rollouts (--policy-rollouts)")
        .field("seed")
        .shared<int>("solver-seed", [](C& c) -> int& { return c.milp.solverOptions.seed; })
        .group("solver")
        .shared<std::string>("solver", [](C& c) -> std::string& { return c.milp.solver; })
        .shared<Formulation>("formulation", [](C& c) -> Formulation& { return c.milp.formulation; })
        .shared<MilpObjective>("objective", [](C& c) -> MilpObjective& { return c.milp.objective; })
        .shared<int>("threads", [](C& c) -> int& { return c.milp.solverOptions.threads; })
        .shared<int>("solver-log", [](C& c) -> int& { return c.milp.solverOptions.logLevel; })
        .group("start")
        .choice<WarmStartMode>(
            "warm-start-mode", &C::startMode,
            "full (all values) or assignment (only who does what; the solver completes it)")
        .text("model", &C::model,
              "model file for bc/bcrl, as the method or the start (default: the shipped model, "
              "see docs/learning.md)")
        .nest(&C::rollouts, rolloutOptionSet())
        .nest(&C::repair, repairOptionSet())
        .nest(&C::lns, lnsOptionSet())
        .nest(&C::prediction, predictionOptionSet())
        .nest(&C::trustRegion, trustRegionOptionSet())
        .nest(&C::localBranching, localBranchingOptionSet())
        .nest(&C::proof, proofOptionSet())
        .nest(&C::escalation, escalationOptionSet());
    return s;
  }();
  return set;
}

}  // namespace headstart

// The method registry: the built-in methods and their recipes, the users' policies, and
// runMethod's door (the context checked against the option registry, then the recipe run).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "headstart/core/error.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/world/instance.hpp"
#include "method_run.hpp"

namespace headstart {

namespace {

// The built-in methods and their recipes (trust region and local branching run only when
// their options ask: --trust-region, --hand-off local).
const std::vector<MethodInfo>& builtinMethods() {
  static const std::vector<MethodInfo> methods = [] {
    std::vector<MethodInfo> all;
    for (const HeuristicInfo& h : heuristicRegistry())
      all.push_back({h.name, MethodKind::Constructive, h.description, false, false, {}});
    const std::vector<MethodInfo> others = {
        {"bc",
         MethodKind::Constructive,
         "the graph network trained by behaviour cloning",
         false,
         false,
         {}},
        {"bcrl",
         MethodKind::Constructive,
         "the network fine-tuned by reinforcement learning",
         false,
         false,
         {}},
        {"milp",
         MethodKind::Exact,
         "the exact MILP (CBC, GLPK or HiGHS), warm-started when given a start",
         true,
         false,
         {StageKind::Start, StageKind::Proof, StageKind::Escalation}},
        {"repair",
         MethodKind::Search,
         "makes the start feasible by sub-MILPs around its violations (start: cedf by default)",
         true,
         false,
         {StageKind::Start, StageKind::Repair}},
        {"lns",
         MethodKind::Search,
         "repair, then large-neighbourhood search over sub-MILPs for the whole budget",
         true,
         false,
         {StageKind::Start, StageKind::Repair, StageKind::Lns}},
        {"repair+milp",
         MethodKind::Pipeline,
         "the start repaired, then handed to the exact MILP as its incumbent",
         true,
         false,
         {StageKind::Start, StageKind::Repair, StageKind::TrustRegion, StageKind::LocalBranching,
          StageKind::Proof, StageKind::Escalation}},
        {"lns+milp",
         MethodKind::Pipeline,
         "the start repaired and polished by a short LNS (head-start time), then the exact MILP",
         true,
         false,
         {StageKind::Start, StageKind::Repair, StageKind::Lns, StageKind::TrustRegion,
          StageKind::LocalBranching, StageKind::Proof, StageKind::Escalation}},
        {"auto",
         MethodKind::Pipeline,
         "the fastest measured plan for the instance's size (docs/search.md): where the full MILP "
         "proves, cEDF's best of 1024 + LNS + the proof; above, LNS from the best start for the "
         "whole budget",
         true,
         false,
         {}},
    };
    all.insert(all.end(), others.begin(), others.end());
    return all;
  }();
  return methods;
}

// The users' registered policies, after the built-in methods.
struct UserPolicy {
  MethodInfo info;
  std::shared_ptr<const Policy> policy;
};
std::mutex& userMutex() {
  static std::mutex m;
  return m;
}
std::vector<UserPolicy>& userPolicies() {
  static std::vector<UserPolicy> v;
  return v;
}
std::shared_ptr<const Policy> findUserPolicy(const std::string& name) {
  const std::lock_guard lock(userMutex());
  for (const UserPolicy& u : userPolicies())
    if (u.info.name == name) return u.policy;
  return nullptr;
}

// A user's policy behind the Policy interface, its schedules checked before anyone uses
// them (a user's code may return anything).
class CheckedPolicy : public Policy {
 public:
  explicit CheckedPolicy(std::shared_ptr<const Policy> p) : p_(std::move(p)) {}
  std::string name() const override { return p_->name(); }
  Schedule schedule(const Instance& instance) const override {
    Schedule s = p_->schedule(instance);
    const std::string who = "policy " + p_->name();
    if (static_cast<int>(s.tasks.size()) != instance.numTasks())
      throw InputError(fmt::format("{}: its schedule has {} tasks, the instance {}", who,
                                   s.tasks.size(), instance.numTasks()));
    for (int k = 0; k < instance.numTasks(); ++k) {
      const ScheduledTask& t = s.tasks[k];
      const std::string task = fmt::format("{}: task {}", who, instance.task(k).id);
      if (t.agent < -1 || t.agent >= instance.numAgents())
        throw InputError(fmt::format("{}: agent {} does not exist ({} agents)", task, t.agent,
                                     instance.numAgents()));
      if (t.agent >= 0 && !instance.canDo(t.agent, k))
        throw InputError(
            fmt::format("{}: agent {} cannot do it", task, instance.agent(t.agent).id));
      if (!std::isfinite(t.start) || !std::isfinite(t.finish) || t.finish < t.start)
        throw InputError(
            fmt::format("{}: start {} and finish {} are not finite with finish >= start", task,
                        t.start, t.finish));
    }
    return s;
  }

 private:
  std::shared_ptr<const Policy> p_;
};

bool validPolicyName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}

}  // namespace

double budgetGraceSeconds(double timeLimitSeconds) {
  return 1.0 + 0.02 * std::max(0.0, timeLimitSeconds);
}

std::string toString(MethodKind kind) {
  switch (kind) {
    case MethodKind::Constructive:
      return "constructive";
    case MethodKind::Exact:
      return "exact";
    case MethodKind::Search:
      return "search";
    case MethodKind::Pipeline:
      return "pipeline";
  }
  return "?";
}

std::vector<MethodInfo> methodRegistry() {
  std::vector<MethodInfo> all = builtinMethods();
  const std::lock_guard lock(userMutex());
  for (const UserPolicy& u : userPolicies()) all.push_back(u.info);
  return all;
}

std::optional<MethodInfo> findMethod(const std::string& name) {
  for (const MethodInfo& m : methodRegistry())
    if (m.name == name) return m;
  return std::nullopt;
}

std::vector<std::string> methodNames() {
  std::vector<std::string> out;
  for (const MethodInfo& m : methodRegistry()) out.push_back(m.name);
  return out;
}

std::vector<std::string> methodNames(MethodKind kind) {
  std::vector<std::string> out;
  for (const MethodInfo& m : methodRegistry())
    if (m.kind == kind) out.push_back(m.name);
  return out;
}

std::string methodHelp() {
  std::string out;
  for (const MethodInfo& m : methodRegistry())
    out += fmt::format("\n  {:12} {}", m.name, m.description);
  return out;
}

void registerPolicy(std::shared_ptr<const Policy> policy, const std::string& description) {
  if (!policy) throw InputError("register policy: no policy given");
  const std::string name = policy->name();
  if (!validPolicyName(name))
    throw InputError(
        fmt::format("register policy: name \"{}\" must be 1-64 letters, digits, '_' or '-'", name));
  for (const MethodInfo& m : builtinMethods())
    if (m.name == name)
      throw InputError(fmt::format("register policy: \"{}\" is a built-in method's name", name));
  if (name == "baseline" || name == "oracle")
    throw InputError(fmt::format("register policy: \"{}\" is a bench method's name", name));
  const std::lock_guard lock(userMutex());
  MethodInfo info{name,
                  MethodKind::Constructive,
                  description.empty() ? std::string("a user's registered policy") : description,
                  false,
                  true,
                  {}};
  for (UserPolicy& u : userPolicies())
    if (u.info.name == name) {
      u = {std::move(info), std::move(policy)};
      return;
    }
  userPolicies().push_back({std::move(info), std::move(policy)});
}

bool unregisterPolicy(const std::string& name) {
  const std::lock_guard lock(userMutex());
  auto& v = userPolicies();
  const auto it =
      std::find_if(v.begin(), v.end(), [&](const UserPolicy& u) { return u.info.name == name; });
  if (it == v.end()) return false;
  v.erase(it);
  return true;
}

std::unique_ptr<Policy> constructivePolicy(const std::string& name, const std::string& modelPath) {
  if (auto user = findUserPolicy(name)) return std::make_unique<CheckedPolicy>(std::move(user));
  if (auto p = makePolicy(name, modelPath)) return p;
  throw InputError(fmt::format("\"{}\" is not a constructive method ({})", name,
                               fmt::join(methodNames(MethodKind::Constructive), ", ")));
}

void setStart(MethodContext& ctx, const std::string& nameOrFile, const Instance& instance,
              const std::string& label) {
  const auto start = findMethod(nameOrFile);
  if ((start && start->kind == MethodKind::Constructive) ||
      (nameOrFile == "cpsat" && !std::filesystem::exists(nameOrFile))) {
    // "cpsat": CP-SAT's whole model, for at most half the budget (docs/search.md).
    ctx.startMethod = nameOrFile;
  } else if (std::filesystem::exists(nameOrFile)) {
    ctx.start = readSchedule(nameOrFile, instance).schedule;
    ctx.startName = nameOrFile;
  } else {
    throw InputError(
        fmt::format("{}: \"{}\" is neither a constructive method ({}), cpsat, nor a "
                    "schedule file",
                    label, nameOrFile, fmt::join(methodNames(MethodKind::Constructive), ", ")));
  }
}

MethodResult runMethod(const std::string& name, const Instance& instance,
                       const MethodContext& context) {
  const auto info = findMethod(name);
  if (!info)
    throw InputError(
        fmt::format("method \"{}\" is not registered ({})", name, fmt::join(methodNames(), ", ")));
  if (!info->takesStart && (context.start || !context.startMethod.empty()))
    throw InputError(fmt::format("method {}: takes no start", name));
  // Tasks that can never be on time (an instance read for best effort) fit only the on-time
  // objective, whose deadlines are soft; every other one would ask the impossible.
  if (!instance.neverOnTime().empty() && context.milp.objective != MilpObjective::OnTime)
    throw InputError(fmt::format(
        "method {}: task {} can never be on time (its window is shorter than its fastest "
        "duration): only the on-time objective schedules such an instance",
        name, instance.task(instance.neverOnTime().front()).id));
  // Every option's value against its registered range or choices (what the command line and
  // Python check on the way in, checked again for callers of the library).
  for (const BoundOption<MethodContext>& o : methodOptions().options())
    checkOptionValue(o.spec, o.get(context), fmt::format("method {}: {}", name, o.spec.field));
  const bool usesMilp = info->kind != MethodKind::Constructive &&
                        (info->kind != MethodKind::Search || name == "auto");
  if (context.milp.solver == "highs" && usesMilp) {
    if (context.proof.branching != ProofBranching::Off)
      throw InputError(fmt::format(
          "method {}: --proof-branching {} gives CBC branching priorities; HiGHS takes none "
          "(use --solver cbc, or --proof-branching off)",
          name, enumName(context.proof.branching)));
    if (const std::string why = highsUnavailable(); !why.empty())
      throw InputError(fmt::format("method {}: {}", name, why));
  }
  if (context.milp.solver == "cpsat" && info->kind != MethodKind::Constructive) {
    // CP-SAT solves its own scheduling model whole: the full-model method, not the MILP's
    // sub-problems (repair, LNS, the proof's local branching take cbc, glpk or highs).
    if (name != "milp")
      throw InputError(fmt::format(
          "method {}: --solver cpsat runs CP-SAT's own scheduling model, which --method milp "
          "solves whole (with --warm-start or --head-start as its hint); {}'s sub-problems are "
          "MILPs: use --solver cbc, glpk or highs",
          name, name));
    if (const std::string why = cpsatUnavailable(); !why.empty())
      throw InputError(fmt::format("method {}: {}", name, why));
  }
  if (!context.escalation.engine.empty() && usesMilp) {
    if (context.escalation.engine == context.milp.solver)
      throw InputError(fmt::format(
          "method {}: --escalate-to {} is the full MILP's own engine (--solver): name another",
          name, context.escalation.engine));
    if (context.milp.objective != MilpObjective::Makespan)
      throw InputError(fmt::format(
          "method {}: --escalate-to hands the best makespan on; objective {} has one engine "
          "(--solver)",
          name, toString(context.milp.objective)));
    if (context.escalation.engine == "highs")
      if (const std::string why = highsUnavailable(); !why.empty())
        throw InputError(fmt::format("method {}: --escalate-to highs: {}", name, why));
  }
  if (context.milp.objective == MilpObjective::OnTime && info->kind != MethodKind::Exact &&
      info->kind != MethodKind::Constructive && name != "auto")
    throw InputError(fmt::format(
        "method {}: objective on-time is the full MILP's (--method milp): repair and LNS "
        "search for schedules that meet every deadline",
        name));
  MethodResult r = detail::runRecipe(*info, instance, context);
  r.method = name;
  return r;
}

}  // namespace headstart

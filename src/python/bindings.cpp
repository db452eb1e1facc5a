// The Python module headstart._headstart (pybind11): instances, schedules, every method of
// the method registry, the validator, pictures and the MILP export, on top of the C++
// library. The pure-Python package (python/headstart/__init__.py) re-exports it.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include "headstart/bench/bench.hpp"
#include "headstart/bench/evaluate.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/option_registry.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/heuristics/policy.hpp"
#include "headstart/io/import.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/option_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/expert.hpp"
#include "headstart/learn/features.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/methods/outcome.hpp"
#include "headstart/methods/report_json.hpp"
#include "headstart/milp/conflict.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/solver.hpp"
#include "headstart/render/render.hpp"
#include "headstart/schedule/itinerary.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace py = pybind11;
using namespace headstart;

// None is no instance and no schedule: pybind11 would hand a null holder (or a null
// reference) to the bindings, and the first use crashes the interpreter. These casters
// refuse None, so every binding taking an Instance or a Schedule raises TypeError for it.
namespace pybind11::detail {
template <>
class type_caster<std::shared_ptr<headstart::Instance>>
    : public copyable_holder_caster<headstart::Instance, std::shared_ptr<headstart::Instance>> {
 public:
  bool load(handle src, bool convert) {
    if (src.is_none()) return false;
    return copyable_holder_caster<headstart::Instance, std::shared_ptr<headstart::Instance>>::load(
        src, convert);
  }
};
template <>
class type_caster<headstart::Schedule> : public type_caster_base<headstart::Schedule> {
 public:
  bool load(handle src, bool convert) {
    if (src.is_none()) return false;
    return type_caster_base<headstart::Schedule>::load(src, convert);
  }
};
}  // namespace pybind11::detail

namespace {

using InstancePtr = std::shared_ptr<Instance>;

// JSON crosses the boundary as text through Python's own json module: plain dicts and lists
// on the Python side, nlohmann::json on ours.
py::object toPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}
nlohmann::json fromPython(const py::handle& value, const std::string& what) {
  const std::string text = py::module_::import("json").attr("dumps")(value).cast<std::string>();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": not JSON data: " + e.what());
  }
}

// SIGINT during a solve: stop at the next safe point (as the CLI does) instead of Python's
// KeyboardInterrupt, which could not reach C++ code running without the GIL. The previous
// handler comes back afterwards.
class ScopedInterrupt {
 public:
  ScopedInterrupt() {
    setInterruptRequested(false);
    struct sigaction sa {};
    sa.sa_handler = [](int) { setInterruptRequested(true); };
    sigemptyset(&sa.sa_mask);
    installed_ = sigaction(SIGINT, &sa, &previous_) == 0;
  }
  ~ScopedInterrupt() {
    if (installed_) sigaction(SIGINT, &previous_, nullptr);
    setInterruptRequested(false);
  }
  ScopedInterrupt(const ScopedInterrupt&) = delete;
  ScopedInterrupt& operator=(const ScopedInterrupt&) = delete;

 private:
  struct sigaction previous_ {};
  bool installed_ = false;
};

const Instance& requireTravel(const Instance& inst) {
  if (!inst.hasTravel())
    throw InputError("instance \"" + inst.name() +
                     "\": travel: missing (a site without planned travel: plan it first)");
  return inst;
}
const Instance& requireTravel(const InstancePtr& inst) {
  return requireTravel(*inst);
}

// A schedule from what Python may hold: a Schedule, a list of task records, a schedule
// document (with "tasks").
Schedule scheduleFrom(const py::handle& value, const Instance& inst, const std::string& what) {
  if (py::isinstance<Schedule>(value)) {
    Schedule s = value.cast<Schedule>();
    if (static_cast<int>(s.tasks.size()) != inst.numTasks())
      throw InputError(what + ": " + std::to_string(s.tasks.size()) + " tasks, the instance has " +
                       std::to_string(inst.numTasks()));
    return s;
  }
  nlohmann::json j = fromPython(value, what);
  if (j.is_object() && j.contains("tasks")) j = j["tasks"];
  return scheduleTasksFromJson(j, inst, what);
}

py::array_t<double> matrix(int rows, int cols, const std::function<double(int, int)>& f) {
  py::array_t<double> a({rows, cols});
  auto m = a.mutable_unchecked<2>();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = f(r, c);
  return a;
}

// One entry per task of a schedule, as a numpy array.
template <typename T, typename Member>
py::array_t<T> perTask(const Schedule& s, Member ScheduledTask::*member) {
  py::array_t<T> a(static_cast<py::ssize_t>(s.tasks.size()));
  auto v = a.template mutable_unchecked<1>();
  for (std::size_t k = 0; k < s.tasks.size(); ++k) v(k) = static_cast<T>(s.tasks[k].*member);
  return a;
}

// One entry per task of an instance, as a numpy array.
py::array_t<double> perTaskOf(const Instance& inst, double Task::*member) {
  py::array_t<double> a(static_cast<py::ssize_t>(inst.numTasks()));
  auto v = a.mutable_unchecked<1>();
  for (int k = 0; k < inst.numTasks(); ++k) v(k) = inst.task(k).*member;
  return a;
}

// A Python policy registered under a name: C++ calls it with the GIL, on a copy of the
// instance (Python code takes Instance objects that own their data). A Python exception
// becomes a C++ error naming the policy (it may be raised in a bench worker process).
class PythonPolicy : public Policy {
 public:
  PythonPolicy(std::string name, py::object call)
      : name_(std::move(name)), call_(std::move(call)) {}
  ~PythonPolicy() override {
    py::gil_scoped_acquire gil;
    call_ = py::object();
  }
  std::string name() const override { return name_; }
  Schedule schedule(const Instance& instance) const override {
    py::gil_scoped_acquire gil;
    try {
      const py::object made = call_(std::make_shared<Instance>(instance));
      return scheduleFrom(made, instance, "policy " + name_ + "'s schedule");
    } catch (py::error_already_set& e) {
      throw std::runtime_error("policy " + name_ + " raised " + e.what());
    }
  }

 private:
  std::string name_;
  py::object call_;
};

// The names registered from Python: unregistered at exit, while the interpreter can still
// release their Python objects.
std::vector<std::string>& pythonPolicyNames() {
  static std::vector<std::string> names;
  return names;
}

py::object policyCall(const py::object& policy, const char* what) {
  if (py::hasattr(policy, "schedule")) return policy.attr("schedule");
  if (PyCallable_Check(policy.ptr())) return policy;
  throw InputError(std::string(what) +
                   ": a policy is a callable(instance) or an object with schedule(instance)");
}

// One dispatch step as Python sees it: the candidates, their features, the schedule so far.
struct PyStep {
  py::array_t<std::int32_t> agents, tasks;
  py::array_t<float> features;
  Schedule partial;
  int numScheduled = 0;
};

template <typename T>
py::array_t<T> vectorArray(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
py::array_t<float> rowsArray(const std::vector<float>& v, int cols) {
  const py::ssize_t rows = cols ? static_cast<py::ssize_t>(v.size()) / cols : 0;
  py::array_t<float> a({rows, static_cast<py::ssize_t>(cols)});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
py::dict edgesDict(const EdgeSet& e, int cols) {
  py::dict d;
  d["src"] = vectorArray(e.src);
  d["dst"] = vectorArray(e.dst);
  d["features"] = rowsArray(e.features, cols);
  return d;
}

// A picture of the site, with a schedule's routes, Gantt chart and violations when given.
void renderTo(const InstancePtr& inst, const std::string& path,
              const std::optional<Schedule>& schedule, int width, bool paths,
              const std::string& title, const std::string& timeAxis = "auto") {
  RenderOptions o;
  const auto axis = enumFromName<TimeAxis>(timeAxis);
  if (!axis)
    throw InputError(fmt::format("time_axis: \"{}\" is not one of {}{}", timeAxis,
                                 fmt::join(enumChoices<TimeAxis>(), ", "),
                                 didYouMean(timeAxis, enumChoices<TimeAxis>())));
  o.timeAxis = *axis;
  o.widthPixels = width;
  o.showPaths = paths;
  o.title = title;
  if (schedule) {
    requireTravel(inst);
    o.schedule = &*schedule;
  }
  renderInstance(*inst, path, o);
}

struct PyResult {
  MethodResult r;
  std::shared_ptr<Instance> instance;  ///< what it scheduled (the itinerary's travel times)
  double policySeconds = 0.0;          ///< a Python policy's own time (counted in seconds)
  ResultSummary summary;               ///< the result contract (methods/outcome.hpp)
};

// A Python value as an option's value; the option's own check follows.
OptionValue pythonOptionValue(const OptionSpec& spec, const py::handle& v,
                              const std::string& label) {
  auto wrong = [&](const char* what) {
    return InputError(fmt::format("{} must be {}, not {}", label, what,
                                  py::str(py::type::of(v).attr("__name__")).cast<std::string>()));
  };
  switch (spec.type) {
    case OptionType::Flag:
      if (!py::isinstance<py::bool_>(v)) throw wrong("True or False");
      return v.cast<bool>();
    case OptionType::Integer:
      if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) throw wrong("an integer");
      try {
        return v.cast<long long>();
      } catch (const py::cast_error&) {
        throw InputError(fmt::format("{} must be an integer in [{}, {}]", label,
                                     formatNumber(spec.min), formatNumber(spec.max)));
      }
    case OptionType::Real:
      if (py::isinstance<py::bool_>(v) ||
          !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw wrong("a number");
      return v.cast<double>();
    default:
      if (!py::isinstance<py::str>(v)) throw wrong("a string");
      return v.cast<std::string>();
  }
}

// Keyword arguments onto the fields of a bound option set: an unknown keyword is a TypeError
// with the nearest known one, a bad value a ValueError naming the keyword.
template <class T>
void applyKeywords(const OptionSet<T>& set, T& target, const py::kwargs& kwargs,
                   const std::string& where) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key).cast<std::string>();
    const BoundOption<T>* o = nullptr;
    for (const BoundOption<T>& b : set.options())
      if (b.spec.field == name) o = &b;
    if (!o)
      throw py::type_error(fmt::format("{}() got an unexpected keyword argument '{}'{}", where,
                                       name, didYouMean(name, set.fields())));
    const std::string label = where + ": " + name;
    set.assign(target, *o, pythonOptionValue(o->spec, value, label), label);
  }
}

// The registry's options as Python dicts (solve_options(), bench_options()).
template <class T>
py::list optionList(const OptionSet<T>& set) {
  py::list out;
  for (const BoundOption<T>& o : set.options()) {
    py::dict d;
    d["name"] = o.spec.field;
    d["flag"] = "--" + o.spec.name;
    d["type"] = o.spec.type == OptionType::Integer ? "int"
                : o.spec.type == OptionType::Real  ? "float"
                : o.spec.type == OptionType::Flag  ? "bool"
                                                   : "str";
    d["default"] = toPython(optionValueJson(o.defaultValue));
    if (o.spec.type == OptionType::Integer || o.spec.type == OptionType::Real) {
      d["min"] = o.spec.min;
      d["max"] = o.spec.max;
    }
    if (o.spec.type == OptionType::Choice) d["choices"] = o.spec.choices;
    d["group"] = o.spec.group;
    d["help"] = o.spec.help;
    out.append(d);
  }
  return out;
}

PyResult solve(const InstancePtr& instance, const std::string& method, const py::object& warmStart,
               const py::object& onIncumbent, const py::object& onProgress,
               const py::kwargs& options) {
  const Instance& inst = requireTravel(instance);
  MethodContext ctx;
  // Every keyword is a registered method option, checked as the command line checks it.
  applyKeywords(methodOptions(), ctx, options, "solve");
  const double timeLimit = ctx.timeLimitSeconds;
  PyResult out;
  out.instance = instance;
  if (!warmStart.is_none()) {
    if (py::isinstance<py::str>(warmStart)) {
      setStart(ctx, warmStart.cast<std::string>(), inst, "warm_start");
    } else if (py::hasattr(warmStart, "schedule") || PyCallable_Check(warmStart.ptr())) {
      // A user's policy: an object with schedule(instance), or a callable(instance).
      const py::object call = policyCall(warmStart, "warm_start");
      const auto t0 = std::chrono::steady_clock::now();
      const py::object made = call(instance);
      out.policySeconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ctx.start = scheduleFrom(made, inst, "warm_start policy's schedule");
      ctx.startName =
          "python:" + py::str(py::type::of(warmStart).attr("__name__")).cast<std::string>();
      ctx.timeLimitSeconds = std::max(0.01, timeLimit - out.policySeconds);
    } else {
      ctx.start = scheduleFrom(warmStart, inst, "warm_start");
      ctx.startName = "given";
    }
  }
  // The user's incumbent callback runs with the GIL; an exception in it stops the method and
  // is raised from solve().
  std::optional<py::error_already_set> raised;
  if (!onIncumbent.is_none()) {
    if (!PyCallable_Check(onIncumbent.ptr()))
      throw InputError("on_incumbent: must be callable (seconds, objective) -> bool");
    ctx.onIncumbent = [&onIncumbent, &raised](double seconds, double value) {
      py::gil_scoped_acquire gil;
      try {
        const py::object r = onIncumbent(seconds, value);
        return r.is_none() || py::bool_(r).cast<bool>();
      } catch (py::error_already_set& e) {
        raised = std::move(e);
        return false;
      }
    };
  }
  if (!onProgress.is_none()) {
    if (!PyCallable_Check(onProgress.ptr()))
      throw InputError("on_progress: must be callable (dict) -> None");
    if (!(ctx.progressSeconds > 0))
      throw InputError("progress_every: must be positive with on_progress, not " +
                       formatNumber(ctx.progressSeconds));
    ctx.onProgress = [&onProgress, &raised](const MethodProgress& p) {
      py::gil_scoped_acquire gil;
      if (raised) return;
      try {
        py::dict d;
        d["seconds"] = p.seconds;
        d["stage"] = p.stage;
        d["objective"] = p.objective;
        d["bound"] = p.bound;
        d[p.stage == "lns" ? "sub_milps" : "nodes"] = p.work;
        onProgress(d);
      } catch (py::error_already_set& e) {
        raised = std::move(e);
      }
    };
  }
  {
    ScopedInterrupt interrupt;
    py::gil_scoped_release release;
    out.r = runMethod(method, inst, ctx);
  }
  if (raised) throw std::move(*raised);
  out.r.seconds += out.policySeconds;
  out.summary =
      summarizeResult(inst, out.r, ctx.milp.objective, ctx.milp.solver, ctx.lns.deterministic);
  return out;
}

}  // namespace

namespace {

// The witnesses of the Python instances that came from a file or the generator, by instance:
// an instance file's witness is not part of the instance (io/instance_json.hpp), but a Python
// user who generates, saves and benches expects the file to keep it. Each entry lives as long
// as its instance (the holder's deleter drops it).
std::mutex& witnessMutex() {
  static std::mutex mutex;
  return mutex;
}
std::map<const Instance*, Schedule>& witnesses() {
  static std::map<const Instance*, Schedule> table;
  return table;
}

std::shared_ptr<Instance> heldInstance(InstanceFile file) {
  auto* instance = new Instance(std::move(file.instance));
  if (file.witness) {
    const std::lock_guard lock(witnessMutex());
    witnesses()[instance] = std::move(*file.witness);
  }
  return std::shared_ptr<Instance>(instance, [](Instance* p) {
    {
      const std::lock_guard lock(witnessMutex());
      witnesses().erase(p);
    }
    delete p;
  });
}

std::optional<Schedule> witnessOf(const Instance& instance) {
  const std::lock_guard lock(witnessMutex());
  const auto it = witnesses().find(&instance);
  return it == witnesses().end() ? std::nullopt : std::optional(it->second);
}

// The Instance class: reading, building from data, its sizes and bounds.
void bindInstance(py::module_& m) {
  py::class_<Instance, std::shared_ptr<Instance>>(m, "Instance",
                                                  "A validated scheduling instance (immutable).")
      .def_static(
          "load",
          [](const std::string& path, bool bestEffort) {
            return heldInstance(readInstanceFile(path, bestEffort));
          },
          py::arg("path"), py::kw_only(), py::arg("best_effort") = false,
          "Reads an instance (or site) file; errors name the file and the field. best_effort: "
          "accept tasks whose window is shorter than their fastest duration (they can never be "
          "on time; instance.never_on_time names them): only objective='on-time' solves such an "
          "instance, scheduling them late.")
      .def_static(
          "from_dict",
          [](const py::object& d) {
            return heldInstance(instanceFileFromJson(fromPython(d, "instance"), "<dict>"));
          },
          py::arg("data"), "An instance from the file format as plain Python data.")
      .def(
          "to_dict",
          [](const Instance& i) {
            const std::optional<Schedule> w = witnessOf(i);
            return toPython(instanceToJson(i, w ? &*w : nullptr));
          },
          "The instance in the file format, as plain Python data.")
      .def(
          "save",
          [](const Instance& i, const std::string& path) {
            const std::optional<Schedule> w = witnessOf(i);
            writeInstance(path, i, w ? &*w : nullptr);
          },
          py::arg("path"), "Writes the instance file atomically.")
      .def_property_readonly("name", &Instance::name)
      .def_property_readonly("num_agents", &Instance::numAgents)
      .def_property_readonly("num_tasks", &Instance::numTasks)
      .def_property_readonly("fingerprint", &Instance::fingerprint)
      .def_property_readonly("has_travel", &Instance::hasTravel)
      .def_property_readonly(
          "never_on_time",
          [](const Instance& inst) {
            std::vector<std::string> ids;
            for (const int k : inst.neverOnTime()) ids.push_back(inst.task(k).id);
            return ids;
          },
          "The tasks that can never be on time (loaded with best_effort=True), in order.")
      .def_property_readonly("agent_ids",
                             [](const Instance& i) {
                               std::vector<std::string> v;
                               for (int a = 0; a < i.numAgents(); ++a) v.push_back(i.agent(a).id);
                               return v;
                             })
      .def_property_readonly("task_ids",
                             [](const Instance& i) {
                               std::vector<std::string> v;
                               for (int k = 0; k < i.numTasks(); ++k) v.push_back(i.task(k).id);
                               return v;
                             })
      .def_property_readonly(
          "releases", [](const Instance& i) { return perTaskOf(i, &Task::releaseSeconds); },
          "Release time of each task (seconds), shape (tasks,).")
      .def_property_readonly(
          "deadlines", [](const Instance& i) { return perTaskOf(i, &Task::deadlineSeconds); },
          "Deadline of each task (seconds), shape (tasks,).")
      .def_property_readonly(
          "durations",
          [](const Instance& i) {
            return matrix(i.numAgents(), i.numTasks(), [&](int a, int k) {
              return i.canDo(a, k) ? i.duration(a, k) : std::numeric_limits<double>::quiet_NaN();
            });
          },
          "Duration of each task per agent, shape (agents, tasks); NaN where the agent cannot.")
      .def_property_readonly(
          "able",
          [](const Instance& i) {
            py::array_t<bool> a({i.numAgents(), i.numTasks()});
            auto v = a.mutable_unchecked<2>();
            for (int r = 0; r < i.numAgents(); ++r)
              for (int k = 0; k < i.numTasks(); ++k) v(r, k) = i.canDo(r, k);
            return a;
          },
          "Whether each agent can do each task, shape (agents, tasks).")
      .def(
          "travel_from_start",
          [](const Instance& i) {
            requireTravel(i);
            return matrix(i.numAgents(), i.numTasks(),
                          [&](int a, int k) { return i.travelFromStart(a, k); });
          },
          "Seconds from each agent's start to each task, shape (agents, tasks); inf: no path.")
      .def(
          "travel_between",
          [](const Instance& i, int agent) {
            requireTravel(i);
            if (agent < 0 || agent >= i.numAgents())
              throw InputError("agent: must be in 0.." + std::to_string(i.numAgents() - 1) +
                               ", not " + std::to_string(agent));
            return matrix(i.numTasks(), i.numTasks(), [&](int a, int b) {
              return a == b ? 0.0 : i.travelBetween(agent, a, b);
            });
          },
          py::arg("agent"),
          "Seconds from task to task for one agent, shape (tasks, tasks); inf: no path.")
      .def_property_readonly(
          "order",
          [](const Instance& i) {
            std::vector<std::tuple<int, int, double>> v;
            for (const auto& o : i.order()) v.emplace_back(o.before, o.after, o.waitSeconds);
            return v;
          },
          "Order constraints as (before, after, wait seconds) task indices.")
      .def("makespan_lower_bound", &makespanLowerBound,
           "A lower bound on every feasible schedule's makespan (the search stops at it).")
      .def("__repr__", [](const Instance& i) {
        return "<headstart.Instance " + i.name() + ": " + std::to_string(i.numAgents()) +
               " agents, " + std::to_string(i.numTasks()) + " tasks>";
      });
}

// The Schedule class: plain data both ways, numpy views, sequences.
void bindSchedule(py::module_& m) {
  py::class_<Schedule>(m, "Schedule",
                       "Who does each task and when (indexed by task; agent -1 = unscheduled).")
      .def(py::init([](const InstancePtr& inst, const py::object& data) {
             return scheduleFrom(data, *inst, "schedule");
           }),
           py::arg("instance"), py::arg("data"),
           "From task records [{'task', 'agent', 'start', 'finish'}] or a schedule document.")
      .def_static(
          "from_arrays",
          [](const InstancePtr& inst, const std::vector<int>& agents,
             const std::vector<double>& starts) {
            // Finishes follow from the durations; the validator judges the rest.
            if (static_cast<int>(agents.size()) != inst->numTasks() ||
                starts.size() != agents.size())
              throw InputError("from_arrays: agents and starts must have one entry per task (" +
                               std::to_string(inst->numTasks()) + ")");
            Schedule s;
            s.tasks.resize(agents.size());
            for (std::size_t k = 0; k < agents.size(); ++k) {
              const int a = agents[k];
              if (a < -1 || a >= inst->numAgents())
                throw InputError("from_arrays: agents[" + std::to_string(k) + "]: no agent " +
                                 std::to_string(a));
              s.tasks[k].agent = a;
              s.tasks[k].start = starts[k];
              s.tasks[k].finish = a >= 0 && inst->canDo(a, static_cast<int>(k))
                                      ? starts[k] + inst->duration(a, static_cast<int>(k))
                                      : starts[k];
            }
            return s;
          },
          py::arg("instance"), py::arg("agents"), py::arg("starts"),
          "From an agent index (or -1) and a start time per task.")
      .def_static(
          "from_sequences",
          [](const InstancePtr& inst, const std::vector<std::vector<int>>& sequences) {
            if (static_cast<int>(sequences.size()) != inst->numAgents())
              throw InputError("from_sequences: one sequence per agent (" +
                               std::to_string(inst->numAgents()) + "), not " +
                               std::to_string(sequences.size()));
            const TimingResult t =
                timeSequences(requireTravel(inst), sequences, OrderHandling::Respect);
            if (!t.complete) throw InputError("from_sequences: " + t.problem);
            return t.schedule;
          },
          py::arg("instance"), py::arg("sequences"),
          "Times per-agent task sequences (task indices) at their earliest starts.")
      .def_static(
          "load",
          [](const std::string& path, const InstancePtr& inst) {
            return readSchedule(path, *inst).schedule;
          },
          py::arg("path"), py::arg("instance"))
      .def(
          "save",
          [](const Schedule& s, const std::string& path, const InstancePtr& inst,
             const std::string& method) { writeSchedule(path, requireTravel(inst), s, method); },
          py::arg("path"), py::arg("instance"), py::arg("method") = "python")
      .def(
          "to_dict",
          [](const Schedule& s, const InstancePtr& inst) {
            return toPython(scheduleTasksToJson(*inst, s));
          },
          py::arg("instance"), "Task records with task and agent ids, as in schedule files.")
      .def_property_readonly(
          "agents", [](const Schedule& s) { return perTask<int>(s, &ScheduledTask::agent); })
      .def_property_readonly(
          "starts", [](const Schedule& s) { return perTask<double>(s, &ScheduledTask::start); })
      .def_property_readonly(
          "finishes", [](const Schedule& s) { return perTask<double>(s, &ScheduledTask::finish); })
      .def_property_readonly("makespan", [](const Schedule& s) { return makespan(s); })
      .def(
          "sequences",
          [](const Schedule& s, const InstancePtr& inst) {
            return agentSequences(s, inst->numAgents());
          },
          py::arg("instance"), "Each agent's task indices in order of start.")
      .def("__len__", [](const Schedule& s) { return s.tasks.size(); })
      .def("__eq__", [](const Schedule& a, const Schedule& b) { return a == b; })
      .def("__repr__", [](const Schedule& s) {
        return "<headstart.Schedule " + std::to_string(s.tasks.size()) + " tasks, makespan " +
               std::to_string(makespan(s)) + " s>";
      });
}

// The Result of solve().
void bindResult(py::module_& m) {
  py::class_<PyResult>(m, "Result", "What a method returned.")
      .def_property_readonly("method", [](const PyResult& p) { return p.r.method; })
      .def_property_readonly(
          "status", [](const PyResult& p) { return p.summary.status; },
          "optimal, feasible, infeasible, no-solution, interrupted or error (the schedule "
          "file's `status`)")
      .def_property_readonly(
          "stop_reason", [](const PyResult& p) { return p.summary.stopReason; },
          "what ended the method (the schedule file's `stop_reason`)")
      .def_property_readonly(
          "objective",
          [](const PyResult& p) -> py::object {
            if (!p.summary.objectiveValue) return py::none();
            return py::float_(*p.summary.objectiveValue);
          },
          "The objective's value for the schedule (the makespan, the total completion time or "
          "the on-time objective); None without a schedule.")
      .def_property_readonly(
          "bound_kind",
          [](const PyResult& p) { return std::string(enumName(p.summary.boundKind)); },
          "Where `bound` comes from: engine (proven by a MILP engine or CP-SAT), "
          "makespan-lower-bound (the windows' bound) or none.")
      .def_property_readonly(
          "bound_engine",
          [](const PyResult& p) -> py::object {
            if (p.summary.boundKind != BoundKind::Engine) return py::none();
            return py::str(p.summary.boundEngine);
          },
          "The engine that proved `bound` (cbc, glpk, highs, cpsat); None for other kinds.")
      .def_property_readonly(
          "gap",
          [](const PyResult& p) -> py::object {
            if (!p.summary.gap) return py::none();
            return py::float_(*p.summary.gap);
          },
          "(objective - bound) / objective of a feasible schedule; None without one or a bound.")
      .def_property_readonly(
          "bound_note",
          [](const PyResult& p) -> py::object {
            if (p.summary.boundNote.empty()) return py::none();
            return py::str(p.summary.boundNote);
          },
          "Why the bound is weak where the gap is over 10%; else None.")
      .def_property_readonly(
          "late_tasks",
          [](const PyResult& p) -> py::object {
            if (!p.summary.hasSchedule) return py::none();
            return py::cast(p.summary.lateTasks);
          },
          "The ids of the tasks the schedule does not do as the instance asks (late, or "
          "breaking an order or skill); [] when feasible; None without a schedule.")
      .def_property_readonly(
          "seconds_to_first",
          [](const PyResult& p) -> py::object {
            if (!p.summary.secondsToFirst) return py::none();
            return py::float_(*p.summary.secondsToFirst);
          },
          "When the run had its first feasible schedule (seconds on the method's clock); None "
          "where it found none.")
      .def_property_readonly(
          "least_late",
          [](const PyResult& p) -> py::object {
            if (!p.summary.leastLate || !p.r.leastLate) return py::none();
            return py::cast(*p.r.leastLate);
          },
          "Where no feasible schedule was found: the least-late complete one repair reached "
          "(what the CLI writes, with status no-solution); else None.")
      .def(
          "contract", [](const PyResult& p) { return toPython(toJson(p.summary)); },
          "The result contract as a dict: the fields the schedule file has at its top level "
          "(objective, objective_kind, bound, bound_kind, gap, status, stop_reason, feasible, "
          "late_tasks, and bound_engine, bound_note, least_late where they apply).")
      .def_property_readonly(
          "best_stage", [](const PyResult& p) { return p.r.bestStage; },
          "The stage whose schedule this is: start, repair, lns, trust-region, local-branching, "
          "proof, milp, or the constructive method's name.")
      .def_property_readonly(
          "plan",
          [](const PyResult& p) {
            return p.r.plan ? toPython(toJson(*p.r.plan)) : py::object(py::none());
          },
          "auto's plan (method, start, policy_rollouts, reason, ...); None for other methods.")
      .def_property_readonly(
          "schedule", [](const PyResult& p) { return p.r.schedule; },
          "The schedule (None when the method found none).")
      .def(
          "to_rows",
          [](const PyResult& p) {
            py::list rows;
            if (!p.r.schedule || !p.instance) return rows;
            auto num = [](double v) -> py::object {
              return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none());
            };
            const MomentText clock = importedClockText(p.instance->data().provenance);
            auto moment = [&clock](double v) -> py::object {
              return std::isfinite(v) ? py::object(py::str(clock(v))) : py::object(py::none());
            };
            for (const ItineraryStop& st : itinerary(*p.instance, *p.r.schedule)) {
              py::dict d;
              d["agent"] =
                  st.agent.empty() ? py::object(py::none()) : py::object(py::str(st.agent));
              d["order"] = st.order;
              d["task"] = st.task;
              d["travel"] = num(st.travel);
              d["arrival"] = num(st.arrival);
              d["wait"] = num(st.wait);
              d["start"] = st.start;
              d["finish"] = st.finish;
              d["deadline"] = st.deadline;
              d["late"] = st.late;
              d["feasible"] = st.feasible;
              d["problem"] = st.problem;
              if (clock) {
                d["arrival_clock"] = moment(st.arrival);
                d["start_clock"] = moment(st.start);
                d["finish_clock"] = moment(st.finish);
                d["deadline_clock"] = moment(st.deadline);
              }
              rows.append(d);
            }
            return rows;
          },
          "The itinerary: one dict per stop, agent by agent in order of start (agent, order, "
          "task, travel, arrival, wait, start, finish, deadline, late, feasible, problem; "
          "seconds, None where no path exists; and arrival_clock, start_clock, finish_clock, "
          "deadline_clock for an instance imported with clock times: the columns of "
          "write_csv()); empty without a schedule.")
      .def(
          "write_csv",
          [](const PyResult& p, const std::string& path) {
            if (!p.r.schedule || !p.instance)
              throw InputError("write_csv: the result holds no schedule");
            writeFileAtomic(path, itineraryCsv(itinerary(*p.instance, *p.r.schedule),
                                               importedClockText(p.instance->data().provenance)));
          },
          py::arg("path"),
          "Writes the itinerary as CSV (the columns of to_rows(); what `headstart solve --out "
          "FILE.csv` writes).")
      .def_property_readonly(
          "feasible", [](const PyResult& p) { return p.summary.feasible; },
          "The validator's verdict on the schedule (on `least_late` where that is the one).")
      .def_property_readonly("makespan",
                             [](const PyResult& p) -> py::object {
                               if (!p.r.schedule) return py::none();
                               return py::float_(p.r.makespan);
                             })
      .def_property_readonly(
          "seconds", [](const PyResult& p) { return p.r.seconds; },
          "The whole method, a Python policy's own time included.")
      .def_property_readonly("policy_seconds", [](const PyResult& p) { return p.policySeconds; })
      .def_property_readonly("start_seconds", [](const PyResult& p) { return p.r.startSeconds; })
      .def_property_readonly("head_start_seconds",
                             [](const PyResult& p) { return p.r.headStartSeconds; })
      .def_property_readonly(
          "trajectory",
          [](const PyResult& p) {
            std::vector<std::tuple<double, double, double>> v;
            for (const auto& e : p.r.trajectory) v.emplace_back(e.seconds, e.objective, e.bound);
            return v;
          },
          "Each improving incumbent: (seconds, makespan, bound); the bound is -inf where "
          "unknown.")
      .def_property_readonly("raw_start", [](const PyResult& p) { return p.r.rawStart; })
      .def_property_readonly("used_start", [](const PyResult& p) { return p.r.usedStart; })
      .def_property_readonly("start_source", [](const PyResult& p) { return p.r.startSource; })
      .def_property_readonly(
          "head_start", [](const PyResult& p) { return toPython(toJson(p.r.headStart)); },
          "What repair and LNS did, as in schedule files.")
      .def_property_readonly(
          "escalation",
          [](const PyResult& p) {
            return p.r.escalation ? toPython(toJson(*p.r.escalation)) : py::object(py::none());
          },
          "the full MILP handed to a second engine (escalate_to): from, to, at, first (status, "
          "objective, bound, nodes), status, objective, bound, nodes, start_makespan, cutoff, "
          "improved, seconds; else None")
      .def_property_readonly(
          "rollouts",
          [](const PyResult& p) {
            return p.r.rollouts ? toPython(toJson(*p.r.rollouts)) : py::object(py::none());
          },
          "the best-of-rollouts record of a learned schedule or start (policy_rollouts > 1): "
          "policy, model, rollouts, temperature, seed, chosen (0: the greedy one), feasible, "
          "violation; else None")
      .def_property_readonly(
          "bound",
          [](const PyResult& p) -> py::object {
            if (!p.summary.bound) return py::none();
            return py::float_(*p.summary.bound);
          },
          "The best lower bound on the objective known (its source in `bound_kind`); None "
          "where none is (the on-time objective without a MILP).")
      .def_property_readonly("nodes",
                             [](const PyResult& p) -> py::object {
                               if (!p.r.milp) return py::none();
                               return py::int_(p.r.milp->solve.nodes);
                             })
      .def_property_readonly("message", [](const PyResult& p) { return p.r.message; })
      .def("__repr__", [](const PyResult& p) {
        return "<headstart.Result " + p.r.method + ": " + toString(p.r.status) + " (" +
               toString(p.r.stopReason) + ")" +
               (p.r.schedule ? ", makespan " + std::to_string(p.r.makespan) + " s" : "") + ">";
      });
}

// generate, import_instance, the method registry, solve and its options, versions, users' policies.
void bindMethods(py::module_& m) {
  m.def(
      "generate",
      [](int agents, int tasks, std::uint64_t seed, int obstacles, double releaseSlack,
         double deadlineSlack, double skillProbability, double precedenceDensity, double siteWidth,
         double siteHeight) {
        GeneratorParams p;
        p.numAgents = agents;
        p.numTasks = tasks;
        p.numObstacles = obstacles;
        p.releaseSlack = releaseSlack;
        p.deadlineSlack = deadlineSlack;
        p.skillProbability = skillProbability;
        p.precedenceDensity = precedenceDensity;
        p.siteWidthMeters = siteWidth;
        p.siteHeightMeters = siteHeight;
        p.validate();
        py::gil_scoped_release release;
        GeneratedInstance g = generateWithWitness(p, seed);
        return heldInstance({std::move(g.instance), std::move(g.witness)});
      },
      py::arg("agents") = 10, py::arg("tasks") = 20, py::arg("seed") = 1, py::arg("obstacles") = 8,
      py::arg("release_slack") = 0.3, py::arg("deadline_slack") = 0.3,
      py::arg("skill_probability") = 0.8, py::arg("precedence_density") = 0.2,
      py::arg("site_width") = 100.0, py::arg("site_height") = 100.0,
      "A seeded construction-like instance (travel planned), as `headstart generate`.");

  m.def(
      "import_instance",
      [](const py::object& source, const std::string& name, const std::string& timeUnit,
         const std::string& timeOrigin, bool bestEffort) {
        ImportOptions o;
        o.name = name;
        o.bestEffort = bestEffort;
        const auto unit = enumFromName<TimeUnit>(timeUnit);
        if (!unit)
          throw InputError("time_unit: \"" + timeUnit + "\" is not one of s, min, h" +
                           didYouMean(timeUnit, enumChoices<TimeUnit>()));
        o.timeUnit = *unit;
        o.timeOrigin = timeOrigin;
        if (py::isinstance<py::str>(source)) {
          const std::string path = source.cast<std::string>();
          py::gil_scoped_release release;
          return std::make_shared<Instance>(importInstance(path, o));
        }
        return std::make_shared<Instance>(
            importDocument(fromPython(source, "import document"), "<dict>", o));
      },
      py::arg("source"), py::arg("name") = "", py::arg("time_unit") = "s",
      py::arg("time_origin") = "", py::kw_only(), py::arg("best_effort") = false,
      "An instance from your own data, as `headstart import`: a folder of CSV files "
      "(agents.csv, tasks.csv, order.csv, site.json, travel.csv), an import .json file, or the "
      "import document as a dict (docs/formats.md, \"Import\"). A travel-time matrix is used "
      "as given; without one the site is planned. CSV folders: time_unit (s, min, h) for plain "
      "numbers in time cells, time_origin (HH:MM[:SS]) for clock times. best_effort: accept "
      "tasks that can never be on time (as Instance.load).");

  m.def(
      "methods",
      [] {
        std::vector<py::dict> v;
        for (const auto& mi : methodRegistry()) {
          py::dict d;
          d["name"] = mi.name;
          d["kind"] = toString(mi.kind);
          d["description"] = mi.description;
          d["takes_start"] = mi.takesStart;
          d["user"] = mi.user;
          v.push_back(d);
        }
        return v;
      },
      "Every registered method: name, kind, description, whether it takes a warm start.");

  m.def("solve", &solve, py::arg("instance"), py::arg("method") = kDefaultMethod,
        py::arg("warm_start") = py::none(), py::kw_only(), py::arg("on_incumbent") = py::none(),
        py::arg("on_progress") = py::none(),
        "Runs a registered method (see methods()). warm_start: None, a constructive method's "
        "name, a schedule file, a Schedule, task records, or a policy (a callable taking the "
        "instance, or an object with schedule(instance)) returning one of those. Ctrl-C stops "
        "the method at its next safe point; it then returns with stop_reason 'interrupted'. "
        "on_incumbent(seconds, objective) is called on each new best schedule of any stage; "
        "returning False stops the method (stop_reason 'callback'). on_progress(dict) is "
        "called about every progress_every seconds while a MILP or LNS stage runs, with "
        "seconds, stage ('milp' or 'lns'), objective, bound (inf when none) and nodes or "
        "sub_milps. trust_region ('bc' or 'bcrl', pipelines): "
        "predict-and-search before the proof; proof_bounds ('on', 'off'): the proof on the "
        "model tightened by the polished start's makespan; proof_branching ('off', 'start', "
        "'bc', 'bcrl'): CBC's branching priorities from the start or a policy's prediction; "
        "prediction_samples: the rollouts of that prediction (and of lns_guidance's, "
        "trust_region's); prediction: 'rollouts' (the shares of those sampled rollouts) or "
        "'softmax' (the network's softmax over each task's agents in the greedy rollout: one "
        "rollout, no sampling); trust_region_share, trust_region_delta: the share of the tasks "
        "that keep the predicted agent, and how many of those may change it. "
        "policy_rollouts (bc, bcrl, cedf as the method or the start): the best of the greedy "
        "schedule and policy_rollouts - 1 sampled at policy_temperature (cedf: "
        "heuristic_temperature), seeded by seed (result.rollouts says which was chosen). "
        "Stopping rules beside "
        "time_limit: gap (stop within this relative gap of a proven bound, stop_reason 'gap'), "
        "node_limit (the MILP's nodes, 'node-limit'), first_feasible ('first-feasible'). "
        "objective: makespan, total-completion, or on-time (milp: as many tasks on time as "
        "possible, then the makespan; the late tasks are the validator's violations). Every "
        "other keyword is a method option of the registry, as `headstart solve` takes it "
        "(solve_options() lists them with their defaults; docs/options.md); a misspelt one is a "
        "TypeError that names the nearest.");
  m.def(
      "solve_options", [] { return optionList(methodOptions()); },
      "The keyword options of solve(): name, flag (the command line's), type, default, "
      "min/max or choices, group and help, in the registry's order.");
  m.def(
      "bench_options", [] { return optionList(benchOptionSet()); },
      "The keyword options of bench() that set the folder's stages and time limits, with "
      "bench's defaults.");

  m.def("set_torch_threads", &setTorchThreads, py::arg("threads"),
        "libtorch's intra-op threads for the learned policies (the CLI uses 1). The process "
        "has one libtorch: with PyTorch imported this is torch.set_num_threads too.");
}

// The build's versions, and users' policies registered as methods.
void bindPolicies(py::module_& m) {
  m.def(
      "versions",
      [] {
        const RunProvenance prov = runProvenance();
        py::dict d;
        d["commit"] = prov.commit;
        d["solvers"] = solverVersions();
        d["torch"] = torchVersion();
        d["cpu"] = prov.cpu;
        return d;
      },
      "The commit this module was built from, the versions of CBC, GLPK, HiGHS and libtorch, and "
      "the CPU (for benchmark records).");

  m.def(
      "register_policy",
      [](const py::object& policy, const std::string& name, const std::string& description) {
        std::string n = name;
        if (n.empty()) {
          if (py::hasattr(policy, "name") && py::isinstance<py::str>(policy.attr("name")))
            n = policy.attr("name").cast<std::string>();
          else
            throw InputError("register_policy: name: give one (the policy has no name attribute)");
        }
        registerPolicy(std::make_shared<PythonPolicy>(n, policyCall(policy, "register_policy")),
                       description);
        auto& names = pythonPolicyNames();
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
        return n;
      },
      py::arg("policy"), py::arg("name") = "", py::arg("description") = "",
      "Registers a Python policy (a callable(instance) or an object with schedule(instance), "
      "returning a Schedule or task records) as a constructive method of that name (default: "
      "its `name` attribute): then solve(method=NAME), warm_start=NAME, bench methods NAME, "
      "NAME+lns, NAME+repair and evaluate use it like a built-in policy. Its schedules are "
      "checked (an agent that cannot do a task is a ValueError naming both). Returns the name.");
  m.def(
      "unregister_policy",
      [](const std::string& name) {
        auto& names = pythonPolicyNames();
        names.erase(std::remove(names.begin(), names.end(), name), names.end());
        return unregisterPolicy(name);
      },
      py::arg("name"), "Removes a registered policy; False when none has that name.");
}

// Dispatch steps, features and the expert data of the learned policies.
void bindLearning(py::module_& m) {
  py::class_<PyStep>(m, "DispatchStep",
                     "One dispatch step: the candidate (agent, task) pairs whose task is ready "
                     "and unscheduled, their features, and the schedule so far.")
      .def_readonly("agents", &PyStep::agents, "Candidate agents, shape (candidates,).")
      .def_readonly("tasks", &PyStep::tasks, "Candidate tasks, shape (candidates,).")
      .def_readonly("features", &PyStep::features,
                    "Candidate features, shape (candidates, len(candidate_feature_names())); "
                    "what the learned policies score (docs/learning.md).")
      .def_readonly("schedule", &PyStep::partial,
                    "The partial schedule (unscheduled tasks: agent -1).")
      .def_readonly("num_scheduled", &PyStep::numScheduled)
      .def("__len__", [](const PyStep& s) { return s.agents.size(); });

  m.def(
      "dispatch",
      [](const InstancePtr& inst, const py::object& choose) {
        if (!PyCallable_Check(choose.ptr()))
          throw InputError("dispatch: choose must be callable(step) -> candidate index");
        return dispatchSchedule(
            requireTravel(inst), [&](const DecisionStep& d, const Schedule& partial) {
              PyStep step{vectorArray(d.agent), vectorArray(d.task),
                          rowsArray(d.features, kCandidateFeatures), partial, 0};
              for (const ScheduledTask& t : partial.tasks) step.numScheduled += t.agent >= 0;
              const py::object c = choose(step);
              if (!py::isinstance<py::int_>(c) && !py::hasattr(c, "__index__"))
                throw InputError("dispatch: choose must return a candidate index (an int)");
              return py::int_(c).cast<int>();
            });
      },
      py::arg("instance"), py::arg("choose"),
      "Builds a schedule through the timing engine, asking choose(step) for the index of the "
      "candidate to append at each step (see DispatchStep): the way the learned policies "
      "dispatch, with your own choice.");

  m.def("candidate_feature_names", &candidateFeatureNames,
        "The columns of DispatchStep.features and expert_steps()['features'].");
  m.def("agent_feature_names", &agentFeatureNames, "The columns of instance_graph()['agents'].");
  m.def("task_feature_names", &taskFeatureNames, "The columns of instance_graph()['tasks'].");

  m.def(
      "instance_graph",
      [](const InstancePtr& inst) {
        const InstanceGraph g = instanceGraph(requireTravel(inst));
        py::dict d;
        d["agents"] = rowsArray(g.agentFeatures, kAgentFeatures);
        d["tasks"] = rowsArray(g.taskFeatures, kTaskFeatures);
        d["agent_to_task"] = edgesDict(g.agentToTask, kAgentTaskEdgeFeatures);
        d["task_to_agent"] = edgesDict(g.taskToAgent, kAgentTaskEdgeFeatures);
        d["order_forward"] = edgesDict(g.orderForward, kTaskTaskEdgeFeatures);
        d["order_backward"] = edgesDict(g.orderBackward, kTaskTaskEdgeFeatures);
        d["near_travel"] = edgesDict(g.nearTravel, kTaskTaskEdgeFeatures);
        d["feature_layout"] = kFeatureLayoutVersion;
        return d;
      },
      py::arg("instance"),
      "The heterogeneous graph the learned policies encode: node features (agents, tasks) "
      "and edge sets (src, dst, features), as numpy arrays.");

  m.def(
      "expert_steps",
      [](const InstancePtr& instance, const Schedule& expert) {
        const Instance& inst = requireTravel(instance);
        std::vector<std::pair<int, int>> decisions;
        try {
          decisions = dispatchDecisions(inst, expert);
        } catch (const std::invalid_argument& e) {
          throw InputError(std::string("expert_steps: schedule: ") + e.what());
        }
        std::vector<float> features;
        std::vector<std::int32_t> agents, tasks, stepOf;
        std::vector<std::int64_t> chosen, offsets;
        TimingEngine engine(inst, OrderHandling::Respect);
        DecisionStep step;
        for (std::size_t n = 0; n < decisions.size(); ++n) {
          decisionStep(inst, engine, step);
          offsets.push_back(static_cast<std::int64_t>(agents.size()));
          std::int64_t pick = -1;
          for (int c = 0; c < step.size(); ++c) {
            if (step.agent[c] == decisions[n].first && step.task[c] == decisions[n].second)
              pick = c;
            stepOf.push_back(static_cast<std::int32_t>(n));
          }
          chosen.push_back(pick);
          agents.insert(agents.end(), step.agent.begin(), step.agent.end());
          tasks.insert(tasks.end(), step.task.begin(), step.task.end());
          features.insert(features.end(), step.features.begin(), step.features.end());
          engine.append(decisions[n].first, decisions[n].second);
        }
        py::dict d;
        d["features"] = rowsArray(features, kCandidateFeatures);
        d["agents"] = vectorArray(agents);
        d["tasks"] = vectorArray(tasks);
        d["step"] = vectorArray(stepOf);
        d["offsets"] = vectorArray(offsets);
        d["chosen"] = vectorArray(chosen);
        return d;
      },
      py::arg("instance"), py::arg("schedule"),
      "Behaviour-cloning data from an expert schedule: the dispatch decisions that rebuild "
      "it, with every step's candidates stacked (features, agents, tasks; step: the step of "
      "each row; offsets: each step's first row) and chosen: the expert's candidate within "
      "each step.");
}

// bench, evaluate and their records.
void bindExperiments(py::module_& m) {
  m.def(
      "read_expert",
      [](const std::string& dir) {
        std::vector<py::tuple> out;
        for (const ExpertPair& p : readExpertFolder(dir)) {
          auto inst = std::make_shared<Instance>(readInstance(p.instancePath));
          Schedule s = readSchedule(p.solutionPath, *inst).schedule;
          out.push_back(py::make_tuple(p.name, inst, s));
        }
        return out;
      },
      py::arg("folder"),
      "The (name, Instance, Schedule) pairs of an expert folder (`headstart expert --out`).");

  m.def(
      "bench",
      [](const std::vector<std::string>& instances, const std::vector<std::string>& methods,
         const std::string& out, int runs, const std::vector<std::string>& formulations,
         const std::string& solver, int jobs, const py::kwargs& options) {
        BenchOptions b;
        applyKeywords(benchOptionSet(), b, options, "bench");
        requireChoice("solver", solver, "bench");
        if (instances.empty()) throw InputError("instances: give at least one instance file");
        b.instancePaths = instances;
        for (const auto& name : methods) {
          const auto method = parseBenchMethod(name);
          if (!method) throw InputError("methods: unknown method \"" + name + "\"");
          b.methods.push_back(*method);
        }
        if (b.methods.empty()) throw InputError("methods: give at least one method");
        b.formulations.clear();
        for (const auto& f : formulations) {
          const auto form = formulationFromString(f);
          if (!form) throw InputError("formulations: unknown formulation \"" + f + "\"");
          b.formulations.push_back(*form);
        }
        b.outDir = out;
        b.runs = runs;
        b.solver = solver;
        b.jobs = jobs;
        int ran = 0;
        {
          ScopedInterrupt interrupt;
          py::gil_scoped_release release;
          ran = runBench(b);
        }
        const std::string report = writeBenchReport(out, instances, b.methods, b.models);
        py::dict d;
        d["runs_done"] = ran;
        d["report"] = report;
        const auto summary = std::filesystem::path(out) / "summary.json";
        d["summary"] = std::filesystem::exists(summary)
                           ? toPython(nlohmann::json::parse(readFile(summary.string())))
                           : py::none();
        return d;
      },
      py::arg("instances"), py::arg("methods"), py::arg("out"), py::kw_only(), py::arg("runs") = 1,
      py::arg("formulations") = std::vector<std::string>{"strong"}, py::arg("solver") = "cbc",
      py::arg("jobs") = 1,
      "Runs `headstart bench` on instance files (methods as in its --methods: baseline, oracle, "
      "edf, ..., cedf+lns, bcrl+lns); resumes what `out` holds. Every other keyword is a "
      "setting of the folder from bench_options() (time_limit, oracle_time_limit, "
      "head_start_time, hand_off, proof_preprocess, proof_bounds, ...), with the command line's "
      "defaults. Returns the runs done now, the report's path and the summary.");

  m.def(
      "evaluate",
      [](const std::vector<std::string>& instances, const std::vector<std::string>& methods,
         const std::string& best, int repeats, const std::map<std::string, std::string>& models,
         int policyRollouts, double policyTemperature, double heuristicTemperature,
         std::uint64_t seed) {
        if (instances.empty()) throw InputError("instances: give at least one instance file");
        if (repeats < 1 || repeats > 1000)
          throw InputError("repeats: must be in 1..1000, not " + std::to_string(repeats));
        EvaluationOptions eo;
        eo.instancePaths = instances;
        eo.methods = methods;
        eo.bestDir = best;
        eo.repeats = repeats;
        eo.models = models;
        eo.rollouts.count = policyRollouts;
        eo.rollouts.policyTemperature = policyTemperature;
        eo.rollouts.heuristicTemperature = heuristicTemperature;
        eo.seed = seed;
        eo.source = std::to_string(instances.size()) + " files";
        Evaluation ev;
        {
          ScopedInterrupt interrupt;
          py::gil_scoped_release release;
          ev = evaluatePolicies(eo);
        }
        py::dict d = toPython(ev.document);
        d["markdown"] = ev.markdown;
        d["interrupted"] = ev.interrupted;
        return d;
      },
      py::arg("instances"), py::arg("methods"), py::arg("best") = "", py::arg("repeats") = 3,
      py::arg("models") = std::map<std::string, std::string>{}, py::arg("policy_rollouts") = 1,
      py::arg("policy_temperature") = 0.5, py::arg("heuristic_temperature") = 0.25,
      py::arg("seed") = 1,
      "`headstart evaluate` on instance files: each constructive method's (registered "
      "policies' too) feasibility, quality score, makespan gap to the best known schedule "
      "(best: a folder of NAME.json schedules) and time; policy_rollouts: the learned methods' "
      "best of that many rollouts (sampled at policy_temperature from seed). Returns summary, "
      "instances, markdown.");
}

// validate, export_milp, render and render_png.
void bindFiles(py::module_& m) {
  m.def(
      "read_runs",
      [](const std::string& path) {
        std::vector<py::object> v;
        for (const auto& r : readRuns(path)) v.push_back(toPython(r));
        return v;
      },
      py::arg("path"), "The records of a bench's runs.jsonl (docs/formats.md), as dicts.");

  m.def(
      "validate",
      [](const InstancePtr& inst, const Schedule& s) {
        return toPython(validationToJson(requireTravel(inst), s));
      },
      py::arg("instance"), py::arg("schedule"),
      "The independent validator's report: feasible, violations per task, makespan, score.");

  m.def(
      "explain",
      [](const InstancePtr& inst, double timeLimit, const std::string& solver) {
        const Instance& instance = requireTravel(inst);
        ConflictOptions o;
        o.timeLimitSeconds = timeLimit;
        o.solver = solver;
        if (!(timeLimit > 0)) throw InputError("explain: time_limit must be positive");
        if (!solver.empty() && solver != "cbc" && solver != "glpk" && solver != "highs")
          throw InputError("explain: solver must be cbc, glpk or highs, not \"" + solver + "\"");
        ConflictResult c;
        {
          ScopedInterrupt interrupt;
          py::gil_scoped_release release;
          c = findConflict(instance, o);
        }
        py::dict d;
        d["outcome"] = toString(c.outcome);
        std::vector<std::string> ids;
        for (int k : c.tasks) ids.push_back(instance.task(k).id);
        d["tasks"] = ids;
        d["minimal"] = c.minimal;
        d["proofs"] = c.proofs;
        d["seconds"] = c.seconds;
        d["engine"] = c.engine;
        d["explanation"] = c.explanation;
        return d;
      },
      py::arg("instance"), py::kw_only(), py::arg("time_limit") = 60.0, py::arg("solver") = "",
      "Why an instance has no feasible schedule: {'outcome': 'conflict' | 'feasible' | "
      "'unknown', 'tasks': the ids of a smallest set that cannot all be done (dropping any one "
      "leaves a feasible rest, when 'minimal'), 'proofs', 'seconds', 'engine', "
      "'explanation'} (`headstart explain`).");

  m.def(
      "export_milp",
      [](const InstancePtr& inst, const std::string& path, const std::string& formulation,
         const std::string& objective) {
        const auto f = formulationFromString(formulation);
        const auto o = objectiveFromString(objective);
        if (!f)
          throw InputError("formulation: must be paper or strong, not \"" + formulation + "\"");
        if (!o)
          throw InputError("objective: must be makespan, total-completion or on-time, not \"" +
                           objective + "\"");
        requireMilpSize(requireTravel(inst));
        const SchedulingMilp milp(*inst, *f, *o);
        writeModelFile(milp.model(), path);
      },
      py::arg("instance"), py::arg("path"), py::arg("formulation") = "strong",
      py::arg("objective") = "makespan", "Writes the scheduling MILP as MPS (.mps) or LP (.lp).");

  // render(instance, path, schedule=None) and, as the README's five lines have it,
  // render(instance, schedule, path).
  m.def("render", renderTo, py::arg("instance"), py::arg("path"), py::arg("schedule") = py::none(),
        py::arg("width") = 1100, py::arg("paths") = true, py::arg("title") = "",
        py::arg("time_axis") = "auto",
        "Draws the site (and a schedule's routes and Gantt chart) to .svg, .png or .pdf. "
        "time_axis: s, min, h, clock (an import's clock times) or auto.");
  m.def(
      "render",
      [](const InstancePtr& inst, const Schedule& schedule, const std::string& path, int width,
         bool paths, const std::string& title, const std::string& timeAxis) {
        renderTo(inst, path, schedule, width, paths, title, timeAxis);
      },
      py::arg("instance"), py::arg("schedule"), py::arg("path"), py::arg("width") = 1100,
      py::arg("paths") = true, py::arg("title") = "", py::arg("time_axis") = "auto",
      "The same with the schedule before the path: render(instance, schedule, 'out.png').");

  m.def(
      "render_png",
      [](const InstancePtr& inst, const std::optional<Schedule>& schedule, int width) {
        // Through a temporary file: Cairo writes files, and the picture code writes
        // atomically.
        const auto dir = std::filesystem::temp_directory_path();
        const std::string path =
            (dir / ("headstart-py-" + std::to_string(::getpid()) + "-" +
                    std::to_string(reinterpret_cast<std::uintptr_t>(&schedule)) + ".png"))
                .string();
        renderTo(inst, path, schedule, width, true, "");
        std::ifstream in(path, std::ios::binary);
        std::stringstream buf;
        buf << in.rdbuf();
        std::filesystem::remove(path);
        return py::bytes(buf.str());
      },
      py::arg("instance"), py::arg("schedule") = py::none(), py::arg("width") = 800,
      "The picture as PNG bytes (for notebooks: IPython.display.Image(data=...)).");
}

}  // namespace

PYBIND11_MODULE(_headstart, m) {
  m.doc() =
      "headstart: schedules teams of heterogeneous robots and gives MILP solvers a head start";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::module_::import("atexit").attr("register")(py::cpp_function([] {
    for (const std::string& name : pythonPolicyNames()) unregisterPolicy(name);
    pythonPolicyNames().clear();
  }));
  bindInstance(m);
  bindSchedule(m);
  bindResult(m);
  bindMethods(m);
  bindPolicies(m);
  bindLearning(m);
  bindExperiments(m);
  bindFiles(m);
}

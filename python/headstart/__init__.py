"""headstart: schedules teams of heterogeneous robots on construction-like sites and gives
MILP solvers a head start (repair, large-neighbourhood search, learned policies).

The compiled core is ``headstart._headstart``; everything is re-exported here. See
docs/python.md for a tour.

    >>> import headstart as hs
    >>> inst = hs.generate(agents=5, tasks=10, seed=3)
    >>> result = hs.solve(inst, method="lns", warm_start="cedf", time_limit=2)
    >>> result.feasible
    True
"""

import os as _os
import sys as _sys


def _prepare():
    """Checks what the compiled module needs before it is loaded, naming what is missing, and
    points the module at the models and HiGHS's worker installed beside the package."""
    here = _os.path.dirname(_os.path.abspath(__file__))
    try:
        from ._build_info import PYTHON as built_for, PYTHON_VERSION as built_version
    except ImportError:  # a package assembled by hand
        built_for, built_version = None, None
    running = "%d.%d" % _sys.version_info[:2]
    if built_version and built_version != running:
        raise ImportError(
            "headstart was built for Python %s (%s), and this is Python %s (%s): run %s, or "
            "rebuild headstart with this interpreter (pip install --no-build-isolation . or "
            "cmake -DPython3_EXECUTABLE=%s)"
            % (built_version, built_for, running, _sys.executable, built_for, _sys.executable))
    try:
        import numpy  # noqa: F401
    except ImportError:
        has = ""
        if built_for and _os.path.realpath(built_for) != _os.path.realpath(_sys.executable):
            has = "; headstart was built with %s" % built_for
            if _os.path.isdir("/usr/lib/python3/dist-packages/numpy") and built_for == "/usr/bin/python3":
                has += ", which has it (Debian's python3-numpy)"
        raise ImportError(
            "headstart needs numpy, which this interpreter (%s) cannot import%s: run that "
            "interpreter, make a venv from it with --system-site-packages, or install numpy here"
            % (_sys.executable, has)) from None
    # Data shipped inside the package (pip install) or in PREFIX/share/headstart (cmake
    # --install); the environment's own settings win.
    found = {}
    for key, sub in (("HEADSTART_MODELS", "models"),
                     ("HEADSTART_HIGHS_WORKER", "engines/headstart-highs"),
                     ("HEADSTART_CPSAT_WORKER", "engines/headstart-cpsat"),
                     ("HEADSTART_ORTOOLS_LIB", "engines/ortools/ortools/.libs/libortools.so.9")):
        places = [_os.path.join(here, "data", sub)]
        parent = here
        for _ in range(5):
            parent = _os.path.dirname(parent)
            places.append(_os.path.join(parent, "share", "headstart", sub))
        for place in places:
            if _os.path.exists(place):
                found[key] = place
                break
    for key, place in found.items():
        if not _os.environ.get(key):
            _os.environ[key] = place


_prepare()
try:
    from . import _headstart as _compiled  # noqa: F401
except ImportError as error:
    text = str(error)
    if "libtorch" in text or "libc10" in text or "libCbc" in text or "libglpk" in text or "libompl" in text:
        raise ImportError(
            "headstart's compiled module cannot load a library it was built with (%s): install "
            "them with the project's scripts/install-deps.sh (Debian 12 packages)" % text) from None
    raise

from ._headstart import (  # noqa: F401
    DispatchStep,
    InputError,
    Instance,
    Result,
    Schedule,
    agent_feature_names,
    bench,
    bench_options,
    candidate_feature_names,
    dispatch,
    evaluate,
    expert_steps,
    explain,
    export_milp,
    generate,
    import_instance,
    instance_graph,
    methods,
    read_expert,
    read_runs,
    register_policy,
    render,
    render_png,
    set_torch_threads,
    solve,
    solve_options,
    task_feature_names,
    unregister_policy,
    versions,
)
from . import _headstart

__all__ = [
    "DispatchPolicy",
    "DispatchStep",
    "InputError",
    "Instance",
    "Result",
    "Schedule",
    "agent_feature_names",
    "bench",
    "bench_options",
    "candidate_feature_names",
    "dispatch",
    "evaluate",
    "expert_steps",
    "explain",
    "export_milp",
    "generate",
    "import_instance",
    "instance_graph",
    "methods",
    "method_names",
    "read_expert",
    "read_runs",
    "register_policy",
    "render",
    "render_png",
    "set_torch_threads",
    "solve",
    "solve_options",
    "task_feature_names",
    "unregister_policy",
    "validate",
    "versions",
    "Report",
]


def method_names(kind=None):
    """The registered methods' names, optionally only those of one kind
    (constructive, exact, search, pipeline)."""
    return [m["name"] for m in methods() if kind is None or m["kind"] == kind]


class DispatchPolicy:
    """A policy from a dispatch rule: ``choose(step) -> index`` picks one of the step's
    candidate (agent, task) pairs (their features in ``step.features``, the columns named by
    candidate_feature_names()), the timing engine times it, and so on until every task is
    placed. Use it wherever a policy goes: ``solve(..., warm_start=policy)``,
    ``register_policy(policy)`` (then by name in bench and evaluate).

        >>> import numpy as np
        >>> col = candidate_feature_names().index("earliest_finish")
        >>> greedy = DispatchPolicy(lambda step: int(np.argmin(step.features[:, col])),
        ...                         name="greedy-finish")
    """

    def __init__(self, choose, name="dispatch"):
        if not callable(choose):
            raise TypeError("choose must be callable(step) -> candidate index")
        self.choose = choose
        self.name = name

    def schedule(self, instance):
        return dispatch(instance, self.choose)

    def __repr__(self):
        return f"<headstart.DispatchPolicy {self.name}>"


class Report(dict):
    """The validator's report: the JSON of ``headstart validate --json`` as a dict whose keys
    are also attributes (``report.feasible``, ``report["violations"]``)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def validate(instance, schedule):
    """The independent validator's report on a schedule: feasible, feasible_tasks, tasks,
    makespan, score, violations (each with reasons and machine-readable details)."""
    return Report(_headstart.validate(instance, schedule))

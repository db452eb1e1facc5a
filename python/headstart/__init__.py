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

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
    InputError,
    Instance,
    Result,
    Schedule,
    bench,
    export_milp,
    generate,
    methods,
    read_runs,
    render,
    render_png,
    solve,
    validate,
)

__all__ = [
    "InputError",
    "Instance",
    "Result",
    "Schedule",
    "bench",
    "export_milp",
    "generate",
    "methods",
    "method_names",
    "read_runs",
    "render",
    "render_png",
    "solve",
    "validate",
]


def method_names(kind=None):
    """The registered methods' names, optionally only those of one kind
    (constructive, exact, search, pipeline)."""
    return [m["name"] for m in methods() if kind is None or m["kind"] == kind]

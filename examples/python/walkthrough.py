"""A walk-through of headstart from Python: generate a site, schedule it with a heuristic,
with the exact MILP cold and with a polished head start, plug in a policy of your own, and
draw the result. Run from the repository root after `make build`:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/walkthrough.py
"""

import numpy as np

import headstart as hs

# 1. A seeded 10 x 20 site (travel planned around its obstacles).
inst = hs.generate(agents=10, tasks=20, seed=21000)
print(inst, "lower bound on the makespan: %.2f s" % inst.makespan_lower_bound())

# 2. Constraint-aware EDF: fast, not always feasible.
cedf = hs.solve(inst, method="cedf")
print("cedf:", cedf.status, "feasible" if cedf.feasible else "infeasible", cedf.makespan)

# 3. The exact MILP from cold, and the pipeline: the cEDF start repaired, polished by 1 s of
# large-neighbourhood search, then handed to the proof.
cold = hs.solve(inst, method="milp", time_limit=60)
warm = hs.solve(inst, method="lns+milp", warm_start="cedf", time_limit=60)
for r in (cold, warm):
    print("%-9s %-8s makespan %.2f in %.2f s" % (r.method, r.status, r.makespan, r.seconds))
print("incumbents of the pipeline (seconds, makespan):",
      [(round(t, 2), round(m, 2)) for t, m, _ in warm.trajectory])


# 4. A policy of your own, in a few lines: each task (by deadline) to the able agent that is
# free first. Anything with schedule(instance) (or a plain function) is a warm start.
class FreeFirst:
    def schedule(self, instance):
        durations = np.nan_to_num(instance.durations, nan=np.inf)
        free = np.zeros(instance.num_agents)
        seqs = [[] for _ in range(instance.num_agents)]
        for k in np.argsort(instance.deadlines):
            agent = int(np.argmin(np.where(instance.able[:, k], free, np.inf)))
            seqs[agent].append(int(k))
            free[agent] += durations[agent, k]
        return hs.Schedule.from_sequences(instance, seqs)


mine = hs.solve(inst, method="lns", warm_start=FreeFirst(), time_limit=5)
print("my policy + repair + LNS:", mine.status, "%.2f" % mine.makespan,
      "(repair: %s)" % mine.head_start["repair"]["message"])

# 5. Pictures: a file, or PNG bytes for a notebook (IPython.display.Image(data=png)).
hs.render(inst, "walkthrough.png", schedule=warm.schedule)
png = hs.render_png(inst, warm.schedule, width=600)
print("wrote walkthrough.png;", len(png), "bytes of PNG in memory")

#!/usr/bin/env python3
"""Primal integrals of the runs of scripts/lns-ablation.sh, paired by (instance, seed).

    scripts/lns-integral.py [--horizon 60] [--reference DIR ...] OUT_DIR VARIANT...

For each run: the incumbents from its log (seconds on the method's clock, makespan), the gap
to the best makespan known for the instance (the best over every run in OUT_DIR and the
--reference folders), the primal integral over the horizon (gap 1 until the first schedule;
a run that ended without one, marked .failed by lns-ablation.sh, has gap 1 throughout),
and the gaps at 10 s and at the horizon. Then, for every pair of variants, the ratio of their
integrals run by run: median, quartiles, range, how often the first is lower, and the ratio of
the sums.
"""
import argparse
import glob
import os
import re
import statistics
import sys

# "[info]    0.45 s  lns: new incumbent 181.592" (older logs: no stage before "new")
INCUMBENT = re.compile(r"\]\s+([\d.]+) s  (?:[\w+-]+: )?new incumbent ([\d.]+)")


def incumbents(log):
    with open(log) as f:
        return [(float(m.group(1)), float(m.group(2))) for m in map(INCUMBENT.search, f) if m]


def gap(value, best):
    return min(1.0, abs(value - best) / max(abs(value), abs(best), 1e-9))


def integral(events, best, horizon):
    t0, g, total = 0.0, 1.0, 0.0
    for t, value in events:
        t = min(t, horizon)
        total += g * (t - t0)
        t0, g = t, gap(value, best)
    return total + g * (horizon - t0)


def gap_at(events, best, at):
    g = 1.0
    for t, value in events:
        if t <= at:
            g = gap(value, best)
    return g


def quantile(values, q):
    v = sorted(values)
    i = (len(v) - 1) * q
    lo = int(i)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (i - lo) * (v[hi] - v[lo])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out")
    p.add_argument("variants", nargs="+")
    p.add_argument("--horizon", type=float, default=60.0)
    p.add_argument("--reference", action="append", default=[],
                   help="more folders of runs on the same instances, for the best known")
    a = p.parse_args()
    runs = {}  # variant -> {"SEED-INSTANCE": events}
    for v in a.variants:
        # Finished runs only: a run still going has its log but not yet its schedule file (or
        # the .failed mark of a run that ended without one: gap 1 over the whole horizon).
        logs = [f for f in glob.glob(os.path.join(a.out, v, "*.log"))
                if os.path.exists(f[:-4] + ".json") or os.path.exists(f[:-4] + ".failed")]
        if not logs:
            sys.exit(f"lns-integral: {a.out}/{v}: no runs")
        runs[v] = {os.path.basename(f)[:-4]: incumbents(f) for f in logs}
    best = {}
    for folder in [a.out] + a.reference:
        for f in glob.glob(os.path.join(folder, "*", "*.log")):
            instance = os.path.basename(f)[:-4].split("-", 1)[1]
            for _, value in incumbents(f):
                best[instance] = min(best.get(instance, float("inf")), value)
    inst = lambda key: key.split("-", 1)[1]
    keys = sorted(set.intersection(*(set(r) for r in runs.values())))
    if not keys:
        sys.exit("lns-integral: the variants share no (seed, instance) run")
    print(f"{len(keys)} runs per variant (seed-instance pairs every variant has), "
          f"horizon {a.horizon:g} s")
    print("| variant | with a schedule | first schedule, median s (max) | mean gap at 10 s | "
          f"mean gap at {a.horizon:g} s | at the best known | mean integral |")
    print("|---|---|---|---|---|---|---|")
    value = {}
    for v in a.variants:
        ev = runs[v]
        value[v] = {k: integral(ev[k], best[inst(k)], a.horizon) for k in keys}
        first = [ev[k][0][0] if ev[k] else a.horizon for k in keys]
        g10 = [gap_at(ev[k], best[inst(k)], 10.0) for k in keys]
        gend = [gap_at(ev[k], best[inst(k)], a.horizon) for k in keys]
        found = sum(1 for k in keys if ev[k] and ev[k][0][0] <= a.horizon)
        print(f"| {v} | {found}/{len(keys)} | {statistics.median(first):.2f} ({max(first):.2f}) | "
              f"{100 * statistics.mean(g10):.2f}% | {100 * statistics.mean(gend):.3f}% | "
              f"{sum(g < 1e-9 for g in gend)}/{len(keys)} | "
              f"{statistics.mean(value[v].values()):.3f} |")
    print()
    print("| integral ratio | median [IQR] | range | lower on | sum / sum |")
    print("|---|---|---|---|---|")
    for x in a.variants:
        for y in a.variants:
            if x == y:
                continue
            r = [value[x][k] / max(1e-12, value[y][k]) for k in keys]
            print(f"| {x} / {y} | {statistics.median(r):.2f} [{quantile(r, .25):.2f}, "
                  f"{quantile(r, .75):.2f}] | {min(r):.2f}-{max(r):.2f} | "
                  f"{sum(v < 1 for v in r)} of {len(r)} | "
                  f"{sum(value[x].values()) / sum(value[y].values()):.2f} |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Warm starts on strong engines: per method, time to the engine's end (CP-SAT: its rounded
optimum, stop reason gap; HiGHS: its proof), paired per instance with the same engine's cold
run. Usage: scripts/engine-starts-table.py OUT/runs.jsonl (a bench folder of START+cpsat and START+highs
methods beside baseline+cpsat and baseline+highs; docs/results/warm-starts-strong-engines-10x20.md)"""
import json, statistics, sys

def q(v, p):
    v = sorted(v)
    if not v: return float('nan')
    k = (len(v) - 1) * p
    f = int(k); c = min(f + 1, len(v) - 1)
    return v[f] + (v[c] - v[f]) * (k - f)

runs = [json.loads(l) for l in open(sys.argv[1])]
def done(r):  # the engine settled: proof (highs) or its rounded optimum (cpsat)
    return r['status'] == 'optimal' or (r.get('result') or {}).get('stop_reason') == 'gap'
def t(r):
    return r['seconds'] if done(r) else r['time_limit']
by = {}
for r in runs: by.setdefault(r['method'], {})[r['instance']] = r
methods = list(by)
print('| method | settled | median s [IQR] | / cold same engine, median [IQR] | first incumbent s (median) | at best known |')
print('|---|---|---|---|---|---|')
for m in methods:
    eng = m.split('+')[-1]
    base = by.get('baseline+' + eng, {})
    rs = list(by[m].values())
    ts = [t(r) for r in rs]
    ratios = [t(r) / t(base[i]) for i, r in by[m].items() if i in base and t(base[i]) > 0]
    first = [r['seconds_to_first'] for r in rs if r.get('seconds_to_first') is not None]
    best = sum(1 for r in rs if r.get('objective') is not None and r['objective'] <= r['best_known'] * (1 + 1e-6) + 1e-6)
    print(f"| {m} | {sum(map(done, rs))}/{len(rs)} | {statistics.median(ts):.3f} [{q(ts,.25):.3f}, {q(ts,.75):.3f}] | "
          f"{statistics.median(ratios):.2f} [{q(ratios,.25):.2f}, {q(ratios,.75):.2f}] | "
          f"{statistics.median(first) if first else float('nan'):.3f} | {best}/{len(rs)} |")

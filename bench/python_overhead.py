#!/usr/bin/env python3
"""The Python bindings' overhead: the same method calls on the same 10 x 20 instance from
C++ (bench/methods_bench.cpp through Google Benchmark) and from Python (headstart.solve),
side by side, several rounds; prints the ratio Python / C++ per call as median and range,
with the commit and the CPU.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py \\
        --cpp build/bench/headstart_bench_methods --rounds 5
"""

import argparse
import json
import statistics
import subprocess
import time

import headstart as hs

# label: (method, start method, LNS iterations), as kCalls in bench/methods_bench.cpp
CALLS = {
    "cedf": ("cedf", None, 0),
    "bcrl": ("bcrl", None, 0),
    "repair_edf": ("repair", "edf", 0),
    "lns_cedf_30": ("lns", "cedf", 30),
    "milp": ("milp", None, 0),
}


def cpp_times(binary, seed, min_time):
    out = subprocess.run(
        [binary, "--seed", str(seed), "--benchmark_format=json",
         f"--benchmark_min_time={min_time}"],
        check=True, capture_output=True, text=True).stdout
    doc = json.loads(out)
    return {b["name"]: (b["real_time"] / 1000.0, b["iterations"]) for b in doc["benchmarks"]
            if "error_occurred" not in b}


def py_time(inst, label, iterations):
    method, start, lns = CALLS[label]
    t0 = time.perf_counter()
    for _ in range(iterations):
        r = hs.solve(inst, method=method, warm_start=start, time_limit=60, lns_iterations=lns)
        assert r.schedule is not None, (label, r.message)
    return (time.perf_counter() - t0) / iterations


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cpp", default="build/bench/headstart_bench_methods")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--min-time", type=float, default=1.0,
                    help="Google Benchmark's minimum time per call, seconds")
    args = ap.parse_args()
    hs.set_torch_threads(1)
    inst = hs.generate(agents=10, tasks=20, seed=args.seed)
    ratios = {}
    for r in range(args.rounds):
        cpp = cpp_times(args.cpp, args.seed, args.min_time)
        for label, (seconds, iterations) in cpp.items():
            ratios.setdefault(label, []).append(py_time(inst, label, iterations) / seconds)
            print(f"round {r + 1}: {label}: C++ {seconds * 1000:.4f} ms x {iterations}, "
                  f"Python / C++ {ratios[label][-1]:.3f}", flush=True)
    v = hs.versions()
    print(f"\ncommit {v['commit']}, {v['cpu']}, instance 10 x 20 seed {args.seed}, "
          f"{args.rounds} rounds")
    print("| call | Python / C++, median | min | max |\n|---|---|---|---|")
    for label, rs in ratios.items():
        print(f"| {label} | {statistics.median(rs):.3f} | {min(rs):.3f} | {max(rs):.3f} |")


if __name__ == "__main__":
    main()

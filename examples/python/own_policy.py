"""Train a dispatch policy of your own on headstart's expert data and plug it in.

Expert data: small instances solved to optimality by the MILP (what `headstart expert`
writes; read such a folder with hs.read_expert). Each expert schedule becomes the dispatch
decisions that rebuild it (hs.expert_steps): at every step, the candidate (agent, task)
pairs with the features the built-in networks see, and which candidate the expert took.
A linear scorer over those features is trained by softmax regression within each step
(numpy; the same data feeds a PyTorch model: see docs/python.md), wrapped as a
DispatchPolicy, registered by name, and compared with constraint-aware EDF on held-out
instances with hs.evaluate, then used as the start of the LNS pipeline.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/own_policy.py --out out/own
"""

import argparse
import os

import numpy as np

import headstart as hs


def expert_data(instances, time_limit):
    """(features, offsets, chosen) over every instance's optimal schedule."""
    feats, offsets, chosen = [], [], []
    rows = 0
    for inst in instances:
        best = hs.solve(inst, method="milp", time_limit=time_limit)
        if not best.feasible:
            continue
        d = hs.expert_steps(inst, best.schedule)
        feats.append(d["features"])
        offsets.append(d["offsets"] + rows)
        chosen.append(d["chosen"])
        rows += len(d["features"])
    return np.concatenate(feats), np.concatenate(offsets), np.concatenate(chosen)


def train_linear(features, offsets, chosen, epochs=300, rate=0.5, l2=1e-3):
    """Softmax regression within each step: maximise the expert candidate's probability."""
    mean, std = features.mean(0), features.std(0) + 1e-6
    x = (features - mean) / std
    ends = np.append(offsets[1:], len(x))
    w = np.zeros(x.shape[1])
    for _ in range(epochs):
        grad = l2 * w
        for b, e, c in zip(offsets, ends, chosen):
            s = x[b:e] @ w
            p = np.exp(s - s.max())
            p /= p.sum()
            grad += x[b:e].T @ p - x[b + c]
        w -= rate * grad / len(offsets)
    return w, mean, std


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/own-policy")
    ap.add_argument("--agents", type=int, default=5)
    ap.add_argument("--tasks", type=int, default=10)
    ap.add_argument("--train", type=int, default=12, help="training instances")
    ap.add_argument("--test", type=int, default=6, help="held-out instances")
    ap.add_argument("--epochs", type=int, default=300)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    train = [hs.generate(agents=args.agents, tasks=args.tasks, seed=50000 + s)
             for s in range(args.train)]
    features, offsets, chosen = expert_data(train, time_limit=60)
    print(f"{len(offsets)} expert decisions, {len(features)} candidates")
    w, mean, std = train_linear(features, offsets, chosen, epochs=args.epochs)
    names = hs.candidate_feature_names()
    top = np.argsort(-np.abs(w))[:4]
    print("largest weights:", ", ".join(f"{names[k]} {w[k]:+.2f}" for k in top))

    policy = hs.DispatchPolicy(
        lambda step: int(np.argmax(((step.features - mean) / std) @ w)), name="linear")
    hs.register_policy(policy, description="softmax regression on the expert's decisions")

    held_out = []
    for s in range(args.test):
        path = os.path.join(args.out, f"held-out-{s}.json")
        hs.generate(agents=args.agents, tasks=args.tasks, seed=60000 + s).save(path)
        held_out.append(path)
    ev = hs.evaluate(held_out, ["cedf", "linear"], repeats=1)
    print(ev["markdown"])
    inst = hs.Instance.load(held_out[0])
    r = hs.solve(inst, method="lns+milp", warm_start="linear", time_limit=30)
    print(f"linear+lns+milp on {inst.name}: {r.status}, makespan {r.makespan:.2f} s "
          f"in {r.seconds:.2f} s")
    return ev


if __name__ == "__main__":
    main()

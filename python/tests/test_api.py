"""The Python API against the C++ library it wraps: the validator has the last word on every
schedule, the CLI and the module agree on the same instance, and bad input raises ValueError
naming what is wrong."""

import json
import os
import signal
import subprocess
import threading

import numpy as np
import pytest

import headstart as hs

CLI = os.environ.get("HEADSTART_CLI", "headstart")


@pytest.fixture(scope="module")
def small():
    return hs.generate(agents=4, tasks=8, seed=11)


def test_generate_is_seeded_and_round_trips(tmp_path, small):
    again = hs.generate(agents=4, tasks=8, seed=11)
    assert again.fingerprint == small.fingerprint
    assert hs.generate(agents=4, tasks=8, seed=12).fingerprint != small.fingerprint
    path = tmp_path / "i.json"
    small.save(str(path))
    loaded = hs.Instance.load(str(path))
    assert loaded.fingerprint == small.fingerprint
    assert hs.Instance.from_dict(small.to_dict()).fingerprint == small.fingerprint
    assert (small.num_agents, small.num_tasks) == (4, 8)
    assert len(small.task_ids) == 8 and len(small.agent_ids) == 4
    # The generator's witness is the file's, not the instance's: kept by save and load, and
    # feasible; an instance made from data without it has none.
    witness = json.loads(path.read_text())["witness"]
    assert loaded.to_dict()["witness"] == witness == small.to_dict()["witness"]
    report = hs.validate(small, hs.Schedule(small, witness))
    assert report.feasible
    bare = small.to_dict()
    del bare["witness"]
    assert "witness" not in hs.Instance.from_dict(bare).to_dict()
    assert hs.Instance.from_dict(bare).fingerprint == small.fingerprint


def test_the_cli_generates_the_same_instance(tmp_path, small):
    out = tmp_path / "cli.json"
    subprocess.run([CLI, "generate", "--agents", "4", "--tasks", "8", "--seed", "11",
                    "--out", str(out)], check=True, capture_output=True)
    assert hs.Instance.load(str(out)).fingerprint == small.fingerprint


def test_arrays_match_the_instance_data(small):
    d = small.to_dict()
    dur = small.durations
    assert dur.shape == (4, 8)
    able = small.able
    for k, task in enumerate(d["tasks"]):
        for a, value in enumerate(task["durations"]):
            if value is None:
                assert not able[a, k] and np.isnan(dur[a, k])
            else:
                assert able[a, k] and dur[a, k] == pytest.approx(value)
        assert small.releases[k] == pytest.approx(task["release"])
        assert small.deadlines[k] == pytest.approx(task["deadline"])
    assert small.travel_from_start().shape == (4, 8)
    tb = small.travel_between(0)
    assert tb.shape == (8, 8) and np.all(np.diag(tb) == 0)
    with pytest.raises(ValueError, match="agent"):
        small.travel_between(9)


def test_every_registered_method_gives_what_the_validator_says(small):
    names = hs.method_names()
    assert {"edf", "cedf", "milp", "repair", "lns", "lns+milp"} <= set(names)
    for m in hs.methods():
        r = hs.solve(small, method=m["name"], time_limit=5, lns_iterations=5)
        assert r.method == m["name"]
        assert r.status in {"optimal", "feasible", "no-solution"}, (m["name"], r.status)
        if r.schedule is None:
            continue
        report = hs.validate(small, r.schedule)
        assert report["feasible"] == r.feasible, m["name"]
        if r.feasible:
            assert r.makespan == pytest.approx(r.schedule.makespan)
        for t, (s, f) in enumerate(zip(r.schedule.starts, r.schedule.finishes)):
            assert f >= s


def test_milp_proves_and_the_search_meets_it(small):
    exact = hs.solve(small, method="milp", time_limit=60)
    assert exact.status == "optimal" and exact.feasible
    assert exact.bound == pytest.approx(exact.makespan, rel=1e-6)
    assert small.makespan_lower_bound() <= exact.makespan + 1e-6
    pipeline = hs.solve(small, method="lns+milp", warm_start="cedf", time_limit=60)
    assert pipeline.status == "optimal"
    assert pipeline.makespan == pytest.approx(exact.makespan, rel=1e-6)
    times = [t for t, _, _ in pipeline.trajectory]
    assert times == sorted(times)
    # The proof on the bounded model, branching on the start's assignment, proves the same.
    tight = hs.solve(small, method="repair+milp", warm_start="cedf", time_limit=60,
                     proof_bounds="on", proof_branching="start")
    assert tight.status == "optimal"
    assert tight.makespan == pytest.approx(exact.makespan, rel=1e-6)
    with pytest.raises(ValueError, match="proof_branching must be one of off, start, bc, bcrl"):
        hs.solve(small, method="lns+milp", warm_start="cedf", proof_branching="sideways")
    with pytest.raises(ValueError, match=r"trust_region_share must be in \[0, 1\], not 1.5"):
        hs.solve(small, method="lns+milp", warm_start="cedf", trust_region_share=1.5)
    with pytest.raises(ValueError, match="prediction_samples must be an integer in"):
        hs.solve(small, method="lns", warm_start="cedf", prediction_samples=0)
    with pytest.raises(ValueError, match="prediction"):
        hs.solve(small, method="lns", warm_start="cedf", prediction="sampled")
    # The best of several rollouts of a learned policy, recorded; the same seed, the same one.
    best = hs.solve(small, method="bcrl", policy_rollouts=6, seed=3)
    assert best.rollouts["rollouts"] == 6 and 0 <= best.rollouts["chosen"] < 6
    assert best.rollouts["feasible"] >= (1 if best.feasible else 0)
    assert hs.solve(small, method="bcrl", policy_rollouts=6, seed=3).schedule == best.schedule
    assert hs.solve(small, method="bcrl").rollouts is None
    with pytest.raises(ValueError, match="policy_rollouts must be an integer in"):
        hs.solve(small, method="bcrl", policy_rollouts=0)
    with pytest.raises(ValueError, match=r"policy_temperature must be in \[0.01, 100\], not -1"):
        hs.solve(small, method="bcrl", policy_rollouts=4, policy_temperature=-1.0)


def test_schedules_convert_to_and_from_plain_data(tmp_path, small):
    r = hs.solve(small, method="cedf")
    s = r.schedule
    records = s.to_dict(small)
    assert len(records) == small.num_tasks
    back = hs.Schedule(small, records)
    assert back == s
    assert hs.Schedule(small, {"tasks": records}) == s
    path = tmp_path / "s.json"
    s.save(str(path), small, method="cedf")
    assert hs.Schedule.load(str(path), small) == s
    doc = json.loads(path.read_text())
    assert doc["method"] == "cedf"
    seqs = s.sequences(small)
    timed = hs.Schedule.from_sequences(small, seqs)
    assert hs.validate(small, timed)["feasible"] == hs.validate(small, s)["feasible"]
    arrays = hs.Schedule.from_arrays(small, list(s.agents), list(s.starts))
    assert np.allclose(arrays.finishes, s.finishes)


def test_a_python_policy_is_a_warm_start_everywhere(small):
    calls = []

    class FirstAble:
        """Every task to its first able agent, in deadline order: a policy in a few lines."""

        def schedule(self, instance):
            calls.append(instance.name)
            able = instance.able
            order = np.argsort(instance.deadlines)
            seqs = [[] for _ in range(instance.num_agents)]
            for k in order:
                seqs[int(np.argmax(able[:, k]))].append(int(k))
            return hs.Schedule.from_sequences(instance, seqs)

    for method in ("repair", "lns", "lns+milp"):
        r = hs.solve(small, method=method, warm_start=FirstAble(), time_limit=30,
                     lns_iterations=5)
        assert r.feasible, (method, r.message)
        assert r.start_source.startswith("python:")
        assert r.raw_start is not None
        assert r.policy_seconds >= 0
    assert len(calls) == 3
    # A plain callable returning task records works too.
    cedf = hs.solve(small, method="cedf").schedule
    r = hs.solve(small, method="repair", warm_start=lambda inst: cedf.to_dict(inst))
    assert r.feasible


class FirstAble:
    """Every task to its first able agent, in deadline order."""

    name = "first-able"

    def __init__(self):
        self.calls = 0

    def schedule(self, instance):
        self.calls += 1
        able = instance.able
        seqs = [[] for _ in range(instance.num_agents)]
        for k in np.argsort(instance.deadlines, kind="stable"):
            seqs[int(np.argmax(able[:, k]))].append(int(k))
        return hs.Schedule.from_sequences(instance, seqs)


def test_dispatch_rules_features_and_expert_steps(small):
    names = hs.candidate_feature_names()
    assert len(names) == len(set(names)) == 19
    g = hs.instance_graph(small)
    assert g["agents"].shape == (small.num_agents, len(hs.agent_feature_names()))
    assert g["tasks"].shape == (small.num_tasks, len(hs.task_feature_names()))
    assert len(g["agent_to_task"]["src"]) == int(small.able.sum())
    assert len(g["order_forward"]["src"]) == len(small.order)

    steps = []

    def first(step):
        assert step.features.shape == (len(step), len(names))
        assert step.features.dtype == np.float32
        assert step.num_scheduled == len(steps)
        # Every candidate is an able agent and a ready, unscheduled task.
        assert all(small.able[a, t] for a, t in zip(step.agents, step.tasks))
        assert all(step.schedule.agents[t] == -1 for t in step.tasks)
        steps.append(len(step))
        return 0

    s = hs.dispatch(small, first)
    assert len(steps) == small.num_tasks
    assert (s.agents >= 0).all()

    col = names.index("earliest_finish")
    greedy = hs.DispatchPolicy(lambda step: int(np.argmin(step.features[:, col])), "greedy")
    r = hs.solve(small, method="repair", warm_start=greedy)
    assert r.feasible and r.start_source == "python:DispatchPolicy"
    with pytest.raises(ValueError, match="is not one of the"):
        hs.dispatch(small, lambda step: len(step))

    # Expert steps: choosing the expert's candidate at every step rebuilds its assignment.
    best = hs.solve(small, method="milp", time_limit=60).schedule
    data = hs.expert_steps(small, best)
    n = small.num_tasks
    assert len(data["chosen"]) == len(data["offsets"]) == n
    assert data["features"].shape == (len(data["agents"]), len(names))
    assert (np.diff(data["step"]) >= 0).all()
    at = iter(range(n))
    rebuilt = hs.dispatch(small, lambda step: int(data["chosen"][next(at)]))
    assert (rebuilt.agents == best.agents).all()
    assert (rebuilt.starts <= best.starts + 1e-6).all()
    for k in range(n):
        row = data["offsets"][k] + data["chosen"][k]
        assert data["step"][row] == k


def test_a_registered_policy_is_a_method_of_its_own(tmp_path, small):
    mine = FirstAble()
    assert hs.register_policy(mine, description="first able agent") == "first-able"
    try:
        assert "first-able" in hs.method_names("constructive")
        r = hs.solve(small, method="first-able")
        assert r.schedule is not None and mine.calls == 1
        assert hs.validate(small, r.schedule)["feasible"] == r.feasible
        lns = hs.solve(small, method="lns", warm_start="first-able", time_limit=10,
                       lns_iterations=5)
        assert lns.feasible and lns.start_source == "first-able"
        paths = []
        for seed in (41, 42):
            p = tmp_path / f"site-{seed}.json"
            hs.generate(agents=3, tasks=6, seed=seed).save(str(p))
            paths.append(str(p))
        done = hs.bench(paths, ["first-able", "first-able+lns"], str(tmp_path / "b"),
                        time_limit=20, oracle_time_limit=20)
        assert done["runs_done"] == 4
        runs = hs.read_runs(str(tmp_path / "b" / "runs.jsonl"))
        assert {r["method"] for r in runs} == {"first-able", "first-able+lns"}
        ev = hs.evaluate(paths, ["cedf", "first-able"], repeats=1)
        assert [m["method"] for m in ev["summary"]] == ["cedf", "first-able"]
        assert len(ev["instances"]) == 2 and "first-able" in ev["markdown"]
    finally:
        assert hs.unregister_policy("first-able")
    assert "first-able" not in hs.method_names()
    with pytest.raises(ValueError, match="not registered"):
        hs.solve(small, method="first-able")

    # A broken policy: its error names it; a schedule with an unable agent is refused.
    def broken(instance):
        raise RuntimeError("my policy broke")

    hs.register_policy(broken, name="broken")
    try:
        with pytest.raises(RuntimeError, match="policy broken raised.*my policy broke"):
            hs.solve(small, method="broken")
        unable = [(a, k) for a in range(small.num_agents) for k in range(small.num_tasks)
                  if not small.able[a, k]]
        assert unable, "the fixture gives every agent every skill"
        a, k = unable[0]

        def wrong(instance):
            s = FirstAble().schedule(instance).to_dict(instance)
            s[k]["agent"] = instance.agent_ids[a]
            return s

        hs.register_policy(wrong, name="broken")
        with pytest.raises(ValueError, match="broken"):
            hs.solve(small, method="broken")
    finally:
        hs.unregister_policy("broken")
    with pytest.raises(ValueError, match="built-in"):
        hs.register_policy(FirstAble(), name="cedf")
    with pytest.raises(ValueError, match="name"):
        hs.register_policy(lambda i: None)


def test_bad_input_raises_value_error_naming_it(tmp_path, small):
    with pytest.raises(ValueError, match="no-such-method"):
        hs.solve(small, method="no-such-method")
    with pytest.raises(ValueError, match="warm_start"):
        hs.solve(small, method="lns", warm_start="not-a-method-or-file")
    with pytest.raises(ValueError):
        hs.solve(small, method="cedf", warm_start="edf")  # a constructive method takes none
    with pytest.raises(ValueError, match="formulation"):
        hs.solve(small, method="milp", formulation="weak")
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "headstart-instance", "version": 1, "agents": 3}')
    with pytest.raises(ValueError, match="bad.json"):
        hs.Instance.load(str(bad))
    with pytest.raises(ValueError):
        hs.Schedule(small, [{"task": "nope", "agent": "a0", "start": 0, "finish": 1}])
    with pytest.raises(ValueError, match="one entry per task"):
        hs.Schedule.from_arrays(small, [0], [0.0])
    with pytest.raises(ValueError):
        hs.generate(agents=0)
    assert issubclass(hs.InputError, ValueError)


def test_pictures_and_the_milp_export(tmp_path, small):
    s = hs.solve(small, method="cedf").schedule
    png = hs.render_png(small, s, width=400)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    svg = tmp_path / "site.svg"
    hs.render(small, str(svg), schedule=s)
    assert svg.read_text().lstrip().startswith("<?xml")
    # Times in minutes draw another axis; a misspelt axis is refused with a suggestion.
    minutes = tmp_path / "minutes.svg"
    hs.render(small, s, str(minutes), time_axis="min")
    assert minutes.read_text() != svg.read_text()
    with pytest.raises(hs.InputError, match="did you mean clock"):
        hs.render(small, str(svg), schedule=s, time_axis="clok")
    lp = tmp_path / "m.lp"
    hs.export_milp(small, str(lp))
    assert "Cmax" in lp.read_text()


def test_ctrl_c_stops_a_solve_cleanly(small):
    big = hs.generate(agents=8, tasks=30, seed=5)
    timer = threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        r = hs.solve(big, method="lns", warm_start="cedf", time_limit=60)
    finally:
        timer.cancel()
    assert r.stop_reason == "interrupted"
    assert r.seconds < 30
    assert r.feasible
    # Python's own handler is back: the next SIGINT is a KeyboardInterrupt again.
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):
            sum(range(1000))


def test_the_incumbent_callback_sees_improvements_and_can_stop(small):
    seen = []
    r = hs.solve(small, method="lns+milp", warm_start="edf", time_limit=60,
                 on_incumbent=lambda t, v: seen.append((t, v)))
    assert r.feasible and seen
    assert all(b[1] < a[1] for a, b in zip(seen, seen[1:]))
    assert seen[-1][1] == pytest.approx(r.makespan, rel=1e-6)

    hard = hs.generate(agents=10, tasks=20, seed=21005)
    firsts = []

    def stop_at_first(t, v):
        firsts.append(v)
        return False

    r = hs.solve(hard, method="milp", time_limit=120, on_incumbent=stop_at_first)
    assert r.stop_reason == "callback" and len(firsts) == 1
    assert r.feasible

    def broken(t, v):
        raise RuntimeError("my callback broke")

    with pytest.raises(RuntimeError, match="my callback broke"):
        hs.solve(small, method="lns", warm_start="cedf", time_limit=10, on_incumbent=broken)


def test_progress_reports_while_the_milp_runs():
    hard = hs.generate(agents=10, tasks=20, seed=21005)
    seen = []
    r = hs.solve(hard, method="milp", time_limit=2, on_progress=seen.append,
                 progress_every=0.3)
    assert len(seen) >= 2
    assert all(p["stage"] == "milp" and "nodes" in p for p in seen)
    assert all(b["seconds"] >= a["seconds"] for a, b in zip(seen, seen[1:]))
    if r.feasible:
        assert all(p["bound"] <= r.makespan + 1e-6 for p in seen)
    with pytest.raises(ValueError, match="progress_every"):
        hs.solve(hard, method="milp", time_limit=1, on_progress=print, progress_every=0)


def test_bench_from_python_writes_the_records_the_cli_reads(tmp_path):
    paths = []
    for seed in (31, 32):
        p = tmp_path / f"site-{seed}.json"
        hs.generate(agents=3, tasks=6, seed=seed).save(str(p))
        paths.append(str(p))
    out = tmp_path / "b"
    done = hs.bench(paths, ["baseline", "cedf+lns"], str(out), runs=1, time_limit=20,
                    oracle_time_limit=20)
    assert done["runs_done"] == 4
    runs = hs.read_runs(str(out / "runs.jsonl"))
    assert len(runs) == 4
    assert {r["method"] for r in runs} == {"baseline", "cedf+lns"}
    assert done["summary"] is not None
    # Resumed: nothing left to run.
    assert hs.bench(paths, ["baseline", "cedf+lns"], str(out), runs=1, time_limit=20,
                    oracle_time_limit=20)["runs_done"] == 0
    with pytest.raises(ValueError, match="unknown method"):
        hs.bench(paths, ["nope"], str(tmp_path / "c"))


def test_the_own_policy_example_trains_and_plugs_in(tmp_path):
    example = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python",
                           "own_policy.py")
    import sys
    out = subprocess.run(
        [sys.executable, example, "--out", str(tmp_path), "--agents", "3", "--tasks", "6",
         "--train", "4", "--test", "2", "--epochs", "50"],
        check=True, capture_output=True, text=True, timeout=300).stdout
    assert "expert decisions" in out and "| linear |" in out and "| cedf |" in out


def test_stopping_rules_beside_the_time_limit(small):
    first = hs.solve(small, method="lns", warm_start="cedf", first_feasible=True, time_limit=30)
    assert first.feasible and first.stop_reason in {"first-feasible", "bound"}
    assert len(first.trajectory) == 1
    gap = hs.solve(small, method="milp", gap=0.5, time_limit=30)
    assert gap.stop_reason in {"gap", "optimal"}
    if gap.stop_reason == "gap":
        assert (gap.makespan - gap.bound) / gap.makespan <= 0.5 + 1e-9
    with pytest.raises(ValueError, match="gap"):
        hs.solve(small, method="milp", gap=2.0)


def test_import_from_tables_and_from_a_dict():
    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "import")
    inst = hs.import_instance(os.path.join(examples, "matrix"))
    assert inst.num_agents == 3 and inst.num_tasks == 5
    r = hs.solve(inst, method="milp", time_limit=30)
    assert r.status == "optimal" and hs.validate(inst, r.schedule)["feasible"]
    doc = {"agents": [{"id": "a", "start": "home"}],
           "tasks": [{"id": "t", "location": "job", "deadline": 100, "duration": 5}],
           "travel": {"locations": ["home", "job"], "seconds": [[0, 7], [7, 0]]}}
    one = hs.import_instance(doc, name="one")
    assert one.travel_from_start()[0, 0] == 7
    assert hs.solve(one, method="milp").makespan == pytest.approx(12)
    with pytest.raises(ValueError, match="tasks\\[0\\]: missing required field \"deadline\""):
        del doc["tasks"][0]["deadline"]
        hs.import_instance(doc)


def test_the_issues_five_lines_work_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    import headstart as hs
    inst = hs.generate(agents=10, tasks=20, seed=3)
    res = hs.solve(inst, method="milp", warm_start="bcrl", time_limit=60)
    print(hs.validate(inst, res.schedule).feasible, res.status, res.schedule.makespan)
    hs.render(inst, res.schedule, "schedule.png")
    assert (tmp_path / "schedule.png").stat().st_size > 1000


def test_none_and_wrong_types_raise_instead_of_crashing(tmp_path, small):
    # None where an instance or a schedule belongs once crashed the interpreter (exit 139).
    cedf = hs.solve(small, method="cedf").schedule
    for call in (lambda: hs.solve(None),
                 lambda: hs.Schedule.from_arrays(None, [0], [0.0]),
                 lambda: hs.export_milp(None, str(tmp_path / "m.mps")),
                 lambda: hs.render(None, str(tmp_path / "x.png")),
                 lambda: hs.validate(small, None),
                 lambda: hs.validate(None, cedf),
                 lambda: hs.solve("not an instance")):
        with pytest.raises(TypeError):
            call()


def test_solve_refuses_what_the_cli_refuses(small):
    for bad in (dict(head_start_time=float("nan")), dict(solver_log=7), dict(solver_seed=-1),
                dict(repair_time=0.0), dict(time_limit=0.0), dict(time_limit=float("inf")),
                dict(lns_iterations=-1), dict(solver="gurobi")):
        with pytest.raises(ValueError):
            hs.solve(small, method="lns", time_limit=bad.pop("time_limit", 2.0), **bad)


def test_the_default_is_auto_and_records_its_plan(small):
    r = hs.solve(small, time_limit=5)
    assert r.method == "auto"
    assert r.feasible
    # The full MILP from CP-SAT's start where CP-SAT is installed, else lns+milp from cEDF.
    if "CP-SAT not installed" in hs.versions()["solvers"]:
        assert r.plan["method"] == "lns+milp" and r.plan["start"] == "cedf"
    else:
        # (cold, with no start, where the pruned MILP is a few hundred columns at most)
        assert r.plan["method"] == "milp" and r.plan["start"] in ("cpsat", "")
    assert r.best_stage
    assert hs.solve(small, method="cedf").plan is None


def test_auto_names_the_engine_of_its_proof(small):
    # HiGHS where installed and the solver is left at its default (measured the faster proof
    # at 10 x 20), else CBC; a named one is kept.
    r = hs.solve(small, time_limit=10)
    highs = "HiGHS not installed" not in hs.versions()["solvers"]
    assert r.plan["solver"] == ("highs" if highs else "cbc")
    glpk = hs.solve(small, time_limit=10, solver="glpk")
    assert glpk.plan["solver"] == "glpk"
    assert glpk.makespan == pytest.approx(r.makespan, rel=1e-6)
    if highs:
        named = hs.solve(small, time_limit=10, solver="highs")
        assert named.plan["solver"] == "highs"
        assert named.makespan == pytest.approx(r.makespan, rel=1e-6)
        # Escalation from CBC to HiGHS keeps the optimum; its record says what happened.
        esc = hs.solve(small, "milp", time_limit=20, escalate_to="highs", escalate_after=0.1)
        assert esc.status == "optimal" and esc.makespan == pytest.approx(r.makespan, rel=1e-6)
        assert esc.escalation is None or (esc.escalation["from"], esc.escalation["to"]) == (
            "cbc", "highs")
    with pytest.raises(hs.InputError, match="own engine"):
        hs.solve(small, "milp", time_limit=5, escalate_to="cbc")


def test_cpsat_solves_its_own_model_from_python(small):
    # CP-SAT's model, whole, from --method milp; the same optimum as CBC's within its rounding
    # (1e-4 s per rounded number); refused with the reason by a method of MILP sub-problems.
    if "CP-SAT not installed" in hs.versions()["solvers"]:
        pytest.skip(hs.versions()["solvers"])
    cbc = hs.solve(small, "milp", time_limit=20)
    cp = hs.solve(small, "milp", time_limit=20, solver="cpsat")
    assert cp.feasible
    assert cp.makespan == pytest.approx(cbc.makespan, abs=1e-2)
    assert cp.makespan >= cbc.makespan - 1e-6
    with pytest.raises(hs.InputError, match="--method milp"):
        hs.solve(small, "lns", time_limit=5, solver="cpsat")


def _stub_keywords(function):
    """The keyword-only parameters of a function in _headstart.pyi, with their defaults."""
    import ast
    import pathlib
    stub = pathlib.Path(hs.__file__).with_name("_headstart.pyi")
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, ast.FunctionDef) and node.name == function:
            return {a.arg: ast.literal_eval(d)
                    for a, d in zip(node.args.kwonlyargs, node.args.kw_defaults)}
    raise AssertionError(f"{function} is not in the stub")


def test_the_stub_matches_the_option_registry():
    # solve's and bench's keywords in _headstart.pyi are the registry's, with its defaults
    # (the callbacks and bench's own arguments beside them).
    solve = _stub_keywords("solve")
    assert solve.pop("on_incumbent") is None and solve.pop("on_progress") is None
    assert solve == {o["name"]: o["default"] for o in hs.solve_options()}
    bench = _stub_keywords("bench")
    for own in ("runs", "formulations", "solver", "jobs"):
        bench.pop(own)
    assert bench == {o["name"]: o["default"] for o in hs.bench_options()}


def test_a_misspelt_keyword_names_the_nearest(small):
    with pytest.raises(TypeError, match=r"'tim_limit' \(did you mean time_limit\?\)"):
        hs.solve(small, method="cedf", tim_limit=2)
    with pytest.raises(TypeError, match=r"did you mean hand_off"):
        hs.solve(small, method="lns+milp", handoff="cutoff")
    with pytest.raises(ValueError, match=r"hand_off .* not \"cutof\" \(did you mean cutoff\?\)"):
        hs.solve(small, method="lns+milp", hand_off="cutof")
    with pytest.raises(ValueError, match=r"time_limit must be a number, not str"):
        hs.solve(small, method="lns", time_limit="10")
    with pytest.raises(TypeError, match=r"did you mean proof_bounds"):
        hs.bench([], ["baseline"], "out", proof_bound="on")
    # Only the instance, the method and the start go by position.
    with pytest.raises(TypeError):
        hs.solve(small, "lns", None, 5.0)


def test_solve_options_describe_every_keyword_as_the_cli_does():
    opts = {o["name"]: o for o in hs.solve_options()}
    assert opts["hand_off"]["choices"] == ["start", "cutoff", "both", "local"]
    assert opts["hand_off"]["flag"] == "--hand-off"
    assert opts["seed"]["flag"] == "--lns-seed"
    assert opts["time_limit"]["default"] == 60.0 and opts["time_limit"]["min"] == 0.01
    assert {o["group"] for o in opts.values()} >= {"budget", "proof", "lns", "trust region"}
    # Every default is accepted back as a value (the registry round-trips).
    small = hs.generate(agents=2, tasks=3, seed=1)
    r = hs.solve(small, method="cedf", **{n: o["default"] for n, o in opts.items()
                                           if n not in ("model",)})
    assert r.schedule == hs.solve(small, method="cedf").schedule


def test_a_result_gives_its_itinerary_as_rows_and_csv(tmp_path, small):
    r = hs.solve(small, "cedf")
    rows = r.to_rows()
    assert len(rows) == small.num_tasks
    assert {row["task"] for row in rows} == {small.task_ids[k] for k in range(small.num_tasks)}
    for row in rows:
        assert row["wait"] >= 0
        assert row["finish"] >= row["start"] >= row["arrival"] - 1e-9
        assert row["late"] == max(0.0, row["finish"] - row["deadline"])
    path = tmp_path / "it.csv"
    r.write_csv(str(path))
    lines = path.read_text().splitlines()
    assert lines[0].startswith("agent,order,task,travel,arrival,wait,start,finish")
    assert len(lines) == len(rows) + 1
    for line, row in zip(lines[1:], rows):
        fields = line.split(",")
        assert fields[0] == row["agent"] and fields[2] == row["task"]
        assert float(fields[6]) == row["start"] and float(fields[7]) == row["finish"]


def test_best_effort_reads_tasks_that_can_never_be_on_time(tmp_path):
    inst = hs.generate(agents=4, tasks=9, seed=3)
    doc = inst.to_dict()
    doc.pop("witness", None)
    for k in (2, 5):
        doc["tasks"][k]["deadline"] = doc["tasks"][k]["release"] + 1.0
    path = tmp_path / "short.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(hs.InputError, match="can never be on time"):
        hs.Instance.load(str(path))
    short = hs.Instance.load(str(path), best_effort=True)
    assert short.never_on_time == [doc["tasks"][2]["id"], doc["tasks"][5]["id"]]
    # Only the on-time objective schedules it; its schedule has those two late.
    with pytest.raises(hs.InputError, match="only the on-time objective"):
        hs.solve(short, method="milp", time_limit=10)
    r = hs.solve(short, method="milp", objective="on-time", time_limit=30)
    report = hs.validate(short, r.schedule)
    late = [v["task"] for v in report["violations"]]
    assert set(short.never_on_time) <= set(late)


def test_the_result_contract_is_the_same_in_python_the_file_and_the_cli(tmp_path, small):
    """Issue 44: objective, bound and its kind, gap, status, stop reason, feasible and the late
    tasks, with the same names and words in Result, the schedule file and the CLI's last line."""
    inst = tmp_path / "small.json"
    subprocess.run([CLI, "generate", "--agents", "4", "--tasks", "8", "--seed", "11",
                    "--out", str(inst)], check=True, capture_output=True)
    keys = {"objective", "bound", "bound_kind", "gap", "status", "stop_reason", "feasible",
            "late_tasks"}
    for method in ("edf", "cedf", "milp"):  # deterministic: the same run in both
        r = hs.solve(small, method, time_limit=30)
        c = r.contract()
        assert keys <= set(c), method
        assert (c["objective"], c["bound"], c["gap"]) == (r.objective, r.bound, r.gap)
        assert (c["status"], c["stop_reason"], c["feasible"]) == (r.status, r.stop_reason,
                                                                  r.feasible)
        assert c["late_tasks"] == r.late_tasks and c["bound_kind"] == r.bound_kind
        out = tmp_path / f"{method}.json"
        run = subprocess.run([CLI, "solve", str(inst), "--method", method, "--time-limit", "30",
                              "--quiet", "--out", str(out)], capture_output=True, text=True)
        assert run.returncode == 0, run.stdout + run.stderr
        doc = json.loads(out.read_text())
        for k in keys - {"objective", "bound", "gap"}:
            assert doc[k] == c[k], (method, k, doc[k], c[k])
        for k in ("objective", "bound", "gap"):
            assert (doc[k] is None) == (c[k] is None), (method, k)
            if c[k] is not None:
                assert doc[k] == pytest.approx(c[k], rel=1e-9, abs=1e-9), (method, k)
        last = run.stdout.strip().splitlines()[-1]
        assert last.startswith(f"result: {r.status}"), last
        if r.feasible:
            assert r.objective == pytest.approx(r.makespan)
            assert r.bound <= r.objective + 1e-6
            assert r.gap == pytest.approx((r.objective - r.bound) / r.objective)
            assert r.late_tasks == []
        else:
            assert r.late_tasks, method
    # Every method: the fields agree with each other and with the validator.
    for m in hs.method_names():
        r = hs.solve(small, m, time_limit=5, lns_iterations=5)
        assert r.contract()["status"] == r.status
        if r.schedule is not None and r.least_late is None:
            report = hs.validate(small, r.schedule)
            assert r.feasible == report["feasible"], m
            assert sorted(r.late_tasks) == sorted(v["task"] for v in report["violations"]), m


def test_explain_names_the_tasks_in_conflict():
    """Three tasks only one agent can do, ten seconds each, all due by 25 s: the conflict."""
    doc = {"name": "clash",
           "agents": [{"id": "A", "type": "lift", "start": "home"},
                      {"id": "B", "type": "haul", "start": "home"}],
           "tasks": [{"id": f"t{k}", "location": "yard", "release": 0,
                      "deadline": 25 if k <= 3 else 200,
                      "durations": {"lift": 10, "haul": None if k <= 3 else 10}}
                     for k in range(1, 7)],
           "travel": {"locations": ["home", "yard"], "seconds": [[0, 1], [1, 0]]}}
    inst = hs.import_instance(doc)
    c = hs.explain(inst, time_limit=30)
    assert c["outcome"] == "conflict" and c["minimal"], c
    assert c["tasks"] == ["t1", "t2", "t3"]
    assert hs.explain(hs.generate(agents=4, tasks=8, seed=11))["outcome"] == "feasible"
    with pytest.raises(hs.InputError, match="time_limit"):
        hs.explain(inst, time_limit=0)

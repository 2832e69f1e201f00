"""`tune` (mgsta_cosim.tune.driver) with a campaign runner of the test's
own, which records every campaign it is given: the held-out seed never
reaches the search and its campaign runs once per design, after it; the
same seed gives the same files; --resume (after Ctrl-C, or with more
trials) gives the trials.csv of a tune never stopped."""
import csv
import json
import math

import pytest

from mgsta_cosim.campaign import METRICS
from mgsta_cosim.cosim import CoSimulationError
from mgsta_cosim.tune import tune
from mgsta_cosim.tune.spec import parse_tune_spec

SPEC = {
    "trials": 12, "seed": 3, "popsize": 2,
    "objective": {"minimize": "reaching_time.p95"},
    "constraints": {"max_nu.max": {"max": 12.0}, "converged": {"min": 1.0}},
    "variables": {"controller.k1": {"range": [10.0, 400.0], "log": True},
                  "controller.discretization": {"choices": [1, 2, 3]}},
    "holdout": {"seed": 99, "runs": 7},
    "campaign": {"scenario": "disturbed", "runs": 5, "seed": 11,
                 "parameters": {"robot.m1": {"percent": 20}}},
}


class Recorder:
    """A campaign runner that records (seed, runs, out, k1) of each
    campaign and returns rows of a made-up law: reaching time
    |log10(k1 / 100)| + 1, max |nu| k1 / 10 V, converged with
    discretization 3 only (the paper's design: never)."""

    def __init__(self, stop_after=None):
        self.calls, self.resumed = [], []
        self.stop_after = stop_after

    def __call__(self, spec, runs, workers, scheduler, out, resume, progress, models):
        if self.stop_after is not None and len(self.calls) == self.stop_after:
            raise KeyboardInterrupt
        k1 = spec.start_values.get("controller.k1")
        self.calls.append((spec.seed, spec.runs, out, k1))
        self.resumed.append(resume)
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            (out / "runs.csv").touch()
        ok = spec.start_values.get("controller.discretization") == 3
        row = {m: 1.0 for m in METRICS}
        if k1 is not None:
            row.update(reaching_time=abs(math.log10(k1 / 100)) + 1, max_nu=k1 / 10)
        return [{**row, "status": "converged" if ok else "not converged"}] * spec.runs


def run(tmp_path, recorder, name="out", **options):
    spec = parse_tune_spec(json.loads(json.dumps(SPEC)), "tune.toml")
    return tune(spec, out=tmp_path / name, run_campaign=recorder, **options)


def test_the_held_out_plants_are_judged_once_after_the_search(tmp_path):
    recorder = Recorder()
    result = run(tmp_path, recorder)
    search, holdout = recorder.calls[:-2], recorder.calls[-2:]
    assert len(search) == 12 == len(result.trials)
    assert all(seed == 11 and runs == 5 and out is None for seed, runs, out, _ in search)
    assert [(seed, runs) for seed, runs, _, _ in holdout] == [(99, 7), (99, 7)]
    assert holdout[0][3] is None                                  # the paper's design
    assert holdout[1][3] == result.best["values"]["controller.k1"]
    assert [out.name for _, _, out, _ in holdout] == ["paper", "tuned"]


def test_the_files_of_a_tune(tmp_path):
    result = run(tmp_path, Recorder())
    out = result.out
    for name in ("trials.csv", "best.json", "design.json", "holdout.csv", "summary.txt",
                 "pareto.png", "envelopes.png"):
        assert (out / name).is_file()
    best = result.best
    assert best["values"]["controller.discretization"] == 3
    with open(out / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 12
    objective = [float(r["objective"]) for r in rows]
    assert float(rows[objective.index(min(objective))]["controller.k1"]) == \
        best["values"]["controller.k1"]
    design = json.loads((out / "design.json").read_text())
    assert design["algorithm1"]["k1"] == best["values"]["controller.k1"]
    assert design["algorithm1"]["k2"] == 13.0                      # the paper's, not tuned
    assert design["values"] == {"controller.discretization": 3}
    with open(out / "holdout.csv") as f:
        table = {r["design"]: r for r in csv.DictReader(f)}
    assert table["paper"]["converged"] == "0.0" and table["tuned"]["converged"] == "1.0"
    assert table["tuned"]["seed"] == "99"


def test_progress_counts_the_candidates(tmp_path):
    seen = []
    result = run(tmp_path, Recorder(), progress=lambda *a: seen.append(a))
    assert [done for done, _, _ in seen] == list(range(1, 13))
    assert {total for _, _, total in seen} == {12}
    # the made-up law: a candidate is feasible with discretization 3 and k1 <= 120 only
    bad = [not (t["values"]["controller.discretization"] == 3
                and t["values"]["controller.k1"] <= 120) for t in result.trials]
    assert [b for _, b, _ in seen] == [sum(bad[:n]) for n in range(1, 13)]
    assert 0 < sum(bad) < 12


def test_the_same_seed_gives_the_same_tune(tmp_path):
    first, again = run(tmp_path, Recorder(), "a"), run(tmp_path, Recorder(), "b")
    assert (first.out / "trials.csv").read_bytes() == (again.out / "trials.csv").read_bytes()
    assert (first.out / "best.json").read_text() == (again.out / "best.json").read_text()


def test_resume_after_ctrl_c_gives_the_same_trials(tmp_path):
    fresh = run(tmp_path, Recorder(), "fresh")
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path, Recorder(stop_after=5), "stopped")
    assert len((tmp_path / "stopped" / "trials.csv").read_text().splitlines()) == 1 + 5
    with pytest.raises(CoSimulationError, match="--resume"):
        run(tmp_path, Recorder(), "stopped")
    recorder = Recorder()
    resumed = run(tmp_path, recorder, "stopped", resume=True)
    assert resumed.evaluated == 7 and len(recorder.calls) == 7 + 2
    assert (tmp_path / "stopped" / "trials.csv").read_bytes() == \
        (fresh.out / "trials.csv").read_bytes()


def test_resume_with_more_trials_extends_the_search(tmp_path):
    shorter = run(tmp_path, Recorder(), "more", trials=2)
    recorder = Recorder()
    longer = run(tmp_path, recorder, "more", resume=True, trials=12)
    assert longer.evaluated == 10
    # a better design was found: its held-out campaign runs anew, the paper's is completed
    assert longer.best["values"] != shorter.best["values"]
    assert recorder.resumed[-2:] == [True, False]
    assert (tmp_path / "more" / "trials.csv").read_bytes() == \
        (run(tmp_path, Recorder(), "fresh").out / "trials.csv").read_bytes()


def test_resume_refuses_another_training_campaign(tmp_path):
    run(tmp_path, Recorder(), "out", trials=3)
    with pytest.raises(CoSimulationError, match="another seed or --runs"):
        run(tmp_path, Recorder(), "out", trials=4, runs=6, resume=True)

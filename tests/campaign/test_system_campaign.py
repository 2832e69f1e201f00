"""Campaigns over any SSP system (#23 item 6): a spec naming a system file
and its own metrics, run by the campaign runner over an SSP of the engine
tests' C FMUs (system_specs.plant_ssp), each row against the closed forms
of its sampled values; a variant; a failing run; resume; the spec's
problems, one line before any run."""
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from mgsta_cosim.campaign import SpecError, campaign, parse_spec
from system_specs import plant_ssp

ROOT = Path(__file__).resolve().parents[2]
STOP, STEP = 2.0, 0.01
N = round(STOP / STEP)


def spec_table(**extra):
    """A spec over Plant.ssp: the ramp's x0 and gain, the decay's gain sampled."""
    table = {"system": "Plant.ssp", "stop_time": STOP, "step": STEP, "runs": 8,
             "method": "random", "seed": 4,
             "parameters": {"ramp.x0": {"uniform": [0, 0.5]}, "drive.k": {"uniform": [0.5, 1.5]},
                            "fb.k": {"uniform": [-3, -1]}},
             "metrics": {"final_ramp": "final(ramp.x)", "cross": "cross_time(ramp.x, 1.0)",
                         "settle": "settle_time(decay.x, 0, 0.05)", "area": "integral(decay.x)",
                         "peak": "max(fb.y)"},
             "criteria": {"settle": {"max": 1.5}}, "pass": "final_ramp > 2"}
    return {**table, **extra}


@pytest.fixture
def plant(tmp_path):
    plant_ssp(tmp_path)
    return tmp_path


def expected(row, u=1.0):
    """The closed forms of a row's metrics: ramp.x = x0 + k u t; the decay
    x_n = (1 + k h)^n from 1 by explicit Euler, fb.y = k x."""
    x0, k, a = row["ramp.x0"], row["drive.k"], row["fb.k"]
    r = 1 + a * STEP
    # |x_n| <= 0.05 from the first n with r^n <= 0.05 on (r in (0, 1): decreasing)
    n = math.ceil(math.log(0.05) / math.log(r))
    return {"final_ramp": x0 + k * u * STOP,
            "cross": (1 - x0) / (k * u) if (1 - x0) / (k * u) <= STOP else math.nan,
            "settle": n * STEP if n <= N else math.nan,
            "area": STEP * ((1 - r ** (N + 1)) / (1 - r) - (1 + r ** N) / 2),
            "peak": a * r ** N}   # fb.y = a x_n < 0 grows to its last value


def same(rows, others):
    """Whether two tables are equal, a nan equal to a nan (repr)."""
    return list(map(repr, rows)) == list(map(repr, others))


def close(value, want):
    return math.isnan(want) and math.isnan(value) or value == pytest.approx(want, rel=1e-9, abs=1e-12)


def test_every_row_has_the_closed_forms_of_its_sampled_values(plant):
    spec = parse_spec(spec_table(), str(plant / "spec.toml"))
    rows = campaign(spec, workers=1, out=plant / "out")
    assert [r["id"] for r in rows] == list(range(8))
    assert len({r["ramp.x0"] for r in rows}) == 8
    for row in rows:
        assert 0 <= row["ramp.x0"] <= 0.5 and 0.5 <= row["drive.k"] <= 1.5 and -3 <= row["fb.k"] <= -1
        assert row["status"] == "completed" and row["message"] == ""
        want = expected(row)
        for name, value in want.items():
            assert close(row[name], value), (name, row)
        meets = want["settle"] <= 1.5 and want["final_ramp"] > 2  # a nan meets no bound
        assert row["pass"] == meets
    assert {r["pass"] for r in rows} == {True, False}      # the sample has both
    with open(plant / "out" / "runs.csv", newline="") as f:
        read = list(csv.DictReader(f))
    assert list(read[0]) == ["id", "seed", "ramp.x0", "drive.k", "fb.k", "final_ramp", "cross",
                             "settle", "area", "peak", "pass", "status", "message"]
    for row, line in zip(rows, read):
        assert float(line["final_ramp"]) == row["final_ramp"] and line["pass"] == str(int(row["pass"]))
    summary = (plant / "out" / "summary.txt").read_text()
    assert summary.startswith("runs: 8 (completed 8, failed 0)\n")
    assert f"pass rate: {sum(r['pass'] for r in rows)}/8" in summary
    assert "criteria: settle <= 1.5, pass = final_ramp > 2" in summary
    finals = np.array([r["final_ramp"] for r in rows])
    line = next(x for x in summary.splitlines() if x.startswith("final_ramp "))
    cells = [float(c) for c in line.split()[1:5]]
    assert cells == pytest.approx([*np.percentile(finals, [5, 50, 95]), finals.max()], rel=1e-3)
    assert (plant / "out" / "histograms.png").stat().st_size > 0
    assert sorted(p.name for p in (plant / "out").iterdir()) == ["histograms.png", "runs.csv",
                                                                 "summary.txt"]


def test_a_variant_and_the_algorithm_are_the_runs(plant):
    """The "fast" variant drives the ramp with u = 2; Jacobi gives the same
    rows here (the integrators have no direct feedthrough, the drive is constant)."""
    table = spec_table(variant="fast", runs=3, algorithm="jacobi")
    rows = campaign(parse_spec(table, str(plant / "spec.toml")), workers=1)
    for row in rows:
        assert close(row["final_ramp"], expected(row, u=2.0)["final_ramp"])
        assert close(row["cross"], expected(row, u=2.0)["cross"])


def test_a_percent_parameter_is_around_the_variant_s_value_else_the_fmu_s(plant):
    """fb.k is -1 in the variants; decay.x0 is 1 there; ramp.x0 only has the
    FMU's start value, 0."""
    table = spec_table(runs=20, method="lhs", parameters={"fb.k": {"percent": 10},
                                                          "decay.x0": {"percent": 50},
                                                          "ramp.x0": {"percent": 50}})
    rows = campaign(parse_spec(table, str(plant / "spec.toml")), workers=1)
    fb, x0, ramp = (np.array([r[n] for r in rows]) for n in ("fb.k", "decay.x0", "ramp.x0"))
    assert fb.min() >= -1.1 and fb.max() <= -0.9 and np.ptp(fb) > 0.15   # LHS: 20 strata
    assert x0.min() >= 0.5 and x0.max() <= 1.5 and np.ptp(x0) > 0.8
    assert np.all(ramp == 0.0)


def test_the_workers_do_not_change_the_table(plant):
    spec = parse_spec(spec_table(runs=6), str(plant / "spec.toml"))
    assert same(campaign(spec, workers=1), campaign(spec, workers=2))


@pytest.mark.slow
def test_a_dask_cluster_gives_the_same_table(plant):
    spec = parse_spec(spec_table(runs=4), str(plant / "spec.toml"))
    assert same(campaign(spec, workers=1), campaign(spec, workers=2, scheduler="local-dask"))


def test_a_failing_run_is_a_failed_row_and_the_campaign_goes_on(tmp_path):
    """Faulty returns fmi2Error from its doStep at fail_at (sampled: 0.5 s or never)."""
    plant_ssp(tmp_path, faulty=True)
    table = spec_table(runs=4, method="grid", parameters={
        "faulty.fail_at": {"choices": [0.5, 1e300]}, "ramp.x0": {"uniform": [0, 0.5], "levels": 2}})
    table.pop("criteria"), table.pop("pass")
    table["set"] = {"drive.k": 1.0}
    table["metrics"] = {"final_ramp": "final(ramp.x)", "last": "final(faulty.y)"}
    rows = campaign(parse_spec(table, str(tmp_path / "spec.toml")), workers=1, out=tmp_path / "out")
    failed = [r for r in rows if r["faulty.fail_at"] == 0.5]
    assert len(failed) == 2
    for row in failed:
        assert row["status"] == "failed" and row["pass"] is False
        assert "fmi2Error" in row["message"] and "\n" not in row["message"]
        assert math.isnan(row["final_ramp"]) and math.isnan(row["last"])
    for row in rows:
        if row not in failed:
            assert row["status"] == "completed" and row["pass"] is True
            assert close(row["final_ramp"], row["ramp.x0"] + STOP)
            assert close(row["last"], STOP)          # Faulty's y = t
    assert (tmp_path / "out" / "summary.txt").read_text().startswith("runs: 4 (completed 2, failed 2)")


def test_an_fmu_that_asks_to_stop_ends_the_run_there_and_says_so(tmp_path):
    """Stopper (y = t) asks to stop at end_at (sampled): the metrics are those
    of the rows up to there, the message the engine's warning."""
    plant_ssp(tmp_path, stopper=True)
    table = spec_table(runs=2, method="grid", parameters={"stopper.end_at": {"choices": [0.5, 1.25]}},
                       metrics={"last": "final(stopper.y)", "ramp_end": "final(ramp.x)"})
    table.pop("criteria"), table.pop("pass")
    rows = campaign(parse_spec(table, str(tmp_path / "spec.toml")), workers=1)
    for row in rows:
        end = row["stopper.end_at"]
        assert row["status"] == "completed" and row["pass"] is True
        assert row["last"] == pytest.approx(end, abs=1e-12)
        assert row["ramp_end"] == pytest.approx(end, abs=1e-12)   # x0 = 0, k u = 1
        assert row["message"].startswith(f"stopper asked to stop at t = {end:g} s (fmi2Terminated)")


def test_resume_runs_only_the_missing_ids(plant):
    spec = parse_spec(spec_table(runs=5), str(plant / "spec.toml"))
    full = campaign(spec, workers=1, out=plant / "a")
    runs = plant / "a" / "runs.csv"
    lines = runs.read_text().splitlines(keepends=True)
    runs.write_text("".join(lines[:3]))           # the header and runs 0, 1
    counted = []
    again = campaign(spec, workers=1, out=plant / "a", resume=True,
                     progress=lambda done, failed, total: counted.append(done))
    assert same(again, full)
    assert counted == [3, 4, 5]                    # runs 2, 3, 4 only
    assert runs.read_text() == "".join(lines)


@pytest.mark.parametrize("change, problem", [
    ({"scenario": "paper"}, "scenario: is a setting of the closed loop's campaign, not of one over a system"),
    ({"gains": "d.json"}, "gains: is a setting of the closed loop's campaign"),
    ({"colour": 1}, "unknown key 'colour' (allowed: system, variant, algorithm,"),
    ({"algorithm": "euler"}, "algorithm: unknown algorithm 'euler' (choose from gauss-seidel, jacobi)"),
    ({"system": 3}, "system: must be the path of an SSP archive or folder, not 3"),
    ({"metrics": {}}, "metrics: a campaign over a system needs a [metrics] table"),
    ({"metrics": {"m": "ramp.x"}}, "metrics.m: 'ramp.x': is a time series, not a number"),
    ({"metrics": {"m": "os.system('x')"}}, "metrics.m: 'os.system('x')': this call is not allowed"),
    ({"metrics": {"status": "final(ramp.x)"}}, "metrics.status: a metric is named like a Python variable"),
    ({"pass": "settle < 1 and nothing > 0"}, "pass: 'settle < 1 and nothing > 0': unknown metric 'nothing'"),
    ({"pass": "final(ramp.x) > 1"}, "pass: 'final(ramp.x) > 1': the function 'final' is not allowed"),
    ({"criteria": {"steady_s": {"max": 1}}}, "criteria.steady_s: unknown metric (choose from final_ramp, cross"),
    ({"set": {"ramp": 1}}, "set: 'ramp' is not of the form instance.variable"),
    ({"step": 3.0}, "step: 3 s is longer than stop_time 2 s"),
    ({"parameters": 3}, "parameters: must be a table"),
    ({"metrics": {"final_ramp": "final(ramp.x) <"}, "criteria": {"final_ramp": {"max": 1}}},
     "metrics.final_ramp: 'final(ramp.x) <': not an expression"),
    ({"set": {"ramp.x0": 0.1}}, "parameters.ramp.x0: also fixed by [set]; sample it or fix it"),
])
def test_a_bad_spec_is_one_line_naming_the_file_and_the_problem(change, problem):
    with pytest.raises(SpecError) as caught:
        parse_spec(spec_table(**change), "dir/spec.toml")
    message = str(caught.value)
    assert message.startswith("dir/spec.toml: ") and problem in message and "\n" not in message
    assert "criteria.final_ramp" not in message     # a refused metric is one problem, not more


def test_every_problem_is_on_the_one_line():
    table = spec_table(scenario="paper", algorithm="euler",
                       metrics={"a": "final(ramp.x)", "b": "ramp.x"})
    table["pass"] = "a > c"
    message = str(pytest.raises(SpecError, parse_spec, table, "s.toml").value)
    for part in ("scenario: is a setting", "algorithm: unknown algorithm", "metrics.b: 'ramp.x'",
                 "pass: 'a > c': unknown metric 'c'"):
        assert part in message
    assert message.count(";") >= 3 and "\n" not in message


@pytest.mark.parametrize("change, problem", [
    ({"metrics": {"final_ramp": "final(ramp.y)"}}, "metrics.final_ramp: 'final(ramp.y)': no column 'ramp.y' in the system"),
    ({"metrics": {"final_ramp": "final(pump.x)"}}, "no column 'pump.x' in the system (instance.variable of "
                                          "drive, ramp, decay, fb)"),
    ({"parameters": {"ramp.x": {"uniform": [0, 1]}}}, "parameters.ramp.x: is output, not a parameter"),
    ({"parameters": {"ramp.u": {"uniform": [0, 1]}}}, "parameters.ramp.u: is connected to drive.y"),
    ({"parameters": {"pump.k": {"uniform": [0, 1]}}}, "parameters.pump.k: no such instance in the system"),
    ({"set": {"fb.z": 1.0}}, "set.fb.z: no variable 'z' in fb"),
    ({"variant": "slow"}, "variant: "),
])
def test_what_the_system_refuses_is_one_line_before_any_run(plant, change, problem):
    metrics = {**spec_table()["metrics"], **change.pop("metrics", {})}
    spec = parse_spec(spec_table(metrics=metrics, **change), str(plant / "spec.toml"))
    with pytest.raises(SpecError) as caught:
        campaign(spec, workers=1, out=plant / "out")
    assert problem in str(caught.value) and "\n" not in str(caught.value)
    assert not (plant / "out" / "runs.csv").exists()


def test_the_stop_time_defaults_to_the_systems_or_is_asked_for(plant):
    table = spec_table(runs=1)
    table.pop("stop_time")
    with pytest.raises(SpecError, match="stop_time: needed, .*Plant.ssp has no DefaultExperiment"):
        campaign(parse_spec(table, str(plant / "spec.toml")), workers=1)


def test_certify_is_refused_for_a_system(plant):
    with pytest.raises(SpecError, match="--certify is for the closed loop's campaigns"):
        campaign(parse_spec(spec_table(), str(plant / "spec.toml")), certify=True)


def test_the_shipped_example_is_the_study_s_closed_loop_read_as_any_ssp(models, tmp_path):
    """campaigns/closed_loop_metrics.toml on the session's FMUs: each row's
    metrics are those computed here by NumPy from the study's own run of the
    same plant (study.run, scenario disturbed)."""
    from mgsta_cosim.study import run
    from mgsta_cosim.study.textfiles import read_toml

    table = read_toml(ROOT / "campaigns" / "closed_loop_metrics.toml", "spec", SpecError)
    table["system"] = str(models / "ClosedLoopNative.ssp")
    spec = parse_spec(table, str(tmp_path / "spec.toml"))
    rows = campaign(spec, runs=2, workers=1)
    for row in rows:
        values = {name: row[name] for name in spec.parameters}
        data = run(models, "disturbed", 10.0, 1e-3, values, fmus="native").data
        t, s1 = data["time"], data["controller.s[1]"]
        error = np.abs(data["robot.q[1]"] - data["reference.qd[1]"])
        last_out = max(k for k in range(len(t)) if abs(s1[k]) > 0.01)
        nu = data["controller.nu[1]"]
        want = {"settle_s1": t[last_out + 1], "max_x_error": error.max(),
                "final_x_error": error[-1], "rms_nu1": math.sqrt(np.mean(nu ** 2)),
                "effort": float(np.sum((nu[1:] ** 2 + nu[:-1] ** 2) / 2 * np.diff(t)))}
        for name, value in want.items():
            assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
        assert row["pass"] == (want["settle_s1"] < 5 and want["max_x_error"] < 0.5
                               and want["rms_nu1"] <= 12)


def test_the_docs_show_the_shipped_example():
    """The spec of docs/campaigns.md's section is the shipped file's (with
    the default algorithm spelled out)."""
    import tomllib

    text = (ROOT / "docs" / "campaigns.md").read_text()
    section = text[text.index("## Campaigns over any SSP system"):]
    block = section[section.index("```toml\n") + 8:section.index("```\n", section.index("```toml"))]
    shipped = tomllib.loads((ROOT / "campaigns" / "closed_loop_metrics.toml").read_text())
    assert tomllib.loads(block) == {**shipped, "algorithm": "gauss-seidel"}

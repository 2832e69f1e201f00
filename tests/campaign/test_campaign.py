"""Campaign runs on the native closed loop (issue #11, items 3 and 4):
the same table on 1 and 2 workers and on a Dask LocalCluster (bit for
bit), a failing run is a row, resume completes a partial table with the
same rows, the results folder holds the summary, figures and worst/."""
import csv
import math
import shutil

import numpy as np
import pytest

from mgsta_cosim import study
from mgsta_cosim.campaign import campaign, parse_spec, runner, sampled_values
from mgsta_cosim.cosim import CoSimulationError, read_csv
from mgsta_cosim.study import metrics

pytestmark = pytest.mark.slow  # every test here runs a campaign of closed loops (module fixture)

STOP = 0.5
RAN = ("converged", "not converged", "diverged")
"""The statuses of a run that ran to its stop time."""
SPEC = {"scenario": "disturbed", "stop_time": STOP, "step": 1e-3, "fmus": "native", "runs": 6,
        "method": "lhs", "seed": 5,
        "parameters": {"robot.m1": {"percent": 20}, "robot.fv[1]": {"percent": 50},
                       "controller.k1": {"uniform": [-25.0, 45.0]}},
        "criteria": {"steady_s": {"max": 0.55}}}


@pytest.fixture(scope="module")
def spec():
    return parse_spec(SPEC)


@pytest.fixture(scope="module")
def reference(models, spec, tmp_path_factory):
    """The campaign on 1 worker: (rows, results folder)."""
    out = tmp_path_factory.mktemp("one") / "c"
    return campaign(spec, workers=1, out=out, models=models), out


def test_rows_hold_the_sampled_values_and_their_status(reference, spec, models):
    rows, out = reference
    expected = sampled_values(spec, study.system(models, fmus="native").parameter_sets["disturbed"])
    assert [r["id"] for r in rows] == list(range(6))
    for row, values in zip(rows, expected):
        assert {k: row[k] for k in values} == values
        if row["controller.k1"] <= 0:  # the controller FMU requires k1 > 0: fmi2Error
            assert row["status"] == "failed" and not row["pass"]
            assert "k1" in row["message"] and "fmi2Error" in row["message"]
            assert math.isnan(row["steady_s"])
        else:   # 0.5 s is before any reaching time (the paper's is 2.7 s): none converged
            assert row["status"] in ("not converged", "diverged") and not row["pass"]
            assert row["message"].startswith(("||s|| did not settle", "||s|| is growing"))
    assert any(r["status"] == "failed" for r in rows) and any(r["status"] in RAN for r in rows)


def test_a_row_is_the_run_of_its_values(reference, models):
    """The metrics of a row are those of study.run with its values."""
    rows, _ = reference
    row = next(r for r in rows if r["status"] in RAN)
    values = {k: row[k] for k in ("robot.m1", "robot.fv[1]", "controller.k1")}
    again = study.run(models, "disturbed", STOP, 1e-3, values, fmus="native")
    summary = metrics.summary(again.data, 1.0)
    assert row["steady_s"] == summary["steady sup ||s||"]
    assert row["max_nu"] == summary["max |nu| (V)"]
    assert row["tracking_error"] == summary["max |q - q_d| last half"]


def test_two_workers_give_the_same_table_bit_for_bit(reference, spec, models, tmp_path):
    rows, out = reference
    again = campaign(spec, workers=2, out=tmp_path / "c", models=models)
    assert (tmp_path / "c" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()
    assert repr(again) == repr(rows)


def test_dask_local_cluster_gives_the_same_table(reference, spec, models, tmp_path):
    rows, out = reference
    again = campaign(spec, workers=2, scheduler="local-dask", out=tmp_path / "c", models=models)
    assert (tmp_path / "c" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()
    assert repr(again) == repr(rows)


def test_resume_completes_a_partial_table_with_the_same_rows(reference, spec, models, tmp_path):
    rows, out = reference
    partial = tmp_path / "c"
    partial.mkdir()
    lines = (out / "runs.csv").read_text().splitlines(keepends=True)
    # rows 4 and 1 finished (in that order), then a torn line (the run was killed)
    (partial / "runs.csv").write_text(lines[0] + lines[5] + lines[2] + lines[4][:20])
    resumed = campaign(spec, workers=2, out=partial, resume=True, models=models)
    assert (partial / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()
    assert repr(resumed) == repr(rows)


def test_resume_refuses_another_spec(reference, models, tmp_path):
    _, out = reference
    shutil.copytree(out, tmp_path / "c")
    before = (tmp_path / "c" / "runs.csv").read_bytes()
    other = parse_spec({**SPEC, "seed": 6})
    with pytest.raises(CoSimulationError, match="another spec, seed or --runs"):
        campaign(other, out=tmp_path / "c", resume=True, models=models)
    with pytest.raises(CoSimulationError, match="exists: use --resume"):
        campaign(other, out=tmp_path / "c", models=models)
    assert (tmp_path / "c" / "runs.csv").read_bytes() == before


def test_summary_figures_and_worst_run(reference, models):
    rows, out = reference
    for name in ("envelope.png", "histograms.png", "sensitivity.png", "summary.txt"):
        assert (out / name).stat().st_size > 1000 or name == "summary.txt"
    text = (out / "summary.txt").read_text()
    assert "pass rate: 0/6" in text
    counts = {s: sum(r["status"] == s for r in rows) for s in (*RAN, "failed")}
    assert (f"runs: 6 (converged 0, not converged {counts['not converged']}, diverged "
            f"{counts['diverged']}, failed {counts['failed']})") in text
    worst = max((r for r in rows if r["status"] in RAN), key=lambda r: r["steady_s"])
    assert f"worst run (largest steady_s): id {worst['id']}," in text
    data = read_csv(out / "worst" / "worst.csv")
    assert len(data) == round(STOP / 1e-3) + 1  # re-run in full
    assert metrics.summary(data, 1.0)["steady sup ||s||"] == pytest.approx(worst["steady_s"], rel=1e-12)
    for kind in ("sliding", "configuration", "voltages"):
        assert (out / "worst" / f"worst_{kind}.png").stat().st_size > 1000


def test_envelope_data_is_s_norm_every_10_ms_with_the_nominal_run(reference, models):
    rows, out = reference
    lines = {int(line.split(",")[0]): np.array(line.split(",")[1:], float)
             for line in (out / "envelope.csv").read_text().splitlines()}
    assert set(lines) == {-1} | {r["id"] for r in rows if r["status"] in RAN}
    nominal = study.run(models, "disturbed", STOP, 1e-3, fmus="native").data
    s = np.linalg.norm(study.vectors(nominal, "controller.s", 3), axis=1)
    every = round(runner.ENVELOPE_STEP / 1e-3)
    assert np.array_equal(lines[-1], s[::every])
    assert len(lines[-1]) == math.floor(STOP / runner.ENVELOPE_STEP) + 1


def test_runs_csv_columns(reference):
    _, out = reference
    with (out / "runs.csv").open() as f:
        header = next(csv.reader(f))
    assert header == ["id", "seed", "robot.m1", "robot.fv[1]", "controller.k1", "reaching_time",
                      "steady_s", "floor_s", "tracking_error", "max_nu", "chattering", "pass", "status",
                      "message"]


def test_in_memory_without_a_folder(spec, models, reference):
    rows, _ = reference
    assert repr(campaign(spec, workers=2, models=models)) == repr(rows)


def test_an_unreachable_scheduler_is_one_line(spec, models, tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(CoSimulationError) as info:
        campaign(spec, scheduler="tcp://127.0.0.1:9", out=tmp_path / "c", models=models)
    assert "cannot reach the Dask scheduler tcp://127.0.0.1:9" in str(info.value)
    assert len(str(info.value).splitlines()) == 1
    assert not (tmp_path / "c" / "runs.csv").exists()


def test_a_diverging_and_a_non_finite_run_are_rows(models, tmp_path):
    """The paper's loop over 20 s from q(0) = 0 converges and from (-3, -3,
    0) m diverges (||s|| grows to ~67, issue #20), the mixed starts
    whatever they do; at h = 1 ms k1 = 5000 drives an output to infinity,
    which the controller refuses (fmi2Error): a failed row."""
    grid = parse_spec({"stop_time": 20.0, "step": 1e-3, "method": "grid", "fmus": "native",
                       "parameters": {"robot.q0[1]": {"choices": [0.0, -3.0]},
                                      "robot.q0[2]": {"choices": [0.0, -3.0]}},
                       "criteria": {"floor_s": {"max": 0.01}}})
    rows = {(r["robot.q0[1]"], r["robot.q0[2]"]): r
            for r in campaign(grid, workers=1, out=tmp_path / "a", models=models)}
    home, far = rows[0.0, 0.0], rows[-3.0, -3.0]
    assert home["status"] == "converged" and home["pass"] and home["floor_s"] < 0.01
    assert home["reaching_time"] == pytest.approx(2.674, abs=1e-3)   # the paper run's
    assert far["status"] == "diverged" and not far["pass"]
    assert far["message"].startswith("||s|| is growing: its peak is")
    assert "(converged 1," in (tmp_path / "a" / "summary.txt").read_text()
    nan = parse_spec({"stop_time": 1.0, "step": 1e-3, "method": "grid",
                      "parameters": {"controller.k1": {"choices": [5000.0]}}})
    (row,) = campaign(nan, workers=1, out=tmp_path / "b", models=models)
    assert row["status"] == "failed" and "is not finite" in row["message"]
    assert "worst run: none ran to the end" in (tmp_path / "b" / "summary.txt").read_text()


def test_certify_adds_the_certificate_and_the_verdict(models, tmp_path):
    """--certify: the paper's loop from q(0) = 0 converges but is not certified
    (margin -540, Assumption 1.2 fails at p = 0.4); from (-3, -3, 0) m it
    diverges: a counterexample, "falsified". A payload lowers no margin of the
    paper's nominal below its own certificate (design.certificate)."""
    from mgsta_cosim.design.certificate import case_from_values, certify
    grid = parse_spec({"stop_time": 20.0, "step": 1e-3, "method": "grid", "fmus": "native",
                       "parameters": {"robot.q0[1]": {"choices": [0.0, -3.0]},
                                      "robot.q0[2]": {"choices": [0.0, -3.0]}}})
    rows = {(r["robot.q0[1]"], r["robot.q0[2]"]): r
            for r in campaign(grid, workers=1, out=tmp_path / "a", models=models, certify=True)}
    home, far = rows[0.0, 0.0], rows[-3.0, -3.0]
    assert home["status"] == "converged" and home["verdict"] == "not certified"
    assert far["status"] == "diverged" and far["verdict"] == "falsified"
    assert home["certificate"] == pytest.approx(-540.06, abs=0.05)
    assert home["certificate"] == certify(case_from_values({"robot.q0[1]": 0.0})).margin
    header = (tmp_path / "a" / "runs.csv").read_text().splitlines()[0].split(",")
    assert header[-3:] == ["certificate", "verdict", "message"]
    # resuming with the same columns keeps the rows
    again = campaign(grid, workers=1, out=tmp_path / "a", models=models, certify=True, resume=True)
    assert sorted(r["verdict"] for r in again) == sorted(r["verdict"] for r in rows.values())

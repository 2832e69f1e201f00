"""Every `mgsta-cosim run` records what it was in <name>.json beside its CSV
(issue 13, item 3), checked against independent computations: the command
line as typed, the overrides, the FMUs by hashlib and ElementTree, the
versions, the metrics recomputed from the CSV and read from the summary, the
status, the start time and the wall time; --name names every file; a run
with overrides never presents itself as the plain scenario."""
import errno
import hashlib
import json
import os
import shlex
import sys
import time
import xml.etree.ElementTree as ET
import zipfile
from datetime import datetime, timedelta, timezone
from importlib import metadata

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from mgsta_cosim.cli import main
from mgsta_cosim.cosim import read_csv
from mgsta_cosim.fmus import stamp
from mgsta_cosim.study import FMU_FILES, metrics, provenance

FIGURES = ("sliding", "configuration", "voltages")


def files_of(name):
    """The files a run named `name` writes."""
    return {f"{name}.csv", f"{name}.json", f"{name}_summary.txt",
            *(f"{name}_{kind}.png" for kind in FIGURES)}


def summary_values(text):
    """name -> value text of a summary table (its lines after the title, the
    verdict and the rule)."""
    return {line[:25].strip(): line[25:].strip() for line in text.splitlines()[3:]}


@pytest.mark.slow
def test_the_record_holds_what_ran(cli, models, tmp_path):
    args = ["run", "--models", str(models), "--out", str(tmp_path), "--stop-time", "0.2",
            "--controller", "python", "--set", "controller.k1=40", "--set", "robot.q0[1]=0.1"]
    before = datetime.now(timezone.utc)
    clock = time.perf_counter()
    done = cli(*args)
    elapsed = time.perf_counter() - clock
    assert done.returncode == 0, done.stderr
    assert {p.name for p in tmp_path.iterdir()} == files_of("paper")
    path = tmp_path / "paper.json"
    record = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))

    assert record["command_line"] == shlex.join(["mgsta-cosim", *args])
    assert record["argv"] == args
    assert record["name"] == "paper" and record["scenario"] == "paper"
    assert record["overrides"] == [
        {"name": "controller.k1", "value": 40, "source": "--set", "used": True},
        {"name": "robot.q0[1]", "value": 0.1, "source": "--set", "used": True}]
    assert (record["stop_time"], record["step"], record["algorithm"]) == (0.2, 1e-3, "gauss-seidel")

    chosen = {"robot": "native", "controller": "python", "reference": "native"}
    assert list(record["fmus"]) == list(chosen)
    for instance, choice in chosen.items():
        fmu = models / FMU_FILES[instance][choice]
        with zipfile.ZipFile(fmu) as z:
            guid = ET.fromstring(z.read("modelDescription.xml")).attrib["guid"]
        assert record["fmus"][instance] == {
            "implementation": choice, "file": fmu.name,
            "sha256": hashlib.sha256(fmu.read_bytes()).hexdigest(), "guid": guid,
            "sources_sha256": stamp.sources_digest()}

    assert record["versions"] == {
        "mgsta-cosim": metadata.version("mgsta-cosim"), "fmpy": metadata.version("fmpy"),
        "numpy": np.__version__, "pythonfmu": metadata.version("pythonfmu"),
        "matplotlib": matplotlib.__version__, "python": "%d.%d.%d" % sys.version_info[:3]}

    data = read_csv(tmp_path / "paper.csv")
    assert record["rows"] == len(data) == 201
    # 0.2 s: before the paper's reaching time (2.7 s), not yet converged
    assert record["status"] == "not converged" and record["reason"].startswith(
        f"||s|| did not settle below 0.01: ||s|| = {metrics.sliding_norm(data)[-1]:.3g} at the end")
    values = record["metrics"]
    again = metrics.summary(data, values["wall time (s)"])    # recomputed from the CSV
    assert values == {k: None if np.isnan(v) else v for k, v in again.items()}
    shown = summary_values((tmp_path / "paper_summary.txt").read_text())
    assert list(shown) == list(values)
    for key, value in values.items():
        empty = "too late" if key == metrics.FLOOR else "not reached"
        assert shown[key] == (empty if value is None else f"{value:.6g}"), key

    started = datetime.fromisoformat(record["started"])
    assert started.utcoffset() == timedelta(0)
    assert before <= started <= datetime.fromtimestamp(path.stat().st_mtime, timezone.utc)
    assert 0 < values["wall time (s)"] < record["wall_time"] < elapsed


@pytest.mark.slow
def test_a_run_with_overrides_names_them_everywhere(models, tmp_path, capsys, monkeypatch):
    """Summary title, printed lines, the record and the figures' titles."""
    titles = []
    savefig = Figure.savefig

    def recording(fig, *args, **kwargs):
        titles.append([fig.get_suptitle(), *(ax.get_title() for ax in fig.axes if ax.get_title())])
        return savefig(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", recording)
    assert main(["run", "--models", str(models), "--out", str(tmp_path), "--stop-time", "0.2",
                 "--set", "controller.k1=40", "--set", "controller.k2=13"]) == 0
    out = capsys.readouterr().out
    described = "scenario 'paper' with controller.k1=40, controller.k2=13"
    summary = (tmp_path / "paper_summary.txt").read_text()
    assert summary.splitlines()[0] == f"Summary: {described}"
    assert out.splitlines()[0] == f"run: {described}"
    assert f"Summary: {described}" in out and "Summary: scenario 'paper'\n" not in out
    assert json.loads((tmp_path / "paper.json").read_text())["title"] == described
    assert len(titles) == 3 and all(any(described in t for t in fig) for fig in titles)


@pytest.mark.slow
def test_a_plain_run_is_the_plain_scenario(models, tmp_path, capsys):
    assert main(["run", "--models", str(models), "--out", str(tmp_path), "--stop-time", "0.2",
                 "--scenario", "disturbed"]) == 0
    assert capsys.readouterr().out.splitlines()[0] == "run: scenario 'disturbed'"
    assert (tmp_path / "disturbed_summary.txt").read_text().splitlines()[0] == \
        "Summary: scenario 'disturbed'"
    record = json.loads((tmp_path / "disturbed.json").read_text())
    assert record["title"] == "scenario 'disturbed'" and record["overrides"] == []


@pytest.mark.slow
def test_a_run_at_another_step_says_so(models, tmp_path, capsys):
    """Not the paper's h = 1 ms: the title says which, and the run's figures
    are labelled with its name."""
    assert main(["run", "--models", str(models), "--out", str(tmp_path), "--stop-time", "0.2",
                 "--step", "2e-3", "--name", "coarse"]) == 0
    assert capsys.readouterr().out.splitlines()[0] == "run: scenario 'paper' with h = 0.002 s"
    assert (tmp_path / "coarse_summary.txt").read_text().splitlines()[0] == \
        "Summary: scenario 'paper' with h = 0.002 s"
    assert json.loads((tmp_path / "coarse.json").read_text())["step"] == 2e-3


@pytest.mark.slow
def test_name_sets_every_file_name(cli, models, tmp_path):
    done = cli("run", "--models", str(models), "--out", str(tmp_path), "--stop-time", "0.2",
               "--name", "k1_40+trial.2", "--set", "controller.k1=40")
    assert done.returncode == 0, done.stderr
    assert {p.name for p in tmp_path.iterdir()} == files_of("k1_40+trial.2")
    record = json.loads((tmp_path / "k1_40+trial.2.json").read_text())
    assert record["name"] == "k1_40+trial.2" and record["scenario"] == "paper"
    assert len(read_csv(tmp_path / "k1_40+trial.2.csv")) == 201
    for kind in FIGURES:
        assert (tmp_path / f"k1_40+trial.2_{kind}.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("name,message", [
    ("", "is empty"),
    ("a/b", "holds a path separator"),
    ("../up", "holds a path separator"),
    ("..", "is not a file name"),
    ("a\\b", "holds a path separator"),
    (".hidden", "is not safe in a file name"),
    ("a b", "is not safe in a file name"),
    ("x*?", "is not safe in a file name"),
    ("naïve", "is not safe in a file name"),
    ("a" * 101, "is longer than 100 characters"),
])
def test_a_bad_name_is_one_line_and_writes_nothing(cli, models, tmp_path, name, message):
    out = tmp_path / "out"
    done = cli("run", "--models", models, "--out", out, "--stop-time", "0.2", f"--name={name}")
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and message in errors[0] and "--name" in errors[0]
    assert list(tmp_path.iterdir()) == []


def test_a_run_that_stops_early_records_why(cli, models, tmp_path):
    """At h = 1 s the loop blows up part-way: the controller refuses the
    step whose voltages are not finite (fmi2Error with its reason)."""
    done = cli("run", "--models", str(models), "--out", str(tmp_path), "--step", "1",
               "--stop-time", "400")
    assert done.returncode == 1
    assert {p.name for p in tmp_path.iterdir()} == {"paper.csv", "paper.json"}
    record = json.loads((tmp_path / "paper.json").read_text())
    reason = done.stderr.splitlines()[-1].removeprefix("error: the run stopped early: ")
    assert record["status"] == "stopped early" and record["reason"] == reason
    assert "not finite" in reason and "fmi2DoStep" in reason
    assert record["rows"] == len(read_csv(tmp_path / "paper.csv")) < 401
    assert record["metrics"] is None and record["wall_time"] > 0


@pytest.mark.slow
def test_a_diverged_run_says_so_in_its_record(cli, models, tmp_path):
    done = cli("run", "--models", str(models), "--out", str(tmp_path), "--step", "1")
    assert done.returncode == 3, done.stderr
    record = json.loads((tmp_path / "paper.json").read_text())
    warning = [line for line in done.stderr.splitlines() if "diverged" in line][0]
    assert record["status"] == "diverged"
    assert f"warning: the run's verdict is diverged: {record['reason']}" == warning
    assert record["metrics"]["reaching time (s)"] is None   # not reached: null, not NaN


def test_a_stopped_run_whose_record_cannot_be_written_keeps_its_csv(models, tmp_path, capsys,
                                                                     monkeypatch):
    """The disk fills as the record of a run that stopped early is written."""
    def full(path, record):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(provenance, "write_record", full)
    assert main(["run", "--models", str(models), "--out", str(tmp_path), "--step", "1",
                 "--stop-time", "400"]) == 1
    assert {p.name for p in tmp_path.iterdir()} == {"paper.csv"}
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"warning: cannot write {tmp_path / 'paper.json'}: No space left on device"
    assert err[-1].startswith("error: the run stopped early: ")

"""The record of a run, built by pure functions: the description that names
the overrides, the command line, the FMUs with their SHA-256 and GUID (against
hashlib and ElementTree), the versions, the status and the strict JSON."""
import hashlib
import json
import math
import shlex
import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile
from datetime import datetime, timezone
from importlib import metadata

import matplotlib
import numpy as np
import pytest

from mgsta_cosim.fmus import stamp
from mgsta_cosim.study import FMU_FILES, provenance
from mgsta_cosim.study.run_config import Override, RunSettings
from mgsta_cosim.study.verdict import Verdict

K1 = Override("controller.k1", 40, "--set")


def settings(*overrides, name="paper"):
    return RunSettings("paper", 0.2, 1e-3, None, None, None, name, tuple(overrides))


def test_a_run_without_overrides_is_the_plain_scenario():
    assert provenance.describe("paper", []) == "scenario 'paper'"


def test_a_run_with_overrides_names_them():
    k2 = Override("controller.k2", 13.0, "--gains d.json")
    assert (provenance.describe("disturbed", [K1, k2])
            == "scenario 'disturbed' with controller.k1=40, controller.k2=13.0")
    assert provenance.describe("paper", [Override("controller.k1", 568.449990247384, "x")]) \
        == "scenario 'paper' with controller.k1=568.449990247384"   # exact, as it was set


def test_a_step_other_than_the_papers_is_named():
    assert provenance.describe("paper", [], 1e-3) == "scenario 'paper'"
    assert provenance.describe("paper", [], 0.05) == "scenario 'paper' with h = 0.05 s"
    assert provenance.describe("paper", [K1], 5e-4) == \
        "scenario 'paper' with controller.k1=40, h = 0.0005 s"


def test_the_command_line_reads_back_as_typed():
    argv = ["run", "--set", "controller.k1=40", "--out", "my results", "--name", "it's"]
    line = provenance.command_line(argv)
    assert shlex.split(line) == ["mgsta-cosim", *argv]


@pytest.mark.parametrize("error,judged,expected", [
    (None, None, ("complete", None)),
    ("f: fmi2DoStep returned fmi2Error", None, ("stopped early", "f: fmi2DoStep returned fmi2Error")),
    (None, Verdict("diverged", "||s|| is growing"), ("diverged", "||s|| is growing")),
    (None, Verdict("converged", "||s|| < 0.01 from t = 2 s"), ("converged", "||s|| < 0.01 from t = 2 s")),
])
def test_status(error, judged, expected):
    assert provenance.run_status(error, judged) == expected


def test_metrics_that_are_not_finite_become_null():
    values = {"reaching time (s)": math.nan, "steady sup ||s||": 2.7e-4, "x": math.inf}
    assert provenance.json_metrics(values) == {"reaching time (s)": None,
                                               "steady sup ||s||": 2.7e-4, "x": None}
    assert provenance.json_metrics(None) is None


def test_versions_are_the_installed_ones():
    versions = provenance.package_versions()
    assert versions["numpy"] == np.__version__
    assert versions["matplotlib"] == matplotlib.__version__
    assert versions["python"] == "%d.%d.%d" % sys.version_info[:3]
    assert versions["mgsta-cosim"] == metadata.version("mgsta-cosim")
    assert set(versions) == {"mgsta-cosim", "fmpy", "numpy", "pythonfmu", "matplotlib", "python"}


def test_the_fmus_used_by_sha256_guid_and_sources(models):
    chosen = {"robot": "native", "controller": "python", "reference": "native"}
    table = provenance.fmus_used(models, chosen)
    assert list(table) == ["robot", "controller", "reference"]
    for instance, choice in chosen.items():
        fmu = models / FMU_FILES[instance][choice]
        with zipfile.ZipFile(fmu) as z:
            guid = ET.fromstring(z.read("modelDescription.xml")).attrib["guid"]
        assert table[instance] == {"implementation": choice, "file": fmu.name,
                                   "sha256": hashlib.sha256(fmu.read_bytes()).hexdigest(),
                                   "guid": guid, "sources_sha256": stamp.sources_digest()}


def test_an_fmu_replaced_after_the_build_has_no_sources(models, tmp_path):
    for name in ("OmniRobot.fmu", "MGSTAController.fmu", stamp.BUILT_FROM):
        shutil.copy(models / name, tmp_path / name)
    shutil.copy(models / "OmniRobotNative.fmu", tmp_path / "OmniRobot.fmu")   # another FMU's bytes
    table = provenance.fmus_used(tmp_path, {"robot": "python", "controller": "python"})
    assert table["robot"]["sources_sha256"] is None
    assert table["controller"]["sources_sha256"] == stamp.sources_digest()


def test_the_record_holds_every_field_and_is_strict_json(tmp_path):
    started = datetime(2026, 1, 2, 3, 4, 5, 678000, tzinfo=timezone.utc)
    run = settings(Override("controller.k1", 30, "--config r.toml"), K1,
                   Override("robot.w_amp[1]", math.inf, "--set"), name="k1_40")
    fmus = {"robot": {"implementation": "native", "file": "OmniRobotNative.fmu",
                      "sha256": "0" * 64, "guid": "{g}"}}
    metrics = {"reaching time (s)": math.nan, "steady sup ||s||": 0.25}
    record = provenance.run_record(run, ["run", "--set", "controller.k1=40"], fmus, "not converged", "r",
                                   metrics, 201, started, 0.5)
    path = provenance.write_record(tmp_path / "k1_40.json", record)
    back = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert back == {
        "format": "mgsta-cosim run record 2",
        "name": "k1_40",
        "title": "scenario 'paper' with controller.k1=40, robot.w_amp[1]=inf",
        "command_line": "mgsta-cosim run --set controller.k1=40",
        "argv": ["run", "--set", "controller.k1=40"],
        "scenario": "paper",
        "overrides": [
            {"name": "controller.k1", "value": 30, "source": "--config r.toml", "used": False},
            {"name": "controller.k1", "value": 40, "source": "--set", "used": True},
            {"name": "robot.w_amp[1]", "value": "inf", "source": "--set", "used": True}],
        "stop_time": 0.2, "step": 1e-3, "fmi": 2, "algorithm": "gauss-seidel",
        "fmus": fmus, "versions": provenance.package_versions(),
        "status": "not converged", "reason": "r", "rows": 201,
        "metrics": {"reaching time (s)": None, "steady sup ||s||": 0.25},
        "started": "2026-01-02T03:04:05.678000+00:00", "wall_time": 0.5}
    assert datetime.fromisoformat(back["started"]) == started

"""The native controller FMU in hosts without Python in the process (no
LD_PRELOAD): the ecos co-simulation engine's command-line tool and a
minimal C host, each against our master's run of the same FMU with the
same constant inputs; and its shipped sources/ compiled on their own."""
import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ecos_env import ecos_environment, ecos_executable
from hosts.c_host import (build_host, extract_fmu, recompile_shipped, run_host,
                          scenario_xml)
from hosts.fmu_driver import OUTPUTS
from mgsta_cosim.cosim import Component, simulate

NATIVE = "MGSTAControllerNative"
H, N = 1e-3, 1000
INPUTS = {"q[1]": 0.1, "q[2]": -0.2, "q[3]": 0.3, "dq[1]": 0.05, "dq[3]": -0.1,
          "qd[1]": 1.0, "qd[2]": 1.0, "qd[3]": 0.7, "dqd[1]": 0.5, "dqd[2]": 0.5}
def master_outputs(fmu: Path, values: dict) -> np.ndarray:
    data = simulate([Component("controller", fmu, values)], [], stop_time=N * H, step=H)
    return np.stack([data[f"controller.{n}"] for n in OUTPUTS], axis=1)


@pytest.fixture(scope="module")
def extracted(models, tmp_path_factory):
    folder = tmp_path_factory.mktemp("native_fmu")
    guid, vr = extract_fmu(models / f"{NATIVE}.fmu", folder)
    return folder, guid, vr


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    return build_host(tmp_path_factory.mktemp("host"))


def run_c_host(exe, folder, guid, vr, values) -> np.ndarray:
    return run_host(exe, folder, NATIVE, guid, vr, values, OUTPUTS, N, H)


def test_c_host_prints_the_master_outputs(models, extracted, c_host):
    folder, guid, vr = extracted
    values = {**INPUTS, "k1": 40.0, "p": 0.3, "v0[2]": 0.5}
    printed = run_c_host(c_host, folder, guid, vr, values)
    assert np.array_equal(printed, master_outputs(models / f"{NATIVE}.fmu", values))
    assert np.ptp(printed, axis=0).max() > 1.0  # a real trajectory, not constants


@pytest.mark.slow
def test_shipped_sources_compile_alone_to_the_same_results(models, extracted, c_host, tmp_path):
    """gcc on sources/ only (its own FMI headers, no -I to the project or
    fmpy): the binary it makes gives bit-identical outputs."""
    folder, guid, vr = extracted
    rebuilt = recompile_shipped(folder, tmp_path / "fmu", NATIVE)
    values = {**INPUTS, "k2": 20.0}
    assert np.array_equal(run_c_host(c_host, rebuilt, guid, vr, values),
                          run_c_host(c_host, folder, guid, vr, values))


def test_ecos_cli_csv_matches_the_master(models, tmp_path):
    """`ecos simulate` with the inputs set by a scenario at t = 0. Its CSV
    prints values as %f: each must be the master's value printed so. The
    t = 0 row is written before the scenario acts (inputs still at their
    starts), so the rows from t_1 on are compared."""
    exe = ecos_executable(tmp_path)
    if exe is None:
        pytest.skip("ecospy is not installed (pip install -e '.[test]')")
    fmu = tmp_path / f"{NATIVE}.fmu"
    shutil.copy2(models / fmu.name, fmu)
    (tmp_path / "scenario.xml").write_text(scenario_xml(INPUTS))
    out = subprocess.run([str(exe), "simulate", "--path", str(fmu), "--stopTime", repr(N * H),
                          "--stepSize", repr(H), "--scenarioConfig", "scenario.xml"],
                         capture_output=True, text=True, cwd=tmp_path, env=ecos_environment(),
                         timeout=120)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    with open(tmp_path / f"{NATIVE}.csv") as f:
        rows = [[cell.strip() for cell in row] for row in csv.reader(f)]
    header, body = rows[0], rows[1:]
    steps = [int(row[0]) for row in body]
    assert steps == list(range(len(body))) and len(body) >= N  # ecos sums its time: N-1 or N steps
    expected = master_outputs(fmu, INPUTS)[1:len(body)]
    for j, name in enumerate(OUTPUTS):
        column = header.index(f"instance::{name}[REAL]")
        printed = [row[column] for row in body[1:]]
        assert printed == [f"{x:f}" for x in expected[:, j]], name

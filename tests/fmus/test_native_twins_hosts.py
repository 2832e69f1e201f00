"""The native plant and reference in hosts without Python in the process
(no LD_PRELOAD): a minimal C host and the ecos co-simulation engine's
command-line tool, each against our master's run of the same FMU with the
same values; and their shipped sources/ compiled on their own."""
import csv
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ecos_env import ecos_environment, ecos_executable, variant_folder
from hosts.c_host import build_host, extract_fmu, recompile_shipped, run_host, scenario_xml
from mgsta_cosim.cosim import Component, simulate, simulate_system
from mgsta_cosim.fmus import REFERENCE_NATIVE, ROBOT_NATIVE

H, N = 1e-3, 1000
OUTPUTS = {ROBOT_NATIVE: [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)],
           REFERENCE_NATIVE: [f"{v}[{i}]" for v in ("qd", "dqd") for i in (1, 2, 3)]}
INPUTS = {ROBOT_NATIVE: {"nu[1]": 6.0, "nu[2]": -2.0, "nu[3]": 4.5, "nu[4]": 1.0, "w[3]": 0.02},
          REFERENCE_NATIVE: {}}
VALUES = {  # parameters (Integers as ints) on top of the inputs
    ROBOT_NATIVE: {"integrator": 2, "substeps": 3, "q0[3]": 0.3, "dq0[1]": 0.1,
                   "w_amp[2]": 0.5, "w_freq[2]": 1.0, "w_phase[2]": math.pi / 2},
    REFERENCE_NATIVE: {"shape": 2, "radius": 0.7, "omega": 2.0, "center[1]": 1.0},
}


def master_outputs(fmu: Path, values: dict) -> np.ndarray:
    data = simulate([Component("instance", fmu, values)], [], stop_time=N * H, step=H)
    return np.stack([data[f"instance.{n}"] for n in OUTPUTS[fmu.stem]], axis=1)


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    return build_host(tmp_path_factory.mktemp("host"))


def extract(models: Path, name: str, folder: Path):
    return extract_fmu(models / f"{name}.fmu", folder)


def run_c_host(exe, folder, name, guid, vr, values) -> np.ndarray:
    return run_host(exe, folder, name, guid, vr, values, OUTPUTS[name], N, H)


@pytest.mark.parametrize("name", [ROBOT_NATIVE, REFERENCE_NATIVE])
def test_c_host_prints_the_master_outputs(models, c_host, tmp_path, name):
    guid, vr = extract(models, name, tmp_path)
    values = {**INPUTS[name], **VALUES[name]}
    printed = run_c_host(c_host, tmp_path, name, guid, vr, values)
    assert np.array_equal(printed, master_outputs(models / f"{name}.fmu", values))
    assert np.ptp(printed, axis=0).max() > 0.5  # a real trajectory, not constants


@pytest.mark.parametrize("name", [ROBOT_NATIVE, REFERENCE_NATIVE])
@pytest.mark.slow
def test_shipped_sources_compile_alone_to_the_same_results(models, c_host, tmp_path, name):
    """gcc on sources/ only (its own FMI headers, no -I to the project or
    fmpy): the binary it makes gives bit-identical outputs."""
    folder = tmp_path / "shipped"
    guid, vr = extract(models, name, folder)
    rebuilt = recompile_shipped(folder, tmp_path / "rebuilt", name)
    values = {**INPUTS[name], **VALUES[name]}
    assert np.array_equal(run_c_host(c_host, rebuilt, name, guid, vr, values),
                          run_c_host(c_host, folder, name, guid, vr, values))


@pytest.mark.parametrize("name", [ROBOT_NATIVE, REFERENCE_NATIVE])
def test_ecos_cli_csv_matches_the_master(models, tmp_path, name):
    """`ecos simulate` with the inputs set by a scenario at t = 0 (the
    parameters stay at their starts: a scenario acts after initialization).
    Its CSV prints values as %f: each must be the master's value printed
    so, from t_1 on (the t = 0 row is written before the scenario acts)."""
    exe = ecos_executable(tmp_path)
    if exe is None:
        pytest.skip("ecospy is not installed (pip install -e '.[test]')")
    fmu = tmp_path / f"{name}.fmu"
    shutil.copy2(models / fmu.name, fmu)
    command = [str(exe), "simulate", "--path", str(fmu), "--stopTime", repr(N * H),
               "--stepSize", repr(H)]
    if INPUTS[name]:
        (tmp_path / "scenario.xml").write_text(scenario_xml(INPUTS[name]))
        command += ["--scenarioConfig", "scenario.xml"]
    out = subprocess.run(command, capture_output=True, text=True, cwd=tmp_path,
                         env=ecos_environment(), timeout=120)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    with open(tmp_path / f"{name}.csv") as f:
        rows = [[cell.strip() for cell in row] for row in csv.reader(f)]
    header, body = rows[0], rows[1:]
    assert len(body) >= N  # ecos sums its time: N-1 or N steps
    expected = master_outputs(fmu, INPUTS[name])[1:len(body)]
    assert np.ptp(expected, axis=0).max() > 0.1
    for j, variable in enumerate(OUTPUTS[name]):
        column = header.index(f"instance::{variable}[REAL]")
        printed = [row[column] for row in body[1:]]
        assert printed == [f"{x:f}" for x in expected[:, j]], variable


@pytest.mark.slow
def test_ecos_cli_runs_the_all_native_closed_loop(models, tmp_path):
    """`ecos simulate` on ClosedLoopNative.ssp's variant disturbed.ssd (as
    the SystemStructure.ssd of an unpacked copy: ecos reads no other .ssd)
    `--parameterSet disturbed` (ecos applies a binding only by its set's
    name), no Python in its process: every input and output it prints (%f) is our
    master's Jacobi run on ecos's summed clock printed so, at every row."""
    exe = ecos_executable(tmp_path)
    if exe is None:
        pytest.skip("ecospy is not installed (pip install -e '.[test]')")
    ssp = models / "ClosedLoopNative.ssp"
    folder = variant_folder(ssp, "disturbed", tmp_path / "ClosedLoopNative")
    out = subprocess.run([str(exe), "simulate", "--path", str(folder), "--stopTime", "10",
                          "--stepSize", repr(H), "--parameterSet", "disturbed"],
                         capture_output=True, text=True, cwd=tmp_path, env=ecos_environment(),
                         timeout=300)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    with open(tmp_path / "ClosedLoopNative.csv") as f:
        rows = [[cell.strip() for cell in row] for row in csv.reader(f)]
    header, body = rows[0], rows[1:]
    ours = simulate_system(ssp, stop_time=10.0, step=H, algorithm="jacobi", clock="summed",
                           parameter_set="disturbed")
    assert len(body) == len(ours) == 10001
    compared = 0
    for j, column in enumerate(header):
        name = column.replace("::", ".").removesuffix("[REAL]")
        if name in ours.dtype.names and name != "time":
            assert [row[j] for row in body] == [f"{x:f}" for x in ours[name]], name
            compared += 1
    # every column but time: robot nu, w, q, dq, qm, dqm, nu_applied; controller's 12
    # inputs, 14 outputs; qd, dqd
    assert compared == len(ours.dtype.names) - 1 == (4 + 3 + 3 + 3 + 3 + 3 + 4) + (12 + 14) + 6

"""FMU failures, non-finite connection values and Ctrl-C: a clear report and
nothing lost (the rows in the error and in the CSV are every completed
step, and the CSV says where it stopped)."""
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, StoppedEarly, System,
                               read_csv, simulate, write_ssp)
from mgsta_cosim.study.outputs import staging_folder

H = 0.1
STATUS = {2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal"}
CALL = {1: "fmi2DoStep", 2: "fmi2GetReal", 3: "fmi2SetReal"}


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def faulty_system(fmus, **faulty):
    """faulty.y (= t) -> g.u, g.y (= 2 t) -> faulty.u."""
    comps = [Component("faulty", fmus["Faulty"], faulty), Component("g", fmus["Gain"], {"k": 2.0})]
    return comps, [Connection("faulty.y", "g.u"), Connection("g.y", "faulty.u")]


def last_line(path):
    return path.read_text().splitlines()[-1]


@pytest.mark.parametrize("status", [3, 4])
@pytest.mark.parametrize("call", [1, 2, 3])
def test_error_names_instance_call_time_and_log(fmus, tmp_path, status, call):
    comps, links = faulty_system(fmus, fail_at=0.45, fail_status=status, fail_in=call)
    out = tmp_path / "run.csv"
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 1.0, H, output_file=out)
    message = str(info.value)
    assert f"faulty: {CALL[call]} at t = 0.5 s returned {STATUS[status]}" in message
    assert f"failing on demand in {CALL[call]} at t = 0.5" in message  # the FMU's own log
    # doStep fails leaving t = 0.5 (its row done); get/set fail while resolving t = 0.5
    rows = 6 if call == 1 else 5
    result = info.value.result
    assert np.allclose(result["time"], np.arange(rows) * H, rtol=0, atol=1e-15)
    assert np.allclose(result["g.y"], 2 * result["time"], rtol=0, atol=1e-15)
    saved = read_csv(out)
    assert np.array_equal(saved, result)
    assert last_line(out).startswith(f"# stopped after t = {(rows - 1) * H:.9g} s: faulty: {CALL[call]}")


def test_discard_stops_cleanly(fmus, tmp_path):
    comps, links = faulty_system(fmus, fail_at=0.25, fail_status=2, fail_in=1)
    out = tmp_path / "run.csv"
    with pytest.raises(StoppedEarly) as info:
        simulate(comps, links, 1.0, H, output_file=out)
    assert "stopped early: faulty: fmi2DoStep at t = 0.3 s returned fmi2Discard" in str(info.value)
    assert len(info.value.result) == 4
    assert np.array_equal(read_csv(out), info.value.result)
    assert "returned fmi2Discard" in last_line(out)


def test_non_finite_connection_value_is_reported(fmus, tmp_path):
    comps, links = faulty_system(fmus, nan_at=0.25)
    out = tmp_path / "run.csv"
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 1.0, H, output_file=out)
    assert str(info.value) == "non-finite value nan on connection faulty.y -> g.u at t = 0.3 s"
    assert len(info.value.result) == 3 and len(read_csv(out)) == 3


def test_finite_check_can_be_turned_off(fmus):
    comps, links = faulty_system(fmus, nan_at=0.25)
    data = simulate(comps, links, 1.0, H, check_finite=False)
    assert len(data) == 11
    assert np.all(np.isnan(data["g.y"][3:])) and np.all(np.isfinite(data["g.y"][:3]))


def interrupt_cli(system, tmp_path, stop_time, rows_before):
    """Run `mgsta-cosim simulate`, press Ctrl-C once `rows_before` rows are
    in the CSV; returns (exit code, stderr, csv path)."""
    out = tmp_path / "run.csv"
    proc = subprocess.Popen([sys.executable, "-m", "mgsta_cosim.cli", "simulate", str(system),
                             "--stop-time", str(stop_time), "--step", "0.001", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        partial = staging_folder(out) / out.name  # where the CSV grows while the run goes
        if partial.is_file() and partial.read_text().count("\n") > rows_before:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    return proc.returncode, stderr, out


@pytest.mark.slow
def test_ctrl_c_leaves_a_complete_csv(fmus, tmp_path):
    """x' = -0.5 x: every saved row is complete and on the closed form."""
    loop = System("Loop", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])],
                  [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                  {"base": {"int.x0": 1.0, "g.k": -0.5}})
    code, stderr, out = interrupt_cli(write_ssp(loop, tmp_path / "Loop.ssp"), tmp_path, 1e4, 3000)
    assert code == 130 and "interrupted" in stderr and "Traceback" not in stderr
    assert last_line(out).startswith("# stopped after t = ") and last_line(out).endswith(": interrupted")
    data = read_csv(out)
    n = np.arange(len(data))
    assert len(data) > 3000
    assert np.allclose(data["time"], n * 1e-3, rtol=1e-15, atol=0)
    assert np.allclose(data["int.x"], (1 - 0.5e-3) ** n, rtol=1e-9, atol=0)


@pytest.mark.slow
def test_ctrl_c_in_the_python_closed_loop(models, tmp_path):
    """Ctrl-C while pythonfmu slaves run: a clean stop, not an FMU failure."""
    code, stderr, out = interrupt_cli(models / "ClosedLoop.ssp", tmp_path, 10.0, 1500)
    assert code == 130, stderr
    assert "fmi2" not in stderr
    data = read_csv(out)
    assert 1500 <= len(data) < 10001
    assert np.allclose(data["time"], np.arange(len(data)) * 1e-3, rtol=1e-15, atol=0)
    assert np.all(np.isfinite(data.view(np.float64)))

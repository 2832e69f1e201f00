"""The master on the FMI 3.0 Reference FMUs (modelica/Reference-FMUs), against
FMPy's simulate_fmu (issue #25, item 2).

Needs $MGSTA_REFERENCE_FMUS: a checkout of modelica/Reference-FMUs (a work
tree, or a bare git folder, whose HEAD is unpacked into a temporary folder);
skipped without it. Their FMI 3.0 Dahlquist, Feedthrough, Stair,
BouncingBall and VanDerPol are compiled here with the system compiler (no
CMake) from that checkout; nothing of theirs is kept in this repository.
"""
import io
import os
import subprocess
import tarfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from mgsta_cosim.cosim import Component, Connection, CoSimulationError, simulate
from mgsta_cosim.fmus.toolchain import compile_shared

CHECKOUT = os.environ.get("MGSTA_REFERENCE_FMUS")
pytestmark = pytest.mark.skipif(not CHECKOUT, reason="$MGSTA_REFERENCE_FMUS names no checkout "
                                                     "of modelica/Reference-FMUs")
MODELS = ("Dahlquist", "Feedthrough", "Stair", "BouncingBall", "VanDerPol")
LOOPS = ["python", "compiled"]


def _tree(folder: Path) -> Path:
    """The checkout's files: the folder itself, or a bare git folder's HEAD unpacked into `folder`."""
    given = Path(CHECKOUT)
    if (given / "include").is_dir():
        return given
    data = subprocess.run(["git", f"--git-dir={given}", "archive", "HEAD"], check=True,
                          capture_output=True, timeout=120).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(folder, filter="data")
    return folder


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """Model name -> its FMI 3.0 FMU, built from the checkout."""
    work = tmp_path_factory.mktemp("reference_fmus")
    tree = _tree(work / "tree")
    built = {}
    for name in MODELS:
        library = compile_shared(
            [tree / name / "model.c", tree / "src" / "fmi3Functions.c",
             tree / "src" / "cosimulation.c"], work / f"{name}.so",
            [tree / "include", tree / name], libs=["-lm"],
            flags=["-std=gnu11", "-DFMI_VERSION=3", "-DDISABLE_PREFIX"])
        fmu = work / f"{name}.fmu"
        with zipfile.ZipFile(fmu, "w") as z:
            z.write(tree / name / "FMI3.xml", "modelDescription.xml")
            z.write(library, f"binaries/x86_64-linux/{name}.so")
        built[name] = fmu
    return built


@pytest.mark.filterwarnings("ignore:m asked to stop")  # Stair does, at 9 s (tested below)
@pytest.mark.parametrize("loop", LOOPS)
@pytest.mark.parametrize("name,stop,step", [("Dahlquist", 10.0, 0.1), ("Stair", 10.0, 0.5),
                                            ("BouncingBall", 3.0, 0.01),
                                            ("VanDerPol", 20.0, 0.1)])
def test_the_master_gives_fmpys_results_bit_for_bit(reference, loop, name, stop, step):
    fmu = reference[name]
    ours = simulate([Component("m", fmu)], [], stop, step, loop=loop)
    fmpy = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=stop, step_size=step,
                        output_interval=step)
    assert np.array_equal(ours["time"], fmpy["time"])
    outputs = [n for n in fmpy.dtype.names if n != "time"]
    assert outputs
    for output in outputs:
        assert np.array_equal(ours[f"m.{output}"], fmpy[output].astype(float)), output


@pytest.mark.parametrize("loop", LOOPS)
def test_stair_asks_to_stop_with_terminate_simulation(reference, loop):
    with pytest.warns(UserWarning, match=r"m asked to stop at t = 9 s \(terminateSimulation\)"):
        r = simulate([Component("m", reference["Stair"])], [], 10.0, 0.5, loop=loop)
    assert r["time"][-1] == 9.0 and np.array_equal(r["m.counter"], np.floor(r["time"]) + 1)


@pytest.mark.parametrize("loop", LOOPS)
def test_feedthrough_passes_float64_int32_and_boolean_and_ignores_the_other_types(reference,
                                                                                 loop):
    comps = [Component("d", reference["Dahlquist"]),
             Component("f", reference["Feedthrough"], {"Int32_input": 5, "Boolean_input": 1})]
    conns = [Connection("d.x", "f.Float64_continuous_input")]
    r = simulate(comps, conns, 2.0, 0.1, loop=loop)
    assert np.array_equal(r["f.Float64_continuous_output"], r["d.x"])  # Gauss-Seidel: same t_k
    assert np.all(r["f.Int32_output"] == 5) and np.all(r["f.Boolean_output"] == 1)
    assert not [n for n in r.dtype.names if "Float32" in n or "Int8" in n or "String" in n]
    with pytest.raises(CoSimulationError) as info:
        simulate([Component("f", reference["Feedthrough"], {"Float32_continuous_input": 1.0})],
                 [], 1.0, 0.5, loop=loop)
    assert str(info.value) == ("f.Float32_continuous_input is Float32: only Real, Integer, "
                               "Boolean values can be set")

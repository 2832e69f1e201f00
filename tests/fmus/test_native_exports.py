"""The native FMUs export only the fmi2* functions (-fvisibility=hidden):
their dynamic symbol tables hold nothing else, and two or more of them
loaded with RTLD_GLOBAL into one process (as LD_PRELOAD or a host that
loads globally does) still run the closed loop exactly as a clean process
does, since none of them resolves its own model functions to another's."""
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from hosts.c_host import ENV
from mgsta_cosim.fmus import NATIVE_FMUS

NAMES = [spec.name for spec in NATIVE_FMUS]
RUN = """
import ctypes, sys
import numpy as np
from mgsta_cosim.cosim import simulate_system
for path in sys.argv[3:]:
    ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
data = simulate_system(sys.argv[1], stop_time=1.0, step=1e-3)
np.save(sys.argv[2], np.stack([data[n] for n in data.dtype.names], axis=1))
"""


def dynamic_exports(library: Path) -> list[str]:
    """The defined dynamic symbols (functions and objects) of an ELF shared library."""
    out = subprocess.run(["nm", "-D", "--defined-only", str(library)], check=True,
                         capture_output=True, text=True).stdout
    return sorted(line.split()[-1] for line in out.splitlines()
                  if line.split()[-2] in ("T", "D", "B", "R", "W", "V", "i"))


def linux_binary(models: Path, name: str, folder: Path) -> Path:
    with zipfile.ZipFile(models / f"{name}.fmu") as z:
        z.extract(f"binaries/linux64/{name}.so", folder)
    return folder / "binaries" / "linux64" / f"{name}.so"


@pytest.mark.parametrize("name", NAMES)
def test_only_fmi2_functions_are_exported(models, tmp_path, name):
    exports = dynamic_exports(linux_binary(models, name, tmp_path))
    assert "fmi2DoStep" in exports and "fmi2Instantiate" in exports
    assert [s for s in exports if not s.startswith("fmi2")] == []


def closed_loop(models: Path, out: Path, preload: list[Path]) -> np.ndarray:
    run = subprocess.run([sys.executable, "-c", RUN, str(models / "ClosedLoopNative.ssp"),
                          str(out), *map(str, preload)], capture_output=True, text=True, env=ENV)
    assert run.returncode == 0, run.stderr[-2000:]
    return np.load(out)


def test_native_fmus_loaded_globally_in_one_process_run_the_closed_loop(models, tmp_path):
    preload = [linux_binary(models, name, tmp_path / name) for name in NAMES]
    clean = closed_loop(models, tmp_path / "clean.npy", [])
    both = closed_loop(models, tmp_path / "global.npy", preload)
    assert clean.shape[0] == 1001 and np.ptp(clean, axis=0).max() > 0.1
    assert np.array_equal(both, clean)

"""Loading the ecos co-simulation engine (PyPI `ecospy`) without system
packages, for the comparisons in tests and benchmarks.

ecos links against libtbb.so.12. The PyPI `tbb` wheel (in the test extra)
installs it under the environment's lib/ folder, where the dynamic loader
does not look: `load_ecospy` loads it first, and `ecos_environment` gives
a child process (the `ecos` command-line tool) that folder on
LD_LIBRARY_PATH. Outside these helpers: `export
LD_LIBRARY_PATH="$VIRTUAL_ENV/lib"` before importing ecospy or running ecos.
"""
from __future__ import annotations

import ctypes
import importlib
import importlib.util
import os
import shutil
import site
import stat
import sys
import zipfile
from pathlib import Path

__all__ = ["tbb_library", "load_ecospy", "ecos_environment", "ecos_executable", "variant_folder"]

TBB = "libtbb.so.12"


def tbb_library() -> Path | None:
    """The libtbb.so.12 of the `tbb` wheel in this Python's environment
    (its prefix's, base prefix's or user base's lib/), or None."""
    for prefix in (sys.prefix, sys.base_prefix, site.getuserbase()):
        candidate = Path(prefix) / "lib" / TBB
        if candidate.is_file():
            return candidate
    return None


def load_ecospy():
    """Import ecospy after loading libtbb.so.12 (if the wheel has it).
    Returns the module; raises ImportError (or OSError) with the reason
    when the engine cannot load."""
    library = tbb_library()
    if library is not None:
        ctypes.CDLL(str(library), mode=ctypes.RTLD_GLOBAL)
    return importlib.import_module("ecospy")


def ecos_environment(environ=None) -> dict:
    """`environ` (default: os.environ) for running the ecos tool: the tbb
    wheel's lib/ folder first on LD_LIBRARY_PATH, no LD_PRELOAD."""
    env = {k: v for k, v in (os.environ if environ is None else environ).items()
           if k != "LD_PRELOAD"}
    library = tbb_library()
    if library is not None:
        env["LD_LIBRARY_PATH"] = os.pathsep.join(
            p for p in (str(library.parent), env.get("LD_LIBRARY_PATH", "")) if p)
    return env


def ecos_executable(folder: Path) -> Path | None:
    """A runnable copy, in `folder`, of the `ecos` tool ecospy ships (the
    wheel may install it without the run bit); None without ecospy."""
    spec = importlib.util.find_spec("ecospy")
    if spec is None:
        return None
    shipped = Path(spec.submodule_search_locations[0]) / "binaries" / "ecos"
    exe = Path(folder) / "ecos"
    shutil.copy2(shipped, exe)
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return exe


def variant_folder(ssp: Path, variant: str, folder: Path) -> Path:
    """The SSP archive `ssp` unpacked into `folder` with its variant
    `variant`.ssd as SystemStructure.ssd (ecos reads SystemStructure.ssd
    only); "paper", the default, unpacks it as it is. Returns `folder`."""
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    if variant != "paper":
        shutil.copy2(Path(folder) / f"{variant}.ssd", Path(folder) / "SystemStructure.ssd")
    return Path(folder)

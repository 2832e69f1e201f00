"""Compiling the engine's own C (the step loop) with the system compiler.

The compiler is $CC if set, else the one Python was built with, else
`cc`. A library is compiled once into a cache folder, under a name keyed
by the hash of its source and the compiler, so a changed source or
compiler gives a new library and an unchanged one is reused: the folder is
$MGSTA_COSIM_CACHE if set, else $XDG_CACHE_HOME/mgsta-cosim (default
~/.cache/mgsta-cosim).
"""
from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
import sysconfig
import tempfile
from pathlib import Path

__all__ = ["CompileError", "compiler", "cache_dir", "cached_library"]

CACHE_VARIABLE = "MGSTA_COSIM_CACHE"
"""Environment variable naming the cache folder of compiled libraries."""


class CompileError(RuntimeError):
    """A library could not be compiled (one line saying why)."""


def compiler() -> str:
    """The C compiler command: $CC, else Python's build compiler, else "cc"
    (a command line, e.g. "ccache gcc" or "gcc -pthread")."""
    return (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").strip() or "cc"


def cache_dir() -> Path:
    """The cache folder of compiled libraries (see the module's docstring)."""
    given = os.environ.get(CACHE_VARIABLE)
    if given:
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "mgsta-cosim"


def _compile(source: Path, output: Path, cc: str) -> None:
    """Compile the C file `source` into the shared library `output` with
    the compiler command `cc` (C99, -O2, linked with libm). Raises CompileError."""
    try:
        words = shlex.split(cc)
    except ValueError:
        raise CompileError(f"the compiler command {cc!r} is not a valid command line") from None
    cmd = [*words, "-shared", "-fPIC", "-O2", "-std=c99", "-D_POSIX_C_SOURCE=199309L",
           "-o", str(output), str(source), "-lm"]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except (FileNotFoundError, PermissionError):
        raise CompileError(f"no C compiler found ({cc}): install gcc or set CC") from None
    except subprocess.CalledProcessError as exc:
        last = (exc.stderr.strip().splitlines() or ["no message"])[-1]
        raise CompileError(f"compiling {source.name} with {cc} failed ({last})") from None


def cached_library(source: Path) -> Path:
    """The shared library compiled from the C file `source`, from the cache
    folder (compiled there first if it is not yet; written under a temporary
    name and renamed, so parallel runs never see half a library).

    Parameters: source, the C file.
    Returns: the library's path. Raises CompileError (no compiler, a failed
    compile, a cache folder that cannot be written).
    """
    cc = compiler()
    key = hashlib.sha256(source.read_bytes() + b"\0" + cc.encode()).hexdigest()[:16]
    folder = cache_dir()
    library = folder / f"{source.stem}-{key}.so"
    if library.is_file():
        return library
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, partial = tempfile.mkstemp(suffix=".so", prefix=f".{source.stem}-", dir=folder)
        os.close(handle)
    except OSError as exc:
        raise CompileError(f"cannot write the cache folder {folder} ({exc.strerror})") from None
    try:
        _compile(source, Path(partial), cc)
        os.replace(partial, library)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)
    return library

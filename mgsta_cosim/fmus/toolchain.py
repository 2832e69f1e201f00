"""The C toolchain the FMU builds use: the system compiler and FMI headers."""
from __future__ import annotations

import subprocess
import sysconfig
from importlib import resources
from pathlib import Path

__all__ = ["BuildError", "compile_shared", "fmi_headers", "source_dir"]


class BuildError(RuntimeError):
    """An FMU could not be built."""


def source_dir() -> Path:
    """Folder of the FMU sources (fmu_sources/: slave scripts, C sources):
    the one beside the imported package in a source tree (so that a
    checkout on PYTHONPATH builds its own sources even while another one
    is installed editable), else the installed package's."""
    checkout = Path(__file__).resolve().parents[2] / "fmu_sources"
    if (checkout / "__init__.py").is_file():
        return checkout
    return Path(str(resources.files("mgsta_cosim.fmus.sources")))


def fmi_headers() -> Path:
    """The folder of the FMI 2.0 C headers that ship with fmpy."""
    import fmpy  # only here: a build needs it, the command line's start does not
    return Path(fmpy.__file__).with_name("c-code")


def compile_shared(sources: list[Path], output: Path, includes: list[Path] = (), libs=()) -> Path:
    """Compile C `sources` into the shared library `output` with the system
    C compiler (ISO C99, -O2, -ffp-contract=off: no fused multiply-add, so
    the native twins round every operation as the Python equations do);
    `includes` are include folders, `libs` extra
    linker arguments (e.g. "-lm"). Returns `output`; raises BuildError
    when no compiler is found or compiling fails."""
    cc = sysconfig.get_config_var("CC") or "cc"
    cmd = [cc.split()[0], "-shared", "-fPIC", "-O2", "-std=c99", "-ffp-contract=off", "-Wall",
           *[f"-I{i}" for i in includes], "-o", str(output), *map(str, sources), *libs]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError as exc:
        raise BuildError(f"no C compiler found ({cmd[0]}): install gcc") from exc
    except subprocess.CalledProcessError as exc:
        raise BuildError(f"compiling {output.name} failed:\n{exc.stderr.strip()}") from exc
    return output

"""The C toolchain the FMU builds use: the system compiler and FMI headers."""
from __future__ import annotations

import shlex
import subprocess
from importlib import resources
from pathlib import Path

from ..cosim.compiler import TIMEOUT_VARIABLE, CompileError, compile_timeout, compiler, run_compiler

__all__ = ["BuildError", "compile_shared", "fmi_headers", "prefix_maps", "run_tool", "source_dir"]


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


def prefix_maps(sources: list[Path], output: Path, includes: list[Path] = ()) -> list[str]:
    """The -ffile-prefix-map flags that write every folder of a compile and
    the current folder as "." in the binary (__FILE__, debug and file
    names), so that no build path is in it and a build in another folder
    gives the same bytes.

    Parameters
    ----------
    sources : the C files
    output : the binary written
    includes : the include folders

    Returns
    -------
    one flag per folder, the longest last (gcc and clang use the last that
    matches: a folder inside another is mapped whole)
    """
    folders = {Path(p).resolve().parent for p in [*sources, output]} | \
        {Path(i).resolve() for i in includes} | {Path.cwd().resolve()}   # zig cc writes the cwd
    folders.discard(Path(Path.cwd().anchor))   # not "/": every absolute path would change
    return [f"-ffile-prefix-map={folder}=." for folder in
            sorted(folders, key=lambda f: (len(str(f)), str(f)))]


def compile_shared(sources: list[Path], output: Path, includes: list[Path] = (), libs=(),
                   flags=()) -> Path:
    """Compile C `sources` into the shared library `output`.

    The C compiler is the engine's step loop's (cosim.compiler.compiler: $CC,
    else Python's build compiler); ISO C99, -O2, -ffp-contract=off: no fused
    multiply-add, so the native twins round every operation as the Python
    equations do; prefix_maps: no build path in the binary. It is stopped
    after $MGSTA_COSIM_CC_TIMEOUT s (default 120).

    Parameters
    ----------
    sources : the C files
    output : the shared library written
    includes : include folders
    libs : extra linker arguments, e.g. "-lm"
    flags : extra compiler arguments, e.g. "-fvisibility=hidden"

    Returns
    -------
    `output`

    Raises
    ------
    BuildError
        when no compiler is found, compiling fails or takes too long
    """
    cc = compiler()
    try:
        words, timeout = shlex.split(cc), compile_timeout()
    except ValueError:
        raise BuildError(f"the compiler command {cc!r} is not a valid command line") from None
    except CompileError as exc:
        raise BuildError(str(exc)) from None
    cmd = [*words, "-shared", "-fPIC", "-O2", "-std=c99", "-ffp-contract=off", "-Wall",
           *prefix_maps(sources, output, includes), *flags, *[f"-I{i}" for i in includes],
           "-o", str(output), *map(str, sources), *libs]
    run_tool(cmd, output.name, cc, timeout)
    return output


def run_tool(cmd: list[str], target: str, label: str, timeout: float | None = None) -> str:
    """Run the compiler command `cmd` that writes `target`.

    Parameters
    ----------
    cmd : the command line
    target : the file it writes, for the messages
    label : the compiler's name, for the messages
    timeout : seconds before it is stopped (None: $MGSTA_COSIM_CC_TIMEOUT, default 120)

    Returns
    -------
    `target`

    Raises
    ------
    BuildError
        when the compiler is not found, fails or takes too long
    """
    try:
        timeout = compile_timeout() if timeout is None else timeout
    except CompileError as exc:
        raise BuildError(str(exc)) from None
    try:
        status, err = run_compiler(cmd, timeout)
    except OSError as exc:
        raise BuildError(f"no C compiler found ({label}): install gcc or set CC") from exc
    except subprocess.TimeoutExpired:
        raise BuildError(f"compiling {target} with {label} took longer than {timeout:g} s "
                         f"(${TIMEOUT_VARIABLE})") from None
    if status != 0:
        raise BuildError(f"compiling {target} failed:\n{err.strip()}")
    return target

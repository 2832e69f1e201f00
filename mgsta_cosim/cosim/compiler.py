"""Compiling the engine's own C and C++ (step loop, CSV float text) with the system compiler.

The compiler is $CC if set, else the one Python was built with, else
`cc`; a compile taking longer than $MGSTA_COSIM_CC_TIMEOUT seconds
(default 120) is stopped and fails. A library is compiled once into a
cache folder, under a name keyed by the hash of its source and the
compiler, so a changed source or compiler gives a new library and an
unchanged one is reused: the folder is $MGSTA_COSIM_CACHE if set, else
$XDG_CACHE_HOME/mgsta-cosim (default ~/.cache/mgsta-cosim).

What is loaded is checked: the folder must be private (created with mode
0700; an existing one must belong to the current user and be writable by
no one else, else it is refused), and a library is used only when its
SHA-256 digest is the one written beside it (`<library>.sha256`) when it
was compiled; any other file at its name (planted, truncated, damaged) is
compiled again under a temporary name and renamed over it.
"""
from __future__ import annotations

import hashlib
import math
import os
import shlex
import signal
import stat
import subprocess
import sysconfig
import tempfile
from pathlib import Path

__all__ = ["CompileError", "compiler", "compile_timeout", "run_compiler", "cache_dir",
           "cached_library"]

CACHE_VARIABLE = "MGSTA_COSIM_CACHE"
"""Environment variable naming the cache folder of compiled libraries."""
TIMEOUT_VARIABLE = "MGSTA_COSIM_CC_TIMEOUT"
"""Environment variable: the seconds a compile may take (default TIMEOUT)."""
TIMEOUT = 120.0
"""Seconds a compile may take unless $MGSTA_COSIM_CC_TIMEOUT says otherwise."""


class CompileError(RuntimeError):
    """A library could not be compiled (one line saying why)."""


def compiler() -> str:
    """The C compiler command: $CC, else Python's build compiler, else "cc"
    (a command line, e.g. "ccache gcc" or "gcc -pthread")."""
    return (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").strip() or "cc"


def compile_timeout() -> float:
    """The seconds a compile may take: $MGSTA_COSIM_CC_TIMEOUT, else TIMEOUT.

    Raises
    ------
    CompileError
        for a value that is not a positive number
    """
    given = os.environ.get(TIMEOUT_VARIABLE, "").strip()
    if not given:
        return TIMEOUT
    try:
        seconds = float(given)
    except ValueError:
        seconds = math.nan
    if not (seconds > 0 and math.isfinite(seconds)):
        raise CompileError(f"${TIMEOUT_VARIABLE} = {given!r} is not a positive number of seconds")
    return seconds


def run_compiler(cmd: list[str], timeout: float) -> tuple[int, str]:
    """Run the compile command `cmd` in a process group of its own.

    It is killed with everything it started after `timeout` s.

    Parameters
    ----------
    cmd : the command, as words
    timeout : s

    Returns
    -------
    (exit status, standard error)

    Raises
    ------
    OSError
        when it cannot start
    subprocess.TimeoutExpired
        when it took too long
    """
    with subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, start_new_session=True) as proc:
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            raise
    return proc.returncode, err


def cache_dir() -> Path:
    """The cache folder of compiled libraries (see the module's docstring)."""
    given = os.environ.get(CACHE_VARIABLE)
    if given:
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "mgsta-cosim"


def _compile(source: Path, output: Path, cc: str) -> None:
    """Compile `source` into the shared library `output` (-O2, linked with libm).

    A .cpp file is compiled as C++17 and linked with libstdc++, any other as C99.

    Parameters
    ----------
    source : the C or C++ file
    output : the shared library written
    cc : the compiler command

    Raises
    ------
    CompileError
    """
    try:
        words = shlex.split(cc)
    except ValueError:
        raise CompileError(f"the compiler command {cc!r} is not a valid command line") from None
    if source.suffix == ".cpp":  # C++17, linked with its library
        language, libraries = ["-std=c++17"], ["-lstdc++", "-lm"]
    else:
        language, libraries = ["-std=c99", "-D_POSIX_C_SOURCE=199309L"], ["-lm"]
    cmd = [*words, "-shared", "-fPIC", "-O2", *language, "-o", str(output), str(source),
           *libraries]
    timeout = compile_timeout()
    try:
        status, err = run_compiler(cmd, timeout)
    except OSError:
        raise CompileError(f"no C compiler found ({cc}): install gcc or set CC") from None
    except subprocess.TimeoutExpired:
        raise CompileError(f"compiling {source.name} with {cc} took longer than {timeout:g} s "
                           f"(${TIMEOUT_VARIABLE})") from None
    if status != 0:
        last = (err.strip().splitlines() or ["no message"])[-1]
        raise CompileError(f"compiling {source.name} with {cc} failed ({last})")


def _private_folder(folder: Path) -> None:
    """Create `folder` with mode 0700, or check that an existing one belongs
    to the current user and that no one else can write into it. Raises
    CompileError."""
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        folder.mkdir(mode=0o700, exist_ok=True)
        info = folder.stat()
    except OSError as exc:
        raise CompileError(f"cannot write the cache folder {folder} ({exc.strerror})") from None
    if not stat.S_ISDIR(info.st_mode):
        raise CompileError(f"cannot write the cache folder {folder} (not a folder)")
    if info.st_uid != os.geteuid() or info.st_mode & 0o022:
        raise CompileError(f"the cache folder {folder} is not private (owner uid {info.st_uid}, "
                           f"mode {info.st_mode & 0o777:o}): make it yours with mode 700 or "
                           f"set ${CACHE_VARIABLE}")


def _digest(path: Path) -> str:
    """The SHA-256 digest of the file `path` (hex); "" if it cannot be read."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return ""


def _sidecar(library: Path) -> Path:
    """The file holding the digest `library` had when it was compiled."""
    return library.with_name(library.name + ".sha256")


def _verified(library: Path) -> bool:
    """Whether `library` is a regular file with the digest recorded for it."""
    try:
        recorded = _sidecar(library).read_text().strip()
    except (OSError, UnicodeDecodeError):
        return False
    return library.is_file() and not library.is_symlink() and recorded == _digest(library)


def _write_atomically(folder: Path, target: Path, prefix: str, write) -> None:
    """Create a temporary file in `folder`, `write(path)` into it, rename it to `target`.

    The temporary file is removed whatever happens.

    Parameters
    ----------
    folder : the folder of the temporary file
    target : the file it is renamed to
    prefix : the temporary file's name prefix
    write : write(path) writes the content

    Raises
    ------
    CompileError
        when the folder cannot be written
    """
    try:
        handle, partial = tempfile.mkstemp(prefix=prefix, dir=folder)
        os.close(handle)
    except OSError as exc:
        raise CompileError(f"cannot write the cache folder {folder} ({exc.strerror})") from None
    try:
        write(Path(partial))
        os.replace(partial, target)
    except OSError as exc:
        raise CompileError(f"cannot write the cache folder {folder} ({exc.strerror})") from None
    finally:
        if os.path.exists(partial):
            os.unlink(partial)


def cached_library(source: Path) -> Path:
    """The shared library compiled from the C or C++ file `source`, from the private cache folder.

    Its digest is checked; it is compiled there first if it is not yet or fails
    the check (written under a temporary name and renamed, so parallel runs
    never see half a library).

    Parameters
    ----------
    source : the C or C++ file

    Returns
    -------
    the library's path

    Raises
    ------
    CompileError
        no compiler, a failed or too long compile, a cache folder that cannot
        be written or is not private
    """
    cc = compiler()
    key = hashlib.sha256(source.read_bytes() + b"\0" + cc.encode()).hexdigest()[:16]
    folder = cache_dir()
    library = folder / f"{source.stem}-{key}.so"
    _private_folder(folder)
    if _verified(library):
        return library
    prefix = f".{source.stem}-"
    _write_atomically(folder, library, prefix, lambda partial: _compile(source, partial, cc))
    _write_atomically(folder, _sidecar(library), prefix,
                      lambda partial: partial.write_text(_digest(library)))
    return library

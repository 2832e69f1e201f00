"""The platforms a native FMU ships binaries for, and their cross-compiler.

FMI 2.0 names three 64-bit platform folders: win64, linux64, darwin64.
darwin64 holds one universal ("fat") Mach-O dylib with an x86_64 and an
arm64 slice, as FMI 2.0 allows (the standard has no separate arm64 macOS
folder; macOS loads the slice of its CPU). Linux on aarch64 has no FMI 2.0
name: its binary goes into aarch64-linux, the FMI 3.0 platform tuple (FMPy
0.3 looks in linux64 for an FMI 2.0 FMU on an aarch64 machine). This machine's platform is compiled
with the system C compiler (toolchain.compile_shared); every other one with
zig's clang (the PyPI `ziglang` wheel, `python -m ziglang cc`), which
brings the C libraries and linkers of all of them.
"""
from __future__ import annotations

import importlib.util
import platform as _platform
import struct
import sys
from dataclasses import dataclass
from pathlib import Path

from .toolchain import BuildError, prefix_maps, run_tool

__all__ = ["Platform", "PLATFORMS", "RELEASE", "host_platform", "parse_platforms",
           "zig_command", "cross_compile", "fat_macho"]


@dataclass(frozen=True)
class Platform:
    """A binaries/ folder: its name, the binary's file extension and the zig
    targets compiled into it (two: a universal Mach-O)."""
    folder: str
    extension: str
    targets: tuple[str, ...]


PLATFORMS = {p.folder: p for p in (
    Platform("linux64", ".so", ("x86_64-linux-gnu.2.17",)),
    Platform("aarch64-linux", ".so", ("aarch64-linux-gnu.2.17",)),
    Platform("win64", ".dll", ("x86_64-windows-gnu",)),
    Platform("darwin64", ".dylib", ("x86_64-macos.11.0", "aarch64-macos.11.0")),
)}
"""Every platform the build can write, by folder name."""
RELEASE = tuple(PLATFORMS)
"""The release set, `--platforms all`."""


def host_platform() -> str:
    """The folder name of this machine's platform.

    Raises
    ------
    BuildError
        on a machine none of PLATFORMS describes
    """
    machine = _platform.machine().lower()
    system = sys.platform
    if system.startswith("linux") and machine in ("x86_64", "amd64"):
        return "linux64"
    if system.startswith("linux") and machine in ("aarch64", "arm64"):
        return "aarch64-linux"
    if system == "darwin":
        return "darwin64"
    if system == "win32" and machine in ("x86_64", "amd64"):
        return "win64"
    raise BuildError(f"no native FMU platform for {system} on {machine}")


def parse_platforms(text: str | None) -> tuple[str, ...]:
    """The platforms of a `--platforms` value, in its order.

    Parameters
    ----------
    text : comma-separated folder names, "all" (RELEASE) or "host"; None or
        "" is this machine's

    Raises
    ------
    BuildError
        for an unknown name
    """
    if not text:
        return (host_platform(),)
    chosen = []
    for word in (w.strip() for w in text.split(",")):
        names = RELEASE if word == "all" else (host_platform(),) if word == "host" else (word,)
        for name in names:
            if name not in PLATFORMS:
                raise BuildError(f"unknown platform {name!r}; choose from "
                                 f"{', '.join(RELEASE)}, all or host")
            if name not in chosen:
                chosen.append(name)
    return tuple(chosen)


def zig_command() -> list[str]:
    """The zig C compiler's command line, [python, -m, ziglang, cc].

    Raises
    ------
    BuildError
        when the ziglang package is not installed (and says how to get it)
    """
    if importlib.util.find_spec("ziglang") is None:
        raise BuildError("cross-compiling needs zig: pip install ziglang "
                         "(or pip install 'mgsta-cosim[cross]')")
    return [sys.executable, "-m", "ziglang", "cc"]


def _zig_folder() -> Path:
    """The folder of the ziglang package (its C library headers, whose paths
    zig writes into a binary unless prefix_maps maps them)."""
    return Path(importlib.util.find_spec("ziglang").origin).resolve().parent


def _zig_compile(target: str, sources: list[Path], output: Path, includes: list[Path],
                 flags) -> Path:
    """Compile for one zig target.

    Parameters
    ----------
    target : the zig target, e.g. x86_64-windows-gnu
    sources, output, includes, flags : as for cross_compile
    """
    libs = ["-lm"] if "linux" in target else []
    if "macos" in target:  # its identity where it lies, not the build folder's path
        libs.append(f"-Wl,-install_name,@rpath/{output.name}")
    cmd = [*zig_command(), "-target", target, "-shared", "-fPIC", "-O2", "-std=c99",
           "-ffp-contract=off", "-Wall", *prefix_maps(sources, output, [*includes, _zig_folder()]),
           *flags,
           *[f"-I{i}" for i in includes],
           "-o", str(output), *map(str, sources), *libs]
    run_tool(cmd, output.name, "zig cc", ZIG_TIMEOUT)
    return output


def cross_compile(name: str, sources: list[Path], output: Path, includes: list[Path] = (),
                  flags=()) -> Path:
    """Compile C `sources` with zig into the binary `output` for platform `name`.

    The flags are toolchain.compile_shared's (-lm on Linux only, the same
    prefix_maps); darwin64's
    two slices are joined by fat_macho.

    Parameters
    ----------
    name : a PLATFORMS folder
    sources, output, includes, flags : as for toolchain.compile_shared

    Raises
    ------
    BuildError
        when zig is missing, compiling fails or takes longer than ZIG_TIMEOUT
    """
    targets = PLATFORMS[name].targets
    if len(targets) == 1:
        return _zig_compile(targets[0], sources, output, includes, flags)
    slices = []
    for target in targets:
        (output.parent / target).mkdir(exist_ok=True)
        slices.append(_zig_compile(target, sources, output.parent / target / output.name,
                                   includes, flags))
    return fat_macho(slices, output)


ZIG_TIMEOUT = 900.0
"""Seconds a zig compile may take: its first one for a target also builds
that target's C library into zig's cache."""
FAT_MAGIC = 0xCAFEBABE
FAT_ALIGN = 14  # 2**14: the page size of arm64 macOS


def fat_macho(slices: list[Path], output: Path) -> Path:
    """Write the universal Mach-O `output` holding the thin Mach-O files `slices`.

    Parameters
    ----------
    slices : 64-bit little-endian Mach-O files, one per CPU type
    output : the universal file written

    Returns
    -------
    `output`
    """
    blobs = [path.read_bytes() for path in slices]
    header = struct.pack(">II", FAT_MAGIC, len(blobs))
    offset, entries, body = 1 << FAT_ALIGN, [], b""
    for blob in blobs:
        if blob[:4] != b"\xcf\xfa\xed\xfe":
            raise BuildError(f"not a 64-bit Mach-O file: {slices[len(entries)]}")
        cputype, subtype = struct.unpack("<iI", blob[4:12])
        entries.append(struct.pack(">iIIII", cputype, subtype & 0x00FFFFFF, offset, len(blob),
                                   FAT_ALIGN))
        padded = blob + b"\0" * (-len(blob) % (1 << FAT_ALIGN))
        body += padded
        offset += len(padded)
    head = header + b"".join(entries)
    output.write_bytes(head + b"\0" * ((1 << FAT_ALIGN) - len(head)) + body)
    return output

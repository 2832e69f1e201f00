"""A native FMU in hosts without Python in the process: the minimal C host
(fmi2_host.c beside this file), its shipped sources/ recompiled on their
own, and the scenario file of the ecos command-line tool. Shared by the
tests of the native controller and of the native plant and reference."""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from mgsta_cosim.fmus.platforms import zig_command
from mgsta_cosim.fmus.toolchain import compile_shared, fmi_headers

HOST = Path(__file__).with_name("fmi2_host.c")
LOOP_HOST = Path(__file__).with_name("loop_host.c")
"""The C host of a closed loop of several FMUs."""
LOOP3_HOST = Path(__file__).with_name("loop3_host.c")
"""The C host of a closed loop of several FMI 3.0 FMUs (arrays)."""
ENV = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
"""The environment of a host without Python preloaded."""


def build_host(folder: Path, source: Path = HOST) -> Path:
    """Compile the C host `source` (default HOST) into `folder`; returns the executable."""
    exe = folder / source.stem
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", f"-I{fmi_headers()}", "-o", str(exe),
                    str(source), "-ldl"], check=True, capture_output=True, text=True)
    return exe


CROSS_TARGETS = {"win64": ("x86_64-windows-gnu", "fmi2_host.exe"),
                 "aarch64-linux": ("aarch64-linux-gnu.2.17", "fmi2_host")}
"""The zig target and executable name of the C host on each emulated platform."""


def build_cross_host(folder: Path, platform: str, source: Path = HOST) -> Path:
    """Compile the C host `source` (default HOST) with zig for `platform` (a
    CROSS_TARGETS key) into `folder`."""
    target, name = CROSS_TARGETS[platform]
    exe = folder / name.replace("fmi2_host", source.stem)
    libs = ["-ldl"] if "linux" in target else []
    subprocess.run([*zig_command(), "-target", target, "-std=c99", "-O2", "-Wall",
                    f"-I{fmi_headers()}", "-o", str(exe), str(source), *libs],
                   check=True, capture_output=True, text=True)
    return exe


def extract_fmu(fmu: Path, folder: Path) -> tuple[str, dict]:
    """Unzip `fmu` into `folder`; returns (GUID, {name: value reference})."""
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    md = read_model_description(str(fmu))
    return md.guid, {v.name: v.valueReference for v in md.modelVariables}


def _rows(args: list[str], steps: int, h: float, env) -> np.ndarray:
    """The columns after t of the CSV a host run `args` prints, its t checked."""
    out = subprocess.run(args, capture_output=True, text=True, env=env or ENV)
    assert out.returncode == 0, out.stderr
    rows = np.array([[float(x) for x in line.split(",")] for line in out.stdout.splitlines()
                     if line.strip()])
    assert np.array_equal(rows[:, 0], np.arange(steps + 1) * h)
    return rows[:, 1:]


def run_host(exe: Path, folder: Path, model: str, guid: str, vr: dict, values: dict,
             outputs: list[str], steps: int, h: float, runner=(), env=None) -> np.ndarray:
    """The host's rows of `outputs` at t_0 ... t_steps (step h, s) of the
    unzipped FMU in `folder` with `values` set (ints as Integers); `runner`
    the emulator's words before the host (e.g. wine), `env` its environment
    (default ENV), `folder` a string as the emulated host names it."""
    settings = [f"i{vr[k]}={v}" if isinstance(v, int) else f"{vr[k]}={v!r}"
                for k, v in values.items()]
    args = [*runner, str(exe), str(folder), model, guid, str(steps), repr(h),
            ",".join(str(vr[n]) for n in outputs), *settings]
    return _rows(args, steps, h, env)


def run_loop(exe: Path, fmus: list[tuple], links: list[tuple], outputs: list[tuple],
             steps: int, h: float, runner=(), env=None) -> np.ndarray:
    """The loop host's rows of `outputs` at t_0 ... t_steps (step h, s).

    Parameters
    ----------
    exe : the loop host (LOOP_HOST or LOOP3_HOST compiled)
    fmus : (folder as the host names it, model identifier, GUID, {name: value
        reference}) of each unzipped FMU, in stepping order (LOOP3_HOST:
        {name: "vr:n"}, an array's reference and size)
    links : ((a, output name), (b, input name)) copied in this order at each point
    outputs : (a, name) of each printed column; a, b index `fmus`
    steps, h : N and the step (s)
    runner, env : as for run_host
    """
    def port(p):
        return f"{p[0]}.{fmus[p[0]][3][p[1]]}"
    args = [*runner, str(exe), str(steps), repr(h), str(len(fmus))]
    for folder, model, guid, _ in fmus:
        args += [str(folder), model, guid]
    args += [",".join(f"{port(a)}>{port(b)}" for a, b in links), ",".join(map(port, outputs))]
    return _rows(args, steps, h, env)


def recompile_shipped(folder: Path, rebuilt: Path, model: str) -> Path:
    """A copy of the unzipped FMU in `folder` at `rebuilt` whose binary is
    compiled from its sources/ alone (their own FMI headers, -Werror)."""
    shutil.copytree(folder, rebuilt)
    sources = folder / "sources"
    binary = rebuilt / "binaries" / "linux64" / f"{model}.so"
    binary.unlink()
    subprocess.run(["gcc", "-shared", "-fPIC", "-std=c99", "-O2", "-ffp-contract=off", "-Wall",
                    "-Werror", f"-I{sources}", "-o", str(binary), *map(str, sorted(sources.glob("*.c"))), "-lm"],
                   check=True, capture_output=True, text=True, cwd=rebuilt.parent)
    assert binary.is_file()
    return rebuilt


def model_library(fmu: Path, folder: Path) -> ctypes.CDLL:
    """The model functions of native `fmu` to call directly (robot_constants, ...).

    Its shipped binary exports only fmi2*, so its sources/ are compiled here
    into `folder` with the build's flags but the default visibility: the same
    code, every function exported.
    """
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    sources = folder / "sources"
    library = compile_shared(sorted(sources.glob("*.c")), folder / f"{fmu.stem}-model.so",
                             [sources], ["-lm"])
    return ctypes.CDLL(str(library))


def scenario_xml(values: dict) -> str:
    """An ecos scenario setting `values` (Reals of `instance`) at t = 0."""
    actions = "\n".join(f'    <ecos:variable id="instance::{k}"><ecos:real value="{v!r}"/></ecos:variable>'
                        for k, v in values.items())
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ecos:Scenario xmlns:ecos='
            '"http://github.com/Ecos-platform/libecos/resources/schema/ScenarioConfig">\n'
            f'  <ecos:action t="0">\n{actions}\n  </ecos:action>\n</ecos:Scenario>\n')

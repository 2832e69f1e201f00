"""A native FMU in hosts without Python in the process: the minimal C host
(fmi2_host.c beside this file), its shipped sources/ recompiled on their
own, and the scenario file of the ecos command-line tool. Shared by the
tests of the native controller and of the native plant and reference."""
from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from mgsta_cosim.fmus.platforms import zig_command
from mgsta_cosim.fmus.toolchain import fmi_headers

HOST = Path(__file__).with_name("fmi2_host.c")
ENV = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
"""The environment of a host without Python preloaded."""


def build_host(folder: Path) -> Path:
    """Compile the C host into `folder`; returns the executable."""
    exe = folder / "fmi2_host"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", f"-I{fmi_headers()}", "-o", str(exe),
                    str(HOST), "-ldl"], check=True, capture_output=True, text=True)
    return exe


CROSS_TARGETS = {"win64": ("x86_64-windows-gnu", "fmi2_host.exe"),
                 "aarch64-linux": ("aarch64-linux-gnu.2.17", "fmi2_host")}
"""The zig target and executable name of the C host on each emulated platform."""


def build_cross_host(folder: Path, platform: str) -> Path:
    """Compile the C host with zig for `platform` (a CROSS_TARGETS key) into `folder`."""
    target, name = CROSS_TARGETS[platform]
    exe = folder / name
    libs = ["-ldl"] if "linux" in target else []
    subprocess.run([*zig_command(), "-target", target, "-std=c99", "-O2", "-Wall",
                    f"-I{fmi_headers()}", "-o", str(exe), str(HOST), *libs],
                   check=True, capture_output=True, text=True)
    return exe


def extract_fmu(fmu: Path, folder: Path) -> tuple[str, dict]:
    """Unzip `fmu` into `folder`; returns (GUID, {name: value reference})."""
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    md = read_model_description(str(fmu))
    return md.guid, {v.name: v.valueReference for v in md.modelVariables}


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
    out = subprocess.run(args, capture_output=True, text=True, env=env or ENV)
    assert out.returncode == 0, out.stderr
    rows = np.array([[float(x) for x in line.split(",")] for line in out.stdout.splitlines()
                     if line.strip()])
    assert np.array_equal(rows[:, 0], np.arange(steps + 1) * h)
    return rows[:, 1:]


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


def scenario_xml(values: dict) -> str:
    """An ecos scenario setting `values` (Reals of `instance`) at t = 0."""
    actions = "\n".join(f'    <ecos:variable id="instance::{k}"><ecos:real value="{v!r}"/></ecos:variable>'
                        for k, v in values.items())
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ecos:Scenario xmlns:ecos='
            '"http://github.com/Ecos-platform/libecos/resources/schema/ScenarioConfig">\n'
            f'  <ecos:action t="0">\n{actions}\n  </ecos:action>\n</ecos:Scenario>\n')

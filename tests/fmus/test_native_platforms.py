"""`--platforms all`: each native FMU with binaries for linux64,
aarch64-linux, win64 and darwin64 (one universal dylib: x86_64 and arm64),
cross-compiled by zig. The win64 DLLs run under Wine and the aarch64 ones
under qemu-user in the C host (compiled by zig for those platforms) and
print, bit for bit, what the linux64 binary (system compiler) prints in the
same host here (the plant and the reference within 4 units in the last
place of each column's largest value: their trigonometry under Windows'
C runtime);
nothing here runs the Mach-O slices, so their export
tables and load commands are checked (with lief), as are the PE and ELF
ones: only fmi2* functions are exported on every platform."""
import importlib.util
import math
import os
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from hosts.c_host import (ENV, LOOP_HOST, build_cross_host, build_host, extract_fmu, run_host,
                          run_loop)
from mgsta_cosim.cosim import simulate_system
from mgsta_cosim.cosim.describe import describe
from mgsta_cosim.fmus import NATIVE_FMUS, PYTHON_FMUS
from mgsta_cosim.fmus.native_build import binary_path, build_native
from mgsta_cosim.fmus.platforms import RELEASE

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(importlib.util.find_spec("ziglang") is None,
                                 reason="cross-compiling needs zig: pip install ziglang")]
NAMES = [spec.name for spec in NATIVE_FMUS]
MACHO_SYNTHESIZED = {"__mh_dylib_header", "___dso_handle"}
"""Symbols the Mach-O linker adds to every dylib."""
H, N = 1e-3, 400
WINE_BIT_EQUAL = {"MGSTAControllerNative"}
"""The FMUs whose win64 rows equal linux64's bit for bit; the plant's and
the reference's differ in a few rows (measured: at most 3.5e-18 = 0.008 ulp
of the column's scale, and 2.2e-16 = 1 ulp), presumably through sin/cos of
the Windows C runtime against glibc's."""
RUNS = {  # name -> (values set, outputs printed): a moving trajectory each
    "MGSTAControllerNative": ({"q[1]": 0.2, "q[3]": -0.4, "dq[2]": 0.1, "qd[1]": 1.0,
                               "qd[2]": 0.5, "dqd[3]": 0.3, "k1": 30.0, "p": 0.4},
                              [f"{v}[{i}]" for v in ("nu", "s") for i in (1, 2, 3)]),
    "OmniRobotNative": ({"nu[1]": 5.0, "nu[2]": -3.0, "nu[3]": 2.5, "nu[4]": 0.5,
                         "integrator": 2, "q0[3]": 0.2, "w_amp[1]": 0.3, "w_freq[1]": 2.0,
                         "w_phase[1]": math.pi / 3},
                        [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]),
    "ReferenceNative": ({"shape": 2, "radius": 0.9, "omega": 1.5, "center[2]": -0.5},
                        [f"{v}[{i}]" for v in ("qd", "dqd") for i in (1, 2, 3)]),
}


@pytest.fixture(scope="module")
def release(models, tmp_path_factory):
    """Folder of the native FMUs built for every platform, from the session's twins."""
    dest = tmp_path_factory.mktemp("release")
    twins = {spec.name: models / f"{spec.name}.fmu" for spec in PYTHON_FMUS}
    for spec in NATIVE_FMUS:
        build_native(spec, dest, twins[spec.twin], RELEASE)
    return dest


def binary(release: Path, name: str, platform: str) -> bytes:
    with zipfile.ZipFile(release / f"{name}.fmu") as z:
        return z.read(binary_path(platform, name))


@pytest.mark.parametrize("name", NAMES)
def test_release_fmus_hold_five_binaries(release, name):
    with zipfile.ZipFile(release / f"{name}.fmu") as z:
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
    assert binaries == sorted(binary_path(p, name) for p in RELEASE)
    fat = binary(release, name, "darwin64")
    assert fat[:4] == b"\xca\xfe\xba\xbe" and int.from_bytes(fat[4:8], "big") == 2
    assert describe(release / f"{name}.fmu")["platforms"] == sorted(RELEASE)


@pytest.mark.parametrize("name", NAMES)
def test_every_platform_exports_only_fmi2_functions(release, name):
    lief = pytest.importorskip("lief", reason="the export tables are read with lief")
    lief.logging.disable()
    for platform, machine in (("linux64", lief.ELF.ARCH.X86_64),
                              ("aarch64-linux", lief.ELF.ARCH.AARCH64)):
        elf = lief.ELF.parse(list(binary(release, name, platform)))
        assert elf.header.machine_type == machine
        exported = {s.name for s in elf.exported_symbols}
        assert "fmi2DoStep" in exported and all(s.startswith("fmi2") for s in exported), platform
        assert set(elf.libraries) <= {"libc.so.6", "libm.so.6"}
    pe = lief.PE.parse(list(binary(release, name, "win64")))
    assert pe.header.machine == lief.PE.Header.MACHINE_TYPES.AMD64
    exported = {e.name for e in pe.get_export().entries}
    assert "fmi2DoStep" in exported and all(s.startswith("fmi2") for s in exported)
    fat = lief.MachO.parse(list(binary(release, name, "darwin64")))
    assert sorted(str(m.header.cpu_type) for m in fat) == ["CPU_TYPE.ARM64", "CPU_TYPE.X86_64"]
    for macho in fat:
        assert macho.header.file_type == lief.MachO.Header.FILE_TYPE.DYLIB
        assert {s.name for s in macho.exported_symbols} - MACHO_SYNTHESIZED == {
            f"_{s}" for s in exported}   # the same fmi2* set as the DLL's
        libraries = [lib.name for lib in macho.libraries]
        assert libraries == [f"@rpath/{name}.dylib", "/usr/lib/libSystem.B.dylib"]


@pytest.fixture(scope="module")
def unpacked(release, tmp_path_factory):
    """name -> (folder, GUID, value references) of each release FMU, unzipped."""
    found = {}
    for name in NAMES:
        folder = tmp_path_factory.mktemp(name)
        found[name] = (folder, *extract_fmu(release / f"{name}.fmu", folder))
    return found


@pytest.fixture(scope="module")
def linux64_rows(unpacked, tmp_path_factory):
    """name -> the rows the linux64 binary prints in the C host here."""
    exe = build_host(tmp_path_factory.mktemp("host"))
    return {name: run_host(exe, folder, name, guid, vr, *RUNS[name], N, H)
            for name, (folder, guid, vr) in unpacked.items()}


def wine(tmp_path: Path) -> tuple[list[str], dict]:
    """The runner words and environment of Wine (a prefix in `tmp_path`), or skip."""
    found = shutil.which("wine64") or shutil.which("wine")
    if found is None:
        pytest.skip("wine is not installed (Debian: apt-get install wine wine64; .ci/run does)")
    return [found], {**ENV, "WINEPREFIX": str(tmp_path / "prefix"), "WINEDEBUG": "-all"}


def windows_path(folder: Path) -> str:
    """`folder` as Wine names it (drive Z: is /)."""
    return "Z:" + str(folder).replace("/", "\\")


@pytest.mark.parametrize("name", NAMES)
def test_win64_under_wine_prints_the_linux64_rows(unpacked, linux64_rows, tmp_path, name):
    runner, env = wine(tmp_path)
    exe = build_cross_host(tmp_path, "win64")
    folder, guid, vr = unpacked[name]
    rows = run_host(exe, windows_path(folder), name, guid, vr, *RUNS[name],
                    N, H, runner=runner, env=env)
    expected = linux64_rows[name]
    if name in WINE_BIT_EQUAL:
        assert np.array_equal(rows, expected)
    else:
        bound = 4 * np.spacing(np.abs(expected).max(axis=0))
        assert (np.abs(rows - expected) <= bound).all()
    assert np.ptp(rows, axis=0).max() > 0.05  # a trajectory, not constants


SYSROOT = Path("/usr/aarch64-linux-gnu")
"""Debian's libc6-arm64-cross: the aarch64 glibc qemu-user runs the host with."""


def qemu() -> tuple[list[str], dict]:
    """The runner words and environment of qemu-aarch64 with the aarch64 glibc, or skip."""
    found = shutil.which("qemu-aarch64")
    if found is None or not (SYSROOT / "lib" / "ld-linux-aarch64.so.1").exists():
        pytest.skip("qemu-aarch64 or the aarch64 glibc is not installed (Debian: apt-get "
                    "install qemu-user libc6-arm64-cross; .ci/run does)")
    return [found, "-L", str(SYSROOT)], {k: v for k, v in ENV.items() if not k.startswith("QEMU_")}


@pytest.mark.parametrize("name", NAMES)
def test_aarch64_under_qemu_prints_the_linux64_rows(unpacked, linux64_rows, tmp_path, name):
    runner, env = qemu()
    exe = build_cross_host(tmp_path, "aarch64-linux")
    folder, guid, vr = unpacked[name]
    rows = run_host(exe, folder, name, guid, vr, *RUNS[name], N, H, runner=runner, env=env)
    assert np.array_equal(rows, linux64_rows[name])
    assert np.ptp(rows, axis=0).max() > 0.05
    assert os.path.getsize(folder / "binaries" / "aarch64-linux" / f"{name}.so") > 0


LOOP_ORDER = ("OmniRobotNative", "MGSTAControllerNative", "ReferenceNative")
"""The closed loop's FMUs in the loop host, as ClosedLoopNative.ssp connects
them: the plant's measurements and the reference into the controller
(direct feedthrough), then the controller's nu into the plant."""
ROBOT, CONTROLLER, REFERENCE = range(3)
LINKS = [link for i in (1, 2, 3) for link in (
    ((ROBOT, f"qm[{i}]"), (CONTROLLER, f"q[{i}]")), ((ROBOT, f"dqm[{i}]"), (CONTROLLER, f"dq[{i}]")),
    ((REFERENCE, f"qd[{i}]"), (CONTROLLER, f"qd[{i}]")),
    ((REFERENCE, f"dqd[{i}]"), (CONTROLLER, f"dqd[{i}]")))] + [
    ((CONTROLLER, f"nu[{i}]"), (ROBOT, f"nu[{i}]")) for i in (1, 2, 3, 4)]
LOOP_OUTPUTS = [(ROBOT, f"q[{i}]") for i in (1, 2, 3)] + [(CONTROLLER, f"nu[{i}]")
                                                          for i in (1, 2, 3, 4)]
LOOP_N = 1000


def loop_fmus(unpacked: dict, name_folder=str) -> list[tuple]:
    """The loop host's FMU list of the unzipped FMUs, folders named by `name_folder`."""
    return [(name_folder(unpacked[n][0]), n, *unpacked[n][1:]) for n in LOOP_ORDER]


@pytest.fixture(scope="module")
def linux64_loop(unpacked, tmp_path_factory):
    """The loop host's closed-loop rows of the linux64 binaries."""
    exe = build_host(tmp_path_factory.mktemp("loop"), LOOP_HOST)
    return run_loop(exe, loop_fmus(unpacked), LINKS, LOOP_OUTPUTS, LOOP_N, H)


def test_loop_host_runs_the_masters_closed_loop(models, tmp_path):
    """The C loop host is the master's closed loop: ClosedLoopNative.ssp at
    the start values, bit for bit, on the session's FMUs."""
    fmus = []
    for name in LOOP_ORDER:
        guid, vr = extract_fmu(models / f"{name}.fmu", tmp_path / name)
        fmus.append((str(tmp_path / name), name, guid, vr))
    rows = run_loop(build_host(tmp_path, LOOP_HOST), fmus, LINKS, LOOP_OUTPUTS, LOOP_N, H)
    data = simulate_system(models / "ClosedLoopNative.ssp", stop_time=LOOP_N * H, step=H)
    instances = {ROBOT: "robot", CONTROLLER: "controller"}   # the SSP's names
    master = np.stack([data[f"{instances[a]}.{v}"] for a, v in LOOP_OUTPUTS], axis=1)
    assert np.ptp(master, axis=0).min() > 0.01
    assert np.array_equal(rows, master)


def test_closed_loop_under_wine_is_the_linux64_loop(unpacked, linux64_loop, tmp_path):
    """The win64 DLLs' closed loop: within 4 ulp of each column's scale
    (measured: 8.9e-16, half of one)."""
    runner, env = wine(tmp_path)
    exe = build_cross_host(tmp_path, "win64", LOOP_HOST)
    rows = run_loop(exe, loop_fmus(unpacked, windows_path), LINKS, LOOP_OUTPUTS, LOOP_N, H,
                    runner=runner, env=env)
    bound = 4 * np.spacing(np.abs(linux64_loop).max(axis=0))
    assert (np.abs(rows - linux64_loop) <= bound).all()


def test_closed_loop_under_qemu_is_the_linux64_loop(unpacked, linux64_loop, tmp_path):
    """The aarch64 binaries' closed loop, bit for bit."""
    runner, env = qemu()
    exe = build_cross_host(tmp_path, "aarch64-linux", LOOP_HOST)
    rows = run_loop(exe, loop_fmus(unpacked), LINKS, LOOP_OUTPUTS, LOOP_N, H,
                    runner=runner, env=env)
    assert np.array_equal(rows, linux64_loop)


def test_a_build_on_aarch64_linux_also_fills_linux64_where_fmpy_looks(tmp_path, monkeypatch):
    """FMPy 0.3 loads an FMI 2.0 FMU on an aarch64 Linux machine from
    binaries/linux64: a host build there puts its binary in both folders,
    unless linux64 itself is built (then zig's x86_64 binary goes there)."""
    from mgsta_cosim.fmus import native_build

    made = []

    def compiled(kind):
        def compile_(*args, **kwargs):
            out = args[2] if kind == "cross" else args[1]
            made.append((kind, out.parent.name))
            return out
        return compile_

    monkeypatch.setattr(native_build, "host_platform", lambda: "aarch64-linux")
    monkeypatch.setattr(native_build, "compile_shared", compiled("host"))
    monkeypatch.setattr(native_build, "cross_compile", compiled("cross"))
    for stage in ("a", "b"):
        (tmp_path / stage).mkdir()
    alone = native_build._compile("M", [], tmp_path / "a", ("aarch64-linux",))
    assert alone == {"aarch64-linux": tmp_path / "a" / "aarch64-linux" / "M.so",
                     "linux64": tmp_path / "a" / "aarch64-linux" / "M.so"}
    both = native_build._compile("M", [], tmp_path / "b", ("aarch64-linux", "linux64"))
    assert both["linux64"] == tmp_path / "b" / "linux64" / "M.so"
    assert made == [("host", "aarch64-linux"), ("host", "aarch64-linux"), ("cross", "linux64")]

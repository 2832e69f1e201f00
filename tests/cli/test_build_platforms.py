"""`mgsta-cosim build --platforms`: a bad value or a missing zig is one
line and exit 2, before anything is built; the default and `host` build
this machine's binary only (the cross builds: fmus/test_native_platforms.py)."""
import importlib.util
import zipfile

import pytest

from mgsta_cosim.fmus import platforms
from mgsta_cosim.fmus.platforms import RELEASE, host_platform, parse_platforms
from mgsta_cosim.fmus.toolchain import BuildError


@pytest.mark.parametrize("value", ["linux32", "win64,", "all,mac"])
def test_unknown_platform_is_one_line_and_exit_2(cli, tmp_path, value):
    done = cli("build", "--models", tmp_path / "m", "--platforms", value)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert done.stderr.startswith("error: --platforms: unknown platform ")
    assert "linux64, aarch64-linux, win64, darwin64, all or host" in done.stderr
    assert not (tmp_path / "m").exists()


def test_missing_zig_says_how_to_get_it(cli, tmp_path, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(platforms.importlib.util, "find_spec",
                        lambda name, *a: None if name == "ziglang" else real(name, *a))
    other = next(p for p in RELEASE if p != host_platform())
    done = cli("build", "--models", tmp_path / "m", "--platforms", other)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "pip install ziglang" in done.stderr and not (tmp_path / "m").exists()


def test_parse_platforms_order_all_and_host():
    assert parse_platforms(None) == parse_platforms("host") == (host_platform(),)
    assert parse_platforms("all") == RELEASE == ("linux64", "aarch64-linux", "win64", "darwin64")
    assert parse_platforms("win64, linux64,win64") == ("win64", "linux64")
    with pytest.raises(BuildError):
        parse_platforms("darwin")


def test_default_build_ships_this_machines_binary_only(models):
    for name in ("MGSTAControllerNative", "OmniRobotNative", "ReferenceNative"):
        with zipfile.ZipFile(models / f"{name}.fmu") as z:
            folders = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/")}
        assert folders == {host_platform()}

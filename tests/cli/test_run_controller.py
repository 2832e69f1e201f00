"""`mgsta-cosim run --controller native|python`: the native controller is
the default once built, and both runs write the same closed loop."""
import numpy as np
import pytest

from mgsta_cosim.cli import main

pytestmark = pytest.mark.slow  # every test here runs a closed loop


def _run(models, out, capsys, *extra):
    code = main(["run", "--models", str(models), "--stop-time", "1", "--out", str(out), *extra])
    assert code == 0
    printed = capsys.readouterr().out
    return printed, np.genfromtxt(out / "paper.csv", delimiter=",", names=True, deletechars="")


def test_default_is_native_and_matches_python(models, tmp_path, capsys):
    printed, default = _run(models, tmp_path / "default", capsys)
    assert "controller: native (MGSTAControllerNative.fmu)" in printed
    printed, python = _run(models, tmp_path / "python", capsys, "--controller", "python")
    assert "controller: python (MGSTAController.fmu)" in printed
    assert default.dtype.names == python.dtype.names and len(default) == 1001
    for name in default.dtype.names:
        scale = max(1.0, float(np.max(np.abs(python[name]))))
        assert np.max(np.abs(default[name] - python[name])) <= 1e-9 * scale, name


def test_explicit_native(models, tmp_path, capsys):
    printed, data = _run(models, tmp_path, capsys, "--controller", "native")
    assert "controller: native" in printed
    assert np.isfinite(data["controller.nu[1]"]).all()

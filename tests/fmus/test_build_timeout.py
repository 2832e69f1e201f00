"""`mgsta-cosim build` with a compiler that hangs ($CC a script that
sleeps): stopped after $MGSTA_COSIM_CC_TIMEOUT s, one line, exit 2."""
import time

import pytest

from mgsta_cosim.cli import main


@pytest.mark.slow
def test_a_hanging_compiler_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys):
    script = tmp_path / "slow-cc"
    script.write_text("#!/bin/sh\nsleep 60\n")
    script.chmod(0o755)
    monkeypatch.setenv("CC", str(script))
    monkeypatch.setenv("MGSTA_COSIM_CC_TIMEOUT", "1")
    began = time.monotonic()
    code = main(["build", "--models", str(tmp_path / "models")])
    elapsed = time.monotonic() - began
    err = capsys.readouterr().err
    assert code == 2 and elapsed < 60
    assert err.count("\n") == 1 and err.startswith("error: compiling ")
    assert f"with {script} took longer than 1 s ($MGSTA_COSIM_CC_TIMEOUT)" in err

"""A compiler that hangs ($CC a script that sleeps): the compile is stopped
after $MGSTA_COSIM_CC_TIMEOUT s, then one warning and the Python loop."""
import time
import warnings

import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, simulate
from mgsta_cosim.cosim import compiler

H = 1e-3


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


@pytest.fixture
def hanging_cc(fmus, tmp_path, monkeypatch):
    """CC: a script that sleeps 60 s (and its child sleep too); the
    compile timeout is 1 s."""
    script = tmp_path / "slow-cc"
    script.write_text("#!/bin/sh\nsleep 60\n")
    script.chmod(0o755)
    monkeypatch.setenv("CC", str(script))
    monkeypatch.setenv("MGSTA_COSIM_CC_TIMEOUT", "1")
    return str(script)


@pytest.mark.slow
def test_a_hanging_compiler_is_stopped_then_the_python_loop(fmus, tmp_path, monkeypatch,
                                                            hanging_cc):
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component("g", fmus["Gain"], {"k": -0.5})]
    links = [Connection("int.x", "g.u"), Connection("g.y", "int.u")]
    began = time.monotonic()
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        rows = simulate(comps, links, 0.2, H)
    assert time.monotonic() - began < 20
    notes = [str(w.message) for w in seen if "compiled step loop" in str(w.message)]
    assert len(notes) == 1 and "\n" not in notes[0]
    assert f"compiling step_loop.c with {hanging_cc} took longer than 1 s" in notes[0]
    assert "running the Python step loop" in notes[0]
    assert rows.tobytes() == simulate(comps, links, 0.2, H, loop="python").tobytes()
    assert not list((tmp_path / "cache").iterdir())  # no half library left


@pytest.mark.parametrize("given", ["soon", "0", "-1", "nan", "inf"])
def test_a_bad_timeout_is_one_line(monkeypatch, given):
    monkeypatch.setenv("MGSTA_COSIM_CC_TIMEOUT", given)
    with pytest.raises(compiler.CompileError) as info:
        compiler.compile_timeout()
    assert str(info.value) == (f"$MGSTA_COSIM_CC_TIMEOUT = {given!r} is not a positive "
                               f"number of seconds")


def test_the_default_timeout_is_120_s(monkeypatch):
    monkeypatch.delenv("MGSTA_COSIM_CC_TIMEOUT", raising=False)
    assert compiler.compile_timeout() == 120.0

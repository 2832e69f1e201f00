"""The compile cache of the step loop checks what it loads: a library is
loaded only from a private folder and only when its SHA-256 digest is the
one recorded when it was compiled; a planted, truncated or foreign library
is compiled again or refused with one warning (the Python loop), never
loaded, never a crash or a traceback."""
import hashlib
import os
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, simulate
from mgsta_cosim.cosim import compiler, step_loop

H = 1e-3


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def closed_loop(fmus):
    """int.x -> g.u, g.y (= -0.5 x) -> int.u."""
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component("g", fmus["Gain"], {"k": -0.5})]
    return comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")]


def run(fmus, loop="auto"):
    """The closed loop's rows over 0.2 s and the compile-cache warnings."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        rows = simulate(*closed_loop(fmus), 0.2, H, loop=loop)
    return rows, [str(w.message) for w in seen if "compiled step loop" in str(w.message)]


def planted(tmp_path, marker):
    """A shared library whose constructor creates the file `marker`."""
    source = tmp_path / "planted.c"
    source.write_text(textwrap.dedent(f"""\
        #include <stdio.h>
        __attribute__((constructor)) static void plant(void) {{
            FILE *f = fopen("{marker}", "w");
            if (f) fclose(f);
        }}
        """))
    library = tmp_path / "planted.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(library), str(source)], check=True)
    return library.read_bytes()


@pytest.mark.slow
def test_a_planted_library_is_never_loaded_and_is_compiled_again(fmus, tmp_path, monkeypatch):
    """A library put at the keyed name after the build: its digest differs,
    so it is compiled again (no warning) and the run is the Python loop's."""
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    built = compiler.cached_library(step_loop.SOURCE)
    marker = tmp_path / "marker"
    built.write_bytes(planted(tmp_path, marker))
    rows, notes = run(fmus)
    assert not marker.exists() and notes == []
    assert step_loop.library()[0] is not None  # the compiled loop ran, rebuilt
    assert rows.tobytes() == run(fmus, "python")[0].tobytes()


def test_a_cache_folder_others_can_write_is_refused(fmus, tmp_path, monkeypatch):
    """Another user could have written the library and its digest: one
    warning, the Python loop, the planted library never loaded."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(cache))
    built = compiler.cached_library(step_loop.SOURCE)
    marker = tmp_path / "marker"
    fake = planted(tmp_path, marker)
    built.write_bytes(fake)
    built.with_name(built.name + ".sha256").write_text(hashlib.sha256(fake).hexdigest())
    cache.chmod(0o777)
    rows, notes = run(fmus)
    assert not marker.exists()
    assert len(notes) == 1 and f"the cache folder {cache} is not private" in notes[0]
    assert "running the Python step loop" in notes[0] and "\n" not in notes[0]
    assert rows.tobytes() == run(fmus, "python")[0].tobytes()


def test_the_cache_folder_is_created_private(tmp_path, monkeypatch):
    cache = tmp_path / "new" / "cache"
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(cache))
    built = compiler.cached_library(step_loop.SOURCE)
    assert cache.stat().st_mode & 0o777 == 0o700 and cache.stat().st_uid == os.geteuid()
    assert built.with_name(built.name + ".sha256").read_text() == \
        hashlib.sha256(built.read_bytes()).hexdigest()


TRUNCATE = """
import os, sys, warnings
os.environ["MGSTA_COSIM_CACHE"] = sys.argv[1]
from mgsta_cosim.cosim import GaussSeidel, compiler, step_loop
built = compiler.cached_library(step_loop.SOURCE)
whole = built.stat().st_size
os.truncate(built, int(whole * float(sys.argv[2])))
with warnings.catch_warnings(record=True) as seen:
    warnings.simplefilter("always")
    lib = step_loop.choose_loop("auto", GaussSeidel())
print(lib is not None, built.stat().st_size == whole, len(seen))
"""


@pytest.mark.parametrize("fraction", [0.0, 0.3, 0.6, 0.9, 0.99])
@pytest.mark.slow
def test_a_truncated_library_is_compiled_again(tmp_path, fraction):
    """In a subprocess (loading a truncated ELF file can kill the process
    with SIGBUS): the truncated file is compiled again, no warning."""
    done = subprocess.run([sys.executable, "-c", TRUNCATE, str(tmp_path / "cache"), str(fraction)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["True", "True", "0"]


def test_a_library_without_the_step_loop_is_one_warning(fmus, tmp_path, monkeypatch):
    """A library that loads but has no mgsta_run: one warning naming it,
    the Python loop."""
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    source = tmp_path / "no_loop.c"
    source.write_text("int something_else(void) { return 1; }\n")
    monkeypatch.setattr(step_loop, "SOURCE", source)
    rows, notes = run(fmus)
    assert len(notes) == 1 and "mgsta_run" in notes[0] and "no_loop-" in notes[0]
    assert "\n" not in notes[0]
    assert np.array_equal(rows["int.x"], run(fmus, "python")[0]["int.x"])

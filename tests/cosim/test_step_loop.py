"""The compiled step loop (`step_loop`): the same rows, the same errors and
the same files as the Python loop, for both algorithms and both clocks;
where no compiler is found, one warning and the Python loop."""
import os
import warnings

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, GaussSeidel, InputTable,
                               Interrupted, simulate, simulate_system)
from mgsta_cosim.cosim import compiler, step_loop

H = 1e-3
LOOPS = ("python", "compiled")


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def mixed(fmus):
    """int.x -> g.u, g.y (= -0.5 x) -> int.u: x_k = (1 - h/2)^k; g.y -> g2.u
    (feedthrough, g2.y = 2 g.y); logic: count -> k (Integer), odd -> flag
    (Boolean); split.u1 and split.u2 driven by a table."""
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component("g", fmus["Gain"], {"k": -0.5}), Component("g2", fmus["Gain"], {"k": 2.0}),
             Component("logic", fmus["Logic"]), Component("split", fmus["Split"], {"c": 0.25})]
    links = [Connection("int.x", "g.u"), Connection("g.y", "int.u"), Connection("g.y", "g2.u"),
             Connection("logic.count", "logic.k"), Connection("logic.odd", "logic.flag")]
    table = np.array([(0.0, 0.0, 1.0), (1.0, 3.0, -1.0), (2.0, -3.0, 5.0)],
                     dtype=[("time", "f8"), ("split.u1", "f8"), ("split.u2", "f8")])
    return comps, links, InputTable(table)


def both(run):
    """run(loop) for both loops: {loop: result or the exception raised}."""
    out = {}
    for loop in LOOPS:
        try:
            out[loop] = run(loop)
        except CoSimulationError as exc:
            out[loop] = exc
    return out


def same_rows(a, b):
    return a.dtype == b.dtype and a.tobytes() == b.tobytes()


def same_error(a, b):
    assert type(a) is type(b) and str(a) == str(b) and a.time == b.time
    assert same_rows(a.result, b.result)


@pytest.mark.parametrize("clock", ["exact", "summed"])
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.slow
def test_compiled_loop_gives_the_python_loops_rows_bit_for_bit(fmus, algorithm, clock):
    comps, links, table = mixed(fmus)
    runs = both(lambda loop: simulate(comps, links, 3.0, H, algorithm=algorithm, inputs=table,
                                      clock=clock, loop=loop))
    assert same_rows(runs["python"], runs["compiled"])
    rows = runs["compiled"]
    k = np.arange(3001)
    if algorithm == "gauss-seidel":  # feedthrough exact at every t_k
        assert np.allclose(rows["int.x"], (1 - H / 2) ** k, rtol=1e-12, atol=0)
        assert np.array_equal(rows["g2.y"], 2 * rows["g.y"])
    assert np.allclose(rows["split.u1"], np.interp(rows["time"], [0, 1, 2], [0, 3, -3]),
                       rtol=0, atol=1e-12)
    assert np.array_equal(rows["logic.count"], k)  # the Integer counts the steps


def test_compiled_loop_is_what_runs(fmus, monkeypatch):
    """loop="compiled" runs StepPlan.run: one call per 250 steps (progress)."""
    calls = []
    original = step_loop.StepPlan.run
    monkeypatch.setattr(step_loop.StepPlan, "run",
                        lambda self, *args: calls.append(args[:2]) or original(self, *args))
    comps, links, table = mixed(fmus)
    simulate(comps, links, 1.0, H, inputs=table, loop="compiled")
    assert calls[0] == (1, 250) and calls[-1][1] == 1000
    calls.clear()
    simulate(comps, links, 1.0, H, inputs=table, loop="python")
    assert calls == []


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("fault", [dict(fail_in=1, fail_status=3), dict(fail_in=2, fail_status=3),
                                   dict(fail_in=3, fail_status=3), dict(fail_in=1, fail_status=4),
                                   dict(fail_in=2, fail_status=2), dict(fail_in=1, fail_status=2),
                                   dict(nan_at=0.5)])
def test_failures_raise_what_the_python_loop_raises(fmus, tmp_path, algorithm, fault):
    """Faulty (y = t) fails at t = 0.5 in doStep, getReal or setReal, with
    fmi2Error, fmi2Fatal or fmi2Discard, or sends NaN: the same exception,
    message, time, rows and CSV file with both loops."""
    comps = [Component("faulty", fmus["Faulty"], {"fail_at": 0.5, **fault}),
             Component("g", fmus["Gain"], {"k": 2.0})]
    links = [Connection("faulty.y", "g.u"), Connection("g.y", "faulty.u")]
    runs = both(lambda loop: simulate(comps, links, 1.0, H, algorithm=algorithm, loop=loop,
                                      output_file=tmp_path / f"{loop}.csv"))
    same_error(runs["python"], runs["compiled"])
    assert "t = 0.5" in str(runs["compiled"]) or "t = 0.501" in str(runs["compiled"])
    assert (tmp_path / "python.csv").read_bytes() == (tmp_path / "compiled.csv").read_bytes()


def test_an_fmu_asking_to_stop_ends_the_run_as_in_python(fmus):
    comps = [Component("stopper", fmus["Stopper"], {"end_at": 0.3}),
             Component("g", fmus["Gain"], {"k": 2.0})]
    links = [Connection("stopper.y", "g.u"), Connection("g.y", "stopper.u")]
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        runs = both(lambda loop: simulate(comps, links, 1.0, H, loop=loop))
    assert same_rows(runs["python"], runs["compiled"])
    assert runs["compiled"]["time"][-1] == pytest.approx(0.3, abs=1e-12)
    texts = [str(w.message) for w in seen if "asked to stop" in str(w.message)]
    assert len(texts) == 2 and texts[0] == texts[1]


@pytest.mark.slow
def test_interrupt_from_progress_keeps_the_same_rows(fmus, tmp_path):
    """progress(k, n) is called after initialization and at every multiple
    of 250 with both loops, n the run's 10000 steps; a KeyboardInterrupt
    from it at k = 1500 keeps rows 0 ... 1500."""
    comps, links, table = mixed(fmus)
    seen = {loop: [] for loop in LOOPS}

    def run(loop):
        def progress(k, n):
            assert n == 10000
            seen[loop].append(k)
            if k >= 1500:
                raise KeyboardInterrupt
        return simulate(comps, links, 10.0, H, inputs=table, loop=loop, progress=progress,
                        output_file=tmp_path / f"{loop}.csv")

    runs = both(run)
    same_error(runs["python"], runs["compiled"])
    assert isinstance(runs["compiled"], Interrupted) and len(runs["compiled"].result) == 1501
    assert seen["compiled"] == seen["python"] == list(range(0, 1501, 250))
    assert (tmp_path / "python.csv").read_bytes() == (tmp_path / "compiled.csv").read_bytes()


@pytest.mark.slow
def test_streamed_csv_is_the_same_file(fmus, tmp_path):
    comps, links, table = mixed(fmus)
    for loop in LOOPS:
        simulate(comps, links, 2.5, H, inputs=table, loop=loop, output_file=tmp_path / f"{loop}.csv")
    assert (tmp_path / "python.csv").read_bytes() == (tmp_path / "compiled.csv").read_bytes()


class Own(GaussSeidel):
    """A user's algorithm: GaussSeidel's exchange without a step program."""

    program = None


@pytest.mark.slow
def test_an_algorithm_without_a_program_runs_in_python(fmus):
    comps, links, table = mixed(fmus)
    rows = simulate(comps, links, 0.5, H, algorithm=Own(), inputs=table)
    assert same_rows(rows, simulate(comps, links, 0.5, H, inputs=table, loop="python"))
    with pytest.raises(CoSimulationError, match="has no step program"):
        simulate(comps, links, 0.5, H, algorithm=Own(), loop="compiled")


def test_an_unknown_loop_is_one_line(fmus):
    comps, links, _ = mixed(fmus)
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 0.5, H, loop="fortran")
    assert str(info.value) == "unknown loop 'fortran' (choose from auto, compiled, python)"


@pytest.mark.parametrize("cc", ["/nonexistent/gcc", "false", 'gcc "-O2'])
@pytest.mark.slow
def test_no_compiler_warns_once_and_runs_the_python_loop(fmus, tmp_path, monkeypatch, cc):
    """CC names a missing program (or one that fails): "auto" warns once
    and gives the Python loop's rows, "compiled" is refused in one line."""
    monkeypatch.setenv("CC", cc)
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    comps, links, table = mixed(fmus)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        first = simulate(comps, links, 0.5, H, inputs=table)
        second = simulate(comps, links, 0.5, H, inputs=table)
    notes = [str(w.message) for w in seen if "compiled step loop" in str(w.message)]
    assert len(notes) == 1 and cc in notes[0] and "running the Python step loop" in notes[0]
    assert "\n" not in notes[0]
    monkeypatch.delenv("CC")
    expected = simulate(comps, links, 0.5, H, inputs=table, loop="python")
    assert same_rows(first, expected) and same_rows(second, expected)
    monkeypatch.setenv("CC", cc)
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 0.5, H, loop="compiled")
    assert str(info.value).startswith("loop 'compiled': the compiled step loop is not available")
    assert "\n" not in str(info.value)
    assert not any((tmp_path / "cache").glob("*.so"))  # no half library left


def test_a_bad_system_compiles_nothing_and_warns_nothing(fmus, tmp_path, monkeypatch):
    """The loop is chosen once the system passed its checks: a missing FMU
    is its one line, with no compiler warning and no cache written."""
    monkeypatch.setenv("CC", "/nonexistent/cc-for-a-bad-system")
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    comps = [Component("g", tmp_path / "missing.fmu")]
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        with pytest.raises(CoSimulationError) as info:
            simulate(comps, [], 0.5, H)
    assert str(info.value) == f"g: FMU file not found: {tmp_path / 'missing.fmu'}"
    assert not [w for w in seen if "compiled step loop" in str(w.message)]
    assert not (tmp_path / "cache").exists()


@pytest.mark.slow
def test_a_damaged_library_in_the_cache_is_compiled_again(fmus, tmp_path, monkeypatch):
    """A cache file that is no library (overwritten): its digest is not the
    recorded one, so it is compiled again, no warning, the same rows."""
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    built = compiler.cached_library(step_loop.SOURCE)
    whole = built.read_bytes()
    built.write_bytes(b"\x7fELF not really")
    comps, links, table = mixed(fmus)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rows = simulate(comps, links, 0.5, H, inputs=table, loop="compiled")
    assert built.read_bytes() == whole
    assert same_rows(rows, simulate(comps, links, 0.5, H, inputs=table, loop="python"))


def test_the_library_is_compiled_once_into_the_cache_folder(fmus, tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(cache))
    comps, links, _ = mixed(fmus)
    simulate(comps, links, 0.1, H, loop="compiled")
    built = list(cache.glob("*.so"))
    assert len(built) == 1 and built[0].name.startswith("step_loop-")
    assert sorted(cache.iterdir()) == [built[0], built[0].with_name(built[0].name + ".sha256")]
    stamp = built[0].stat().st_mtime_ns
    assert compiler.cached_library(step_loop.SOURCE) == built[0]
    assert built[0].stat().st_mtime_ns == stamp  # reused, not compiled again


@pytest.mark.slow
def test_a_compiler_command_with_options_is_used_whole(fmus, tmp_path, monkeypatch):
    """CC="gcc -O0 -g": a library of its own (the key holds the command),
    the same rows."""
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", "gcc -O0 -g")
    comps, links, table = mixed(fmus)
    rows = simulate(comps, links, 0.5, H, inputs=table, loop="compiled")
    first = list((tmp_path / "cache").glob("step_loop-*.so"))
    monkeypatch.delenv("CC")
    other = compiler.cached_library(step_loop.SOURCE)
    assert len(first) == 1 and other != first[0] and other.parent == tmp_path / "cache"
    assert same_rows(rows, simulate(comps, links, 0.5, H, inputs=table, loop="python"))


def test_a_changed_source_gets_a_new_library(tmp_path, monkeypatch):
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    source = tmp_path / "unit.c"
    source.write_text("int f(void) { return 1; }\n")
    one = compiler.cached_library(source)
    source.write_text("int f(void) { return 2; }\n")
    two = compiler.cached_library(source)
    assert one != two and one.is_file() and two.is_file()


def test_a_cache_folder_that_cannot_be_written_is_one_line(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(blocker / "cache"))
    with pytest.raises(compiler.CompileError) as info:
        compiler.cached_library(step_loop.SOURCE)
    assert str(info.value).startswith(f"cannot write the cache folder {blocker / 'cache'}")


def test_a_source_that_does_not_compile_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setenv("MGSTA_COSIM_CACHE", str(tmp_path / "cache"))
    source = tmp_path / "broken.c"
    source.write_text("int f(void) { return }\n")
    with pytest.raises(compiler.CompileError) as info:
        compiler.cached_library(source)
    assert str(info.value).startswith("compiling broken.c with") and "\n" not in str(info.value)


def test_default_cache_folder_is_the_users_cache(monkeypatch, tmp_path):
    monkeypatch.delenv("MGSTA_COSIM_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert compiler.cache_dir() == tmp_path / "mgsta-cosim"


def test_the_tests_cache_is_a_temporary_folder():
    assert os.environ["MGSTA_COSIM_CACHE"] != str(compiler.Path.home() / ".cache" / "mgsta-cosim")


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.slow
def test_pythonfmu_closed_loop_is_bit_identical(models, algorithm):
    """The all-pythonfmu closed loop (ctypes into pythonfmu binaries, which
    take the GIL themselves) gives the same rows with both loops."""
    runs = both(lambda loop: simulate_system(models / "ClosedLoop.ssp", 0.2, 1e-3,
                                             algorithm=algorithm, loop=loop))
    assert same_rows(runs["python"], runs["compiled"])
    assert len(runs["compiled"]) == 201


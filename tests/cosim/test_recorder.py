"""Recording (issue #9, items 12, 15, 16): memory bounded by a chunk when
streaming, a whole table too large for memory refused up front, names
quoted per RFC 4180 and read back, an unwritable output one line."""
import csv
import itertools
import tracemalloc

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, Interrupted, read_csv,
                               simulate, write_csv)
from mgsta_cosim.cosim.clock import Clock
from mgsta_cosim.cosim.recorder import CHUNK, Recorder


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def loop(fmus, name="g"):
    """x' = -0.5 x, x(0) = 1: the Integrator fed by a Gain (k = -0.5)."""
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component(name, fmus["Gain"], {"k": -0.5})]
    return comps, [Connection("int.x", f"{name}.u"), Connection(f"{name}.y", "int.u")]


@pytest.mark.slow
def test_streaming_memory_is_bounded_whatever_the_number_of_steps(fmus, tmp_path):
    """A run of 10^12 planned steps to CSV, stopped after 20000: the memory
    it holds while running does not grow with the steps done."""
    comps, links = loop(fmus)
    held = {}

    def progress(k, n):
        held[k] = tracemalloc.get_traced_memory()[0]
        if k >= 20000:
            raise KeyboardInterrupt

    tracemalloc.start()
    try:
        with pytest.raises(Interrupted) as info:
            simulate(comps, links, 1e9, 1e-3, output_file=tmp_path / "run.csv", progress=progress)
    finally:
        tracemalloc.stop()
    assert max(held.values()) - held[2000] < 200_000  # bytes; 18000 more rows hold 720 kB
    rows = info.value.result
    assert len(rows) == 20001
    assert np.allclose(rows["int.x"], (1 - 0.5e-3) ** np.arange(20001), rtol=1e-9, atol=0)


def test_a_table_too_large_for_memory_is_refused_up_front(fmus):
    """10^12 + 1 rows of 5 columns (time, int.u, int.x, g.u, g.y) is 40 TB."""
    comps, links = loop(fmus)
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 1e9, 1e-3)
    message = str(info.value)
    assert "40 TB" in message and "(1000000000001 rows x 5 columns x 8 bytes)" in message
    assert "output file" in message and info.value.result is None


def test_a_step_too_small_to_count_is_refused(fmus):
    comps, links = loop(fmus)
    with pytest.raises(CoSimulationError, match="too small for the span 10 s"):
        simulate(comps, links, 10.0, 1e-320)


def test_the_recorder_holds_one_chunk_when_streaming(tmp_path):
    recorder = Recorder(10**15, ["a"], np.array([0]), tmp_path / "big.csv")
    assert recorder.data.shape == (CHUNK, 2)
    for k in range(2500):
        recorder.record(k, k * 0.5, np.array([2.0 * k]))
    data = recorder.finish(None, 0.0)
    assert np.array_equal(data["time"], np.arange(2500) * 0.5)
    assert np.array_equal(data["a"], 2.0 * np.arange(2500))


@pytest.mark.parametrize("kind", ["exact", "summed"])
def test_clock_windows_equal_the_whole_grid(kind):
    """Windows in any order give t0 + k h (exact) or the running sum (summed)."""
    start, h, n = 0.3, 1e-3, 2500
    whole = (start + np.arange(n + 1) * h if kind == "exact"
             else np.array(list(itertools.accumulate([start] + [h] * n))))
    clock = Clock(start, h, n, kind)
    for first, stop in [(0, 1), (0, 1000), (0, 1001), (1000, 2000), (1000, 2001), (2000, 3000),
                        (5, 17), (2400, 9999)]:
        assert np.array_equal(clock.times(first, stop), whole[first:stop])


NAMES = ["m[1,2]", 'say "hi"', "two\nlines", "#hash", " padded ", "plain.name"]


def test_names_are_quoted_per_rfc4180_and_read_back(tmp_path):
    data = np.zeros(3, dtype=[("time", "f8")] + [(n, "f8") for n in NAMES])
    for i, name in enumerate(NAMES):
        data[name] = np.arange(3) + 10 * i
    path = write_csv(data, tmp_path / "names.csv")
    with open(path, newline="") as file:
        header = next(csv.reader(file))
    assert header == ["time", *NAMES]
    text = path.read_text()
    assert text.startswith('time,"m[1,2]","say ""hi""","two\nlines","#hash"," padded ",plain.name\n')
    back = read_csv(path)
    assert back.dtype.names == ("time", *NAMES)
    assert np.array_equal(back.view(np.float64), data.view(np.float64))


def test_an_instance_name_with_comma_quote_and_newline_survives_a_run(fmus, tmp_path):
    name = 'g,"1\n2'
    comps, links = loop(fmus, name)
    out = tmp_path / "run.csv"
    data = simulate(comps, links, 0.01, 1e-3, output_file=out)
    back = read_csv(out)
    assert f"{name}.y" in back.dtype.names and np.array_equal(back, data)
    assert np.allclose(back[f"{name}.y"], -0.5 * back["int.x"], rtol=0, atol=0)


@pytest.mark.parametrize("where", ["parent is a file", "a folder"])
def test_an_unwritable_output_is_one_line_before_anything_runs(fmus, tmp_path, where):
    (tmp_path / "file").write_text("x")
    out = tmp_path / "file" / "run.csv" if where == "parent is a file" else tmp_path
    comps, links = loop(fmus)
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 0.01, 1e-3, output_file=out)
    assert str(info.value).startswith(f"cannot write {out}: ")
    assert "\n" not in str(info.value) and info.value.result is None

"""FmuLibrary: FMUs unpacked and loaded once, a fresh instance per run; the
same rows as fresh runs, a changed file loaded again, bad files refused as
without it."""
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, open_ssp, simulate,
                               simulate_system)
from mgsta_cosim.cosim.instance import FmuLibrary

H = 1e-3


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def loop_system(fmus):
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component("g", fmus["Gain"], {"k": -0.5})]
    return comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")]


def same_rows(a, b):
    return a.dtype == b.dtype and a.tobytes() == b.tobytes()


def folders(library):
    return [Path(c.unzipdir) for copies in library.copies.values() for c in copies]


def test_reused_runs_equal_fresh_runs_and_load_once(fmus):
    comps, links = loop_system(fmus)
    fresh = simulate(comps, links, 1.0, H)
    assert np.allclose(fresh["int.x"], (1 - H / 2) ** np.arange(1001), rtol=1e-12, atol=0)
    with FmuLibrary() as library:
        runs = [simulate(comps, links, 1.0, H, library=library) for _ in range(3)]
        loaded = folders(library)
        assert len(loaded) == 2 and all(p.is_dir() for p in loaded)  # one copy per FMU, kept
    assert all(same_rows(r, fresh) for r in runs)
    assert not any(p.exists() for p in loaded)  # close() removed them


def test_start_values_of_one_run_do_not_leak_into_the_next(fmus):
    """Each run instantiates anew: x0 = 2 then the default x0 = 0."""
    comps, links = loop_system(fmus)
    other = [Component("int", fmus["Integrator"], {"x0": 2.0}), comps[1]]
    bare = [Component("int", fmus["Integrator"]), comps[1]]
    with FmuLibrary() as library:
        two = simulate(other, links, 0.1, H, library=library)
        zero = simulate(bare, links, 0.1, H, library=library)
    assert two["int.x"][0] == 2.0 and np.all(zero["int.x"] == 0.0)


def test_a_changed_file_is_loaded_again(fmus, tmp_path):
    """x.fmu is a Gain (y = k u = 0), then a Faulty (y = t) is copied over it."""
    path = tmp_path / "x.fmu"
    shutil.copy(fmus["Gain"], path)
    comps = [Component("x", path)]
    with FmuLibrary() as library:
        before = simulate(comps, [], 0.1, H, library=library)
        first = folders(library)
        shutil.copy(fmus["Faulty"], path)
        os.utime(path, ns=(1, 1))  # a different mtime whatever the clock's resolution
        after = simulate(comps, [], 0.1, H, library=library)
        assert folders(library) != first and not first[0].exists()
    assert np.all(before["x.y"] == 0.0)
    assert np.allclose(after["x.y"], np.arange(101) * H, rtol=0, atol=1e-12)


def test_two_components_of_one_file_get_two_copies(fmus):
    comps = [Component("a", fmus["Gain"], {"k": 3.0}), Component("b", fmus["Gain"], {"k": 5.0}),
             Component("int", fmus["Integrator"], {"x0": 1.0})]
    links = [Connection("int.x", "a.u"), Connection("int.x", "b.u"), Connection("a.y", "int.u")]
    with FmuLibrary() as library:
        rows = simulate(comps, links, 0.1, H, library=library)
        again = simulate(comps, links, 0.1, H, library=library)
        assert len(library.copies[Path(fmus["Gain"]).resolve()]) == 2
    assert np.array_equal(rows["b.y"], 5 * rows["int.x"]) and same_rows(rows, again)


def test_a_fatal_instance_is_not_reused(fmus):
    """After fmi2Fatal the copy is dropped (it may not be freed); the next
    run loads a new one and runs normally."""
    faulty = [Component("f", fmus["Faulty"], {"fail_at": 0.05, "fail_status": 4})]
    fine = [Component("f", fmus["Faulty"])]
    with FmuLibrary() as library:
        with pytest.raises(CoSimulationError, match="fmi2Fatal"):
            simulate(faulty, [], 0.1, H, library=library)
        assert folders(library) == []
        rows = simulate(fine, [], 0.1, H, library=library)
    assert np.allclose(rows["f.y"], np.arange(101) * H, rtol=0, atol=1e-12)


@pytest.mark.parametrize("content", [b"", b"not a zip", b"PK\x03\x04 truncated"])
def test_bad_files_are_refused_as_without_a_library(tmp_path, content):
    path = tmp_path / "bad.fmu"
    path.write_bytes(content)
    comps = [Component("x", path)]
    with pytest.raises(CoSimulationError) as plain:
        simulate(comps, [], 0.1, H)
    with FmuLibrary() as library:
        with pytest.raises(CoSimulationError) as pooled:
            simulate(comps, [], 0.1, H, library=library)
        assert folders(library) == []
    assert str(pooled.value) == str(plain.value)


def test_a_file_removed_between_runs_is_reported(fmus, tmp_path):
    path = tmp_path / "g.fmu"
    shutil.copy(fmus["Gain"], path)
    with FmuLibrary() as library:
        simulate([Component("g", path)], [], 0.1, H, library=library)
        path.unlink()
        with pytest.raises(CoSimulationError, match="FMU file not found"):
            simulate([Component("g", path)], [], 0.1, H, library=library)


@pytest.mark.slow
def test_pythonfmu_closed_loop_reused_equals_fresh(models):
    """ClosedLoop.ssp opened once, three runs from one library, bit for bit
    the fresh run of the archive."""
    fresh = simulate_system(models / "ClosedLoop.ssp", 0.1, H)
    with FmuLibrary() as library, open_ssp(models / "ClosedLoop.ssp") as system:
        runs = [simulate_system(system, 0.1, H, library=library) for _ in range(3)]
        assert len(folders(library)) == 3
    assert all(same_rows(r, fresh) for r in runs)

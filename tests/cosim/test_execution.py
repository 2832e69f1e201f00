"""The run as an object and its settings as one record (issue 19, part 2):
`Execution` runs what `simulate` runs, a RunOptions gives the same rows as
the keywords it stands for, progress(k, n) counts with the Clock."""
import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim import RunOptions
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, System, simulate,
                               simulate_system)
from mgsta_cosim.cosim.execution import Execution


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def loop(fmus):
    """x' = -0.5 x, x(0) = 1: the Integrator fed by a Gain (k = -0.5)."""
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component("g", fmus["Gain"], {"k": -0.5})]
    return comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")]


def same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_options_give_the_rows_of_the_keywords(fmus):
    comps, links = loop(fmus)
    by_keywords = simulate(comps, links, 0.7, 1e-2, algorithm="jacobi", clock="summed")
    options = RunOptions(stop_time=0.7, step=1e-2, algorithm="jacobi", clock="summed")
    assert same(simulate(comps, links, options=options), by_keywords)
    assert same(Execution(comps, links, options).run(), by_keywords)
    assert same(simulate(comps, links, 0.7, options=RunOptions(step=1e-2), algorithm="jacobi",
                         clock="summed"), by_keywords)   # arguments over the record


def test_simulate_system_passes_the_record_on(fmus):
    comps, links = loop(fmus)
    system = System("loop", comps, links, {"slow": {"g.k": -0.1}}, stop_time=0.5)
    options = RunOptions(step=1e-2, parameter_set="slow")
    data = simulate_system(system, options=options)
    assert len(data) == 51   # the DefaultExperiment's stop time
    assert same(data, simulate(comps[:1] + [Component("g", fmus["Gain"], {"k": -0.1})], links,
                               0.5, 1e-2))


def test_progress_is_step_k_of_the_clocks_n(fmus):
    comps, links = loop(fmus)
    calls = []
    simulate(comps, links, 0.6, 1e-3, progress=lambda k, n: calls.append((k, n)))
    assert calls == [(0, 600), (250, 600), (500, 600), (600, 600)]


def test_a_wrong_option_is_refused(fmus):
    comps, links = loop(fmus)
    with pytest.raises(TypeError, match="unknown run option"):
        simulate(comps, links, 1.0, colour="red")
    with pytest.raises(TypeError, match="start_values: options of a System"):
        simulate(comps, links, 1.0, start_values={"g.k": 1.0})
    with pytest.raises(CoSimulationError, match="no stop time"):
        simulate(comps, links)

"""Algorithms are objects with one small interface (plan, initialize,
exchange): the run loop calls only these, so a third algorithm is one class."""
import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (ALGORITHMS, Component, Connection, CoSimulationError, GaussSeidel,
                               simulate)
from mgsta_cosim.cosim.schedule import group


class DelayedFeedback:
    """A third algorithm: every output read before any input is set, then
    every connected input set (Jacobi's data flow), but with no sweep at
    initialization: the loop sees the inputs' start values at t_0."""

    def __init__(self):
        self.exchanges = []

    def plan(self, instances, sources):
        gets = [("get", i.name, v.name) for i in instances.values() for v in i.of("output")]
        sets = [("set", *t.split(".", 1)) for t in sources]
        return group(gets, instances) + group(sets, instances)

    def initialize(self, coupling):
        coupling.each("exit_initialization")
        for op in coupling.gets:
            op()

    def exchange(self, coupling, k):
        self.exchanges.append(k)
        for op in coupling.gets:
            op()
        for op in coupling.sets:
            op()


def loop(fmus, k=-3.0, x0=2.0):
    comps = [Component("int", fmus["Integrator"], {"x0": x0}), Component("g", fmus["Gain"], {"k": k})]
    return comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")]


@pytest.mark.slow
def test_a_third_algorithm_is_one_class():
    """x' = u by Euler, u fed from the gain's output read before the gain saw
    the new x, and nothing set at t_0: the integrator steps twice with its
    start input 0, then x_(n+1) = x_n + h k x_(n-1): x_0 = x_1 = x_2 = x0."""
    h, k, x0 = 0.01, -3.0, 2.0
    algorithm = DelayedFeedback()
    data = simulate(*loop(built_fmus(), k, x0), 0.2, h, algorithm=algorithm)
    assert algorithm.exchanges == list(range(1, 21))
    x = [x0, x0, x0]
    for n in range(2, 20):
        x.append(x[n] + h * k * x[n - 1])
    assert np.allclose(data["int.x"], x, rtol=1e-13, atol=0)


@pytest.mark.slow
def test_algorithm_object_and_name_agree():
    fmus = built_fmus()
    by_name = simulate(*loop(fmus), 0.5, 0.01, algorithm="gauss-seidel")
    by_object = simulate(*loop(fmus), 0.5, 0.01, algorithm=GaussSeidel())
    assert np.array_equal(by_name.view(np.float64), by_object.view(np.float64))
    assert set(ALGORITHMS) == {"gauss-seidel", "jacobi"}


def test_unknown_algorithm_is_refused():
    with pytest.raises(CoSimulationError, match="unknown algorithm 'newton'"):
        simulate(*loop(built_fmus()), 0.5, 0.01, algorithm="newton")

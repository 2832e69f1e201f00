"""The master on small native FMUs written only for the tests (tests/fmus),
against closed-form solutions of those FMUs."""
import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, CoSimulationError, InputTable, simulate


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def table(**columns) -> InputTable:
    names = list(columns)
    data = np.rec.fromarrays([np.asarray(columns[n], float) for n in names], names=names)
    return InputTable(data)


def test_gain_integrator_loop_gauss_seidel(fmus):
    """x' = k x by explicit Euler, the gain read after its input was set:
    x_n = x0 (1 + h k)^n."""
    h, k, x0 = 0.01, -3.0, 2.0
    comps = [Component("int", fmus["Integrator"], {"x0": x0}), Component("g", fmus["Gain"], {"k": k})]
    links = [Connection("int.x", "g.u"), Connection("g.y", "int.u")]
    data = simulate(comps, links, 1.0, h)
    n = np.arange(101)
    assert np.array_equal(data["time"], n * h)
    assert np.allclose(data["int.x"], x0 * (1 + h * k) ** n, rtol=1e-12, atol=0)
    assert np.allclose(data["g.y"], k * data["int.x"], rtol=1e-15, atol=0)


def test_gain_integrator_loop_jacobi(fmus):
    """Jacobi feeds the gain's output read right after its step (from the
    input it had before) back: x_n+1 = x_n + h k x_n-1, x_1 = x0 (1 + h k),
    whose closed form is A r1^n + B r2^n with r^2 = r + h k."""
    h, k, x0 = 0.01, -3.0, 2.0
    comps = [Component("int", fmus["Integrator"], {"x0": x0}), Component("g", fmus["Gain"], {"k": k})]
    links = [Connection("int.x", "g.u"), Connection("g.y", "int.u")]
    data = simulate(comps, links, 1.0, h, algorithm="jacobi")
    r1, r2 = (1 + np.sqrt(1 + 4 * h * k)) / 2, (1 - np.sqrt(1 + 4 * h * k)) / 2
    x1 = x0 * (1 + h * k)
    a = (x1 - r2 * x0) / (r1 - r2)
    b = x0 - a
    n = np.arange(101)
    assert np.allclose(data["int.x"], a * r1 ** n + b * r2 ** n, rtol=1e-11, atol=0)
    assert np.allclose(data["int.u"][1:], k * data["int.x"][:-1], rtol=1e-15, atol=0)


def test_chain_of_gains_is_exact_within_the_step(fmus):
    """int.x -> g1 -> g2 -> int.u: Gauss-Seidel orders the two direct
    feedthroughs, x_n = x0 (1 + h k1 k2)^n."""
    h, k1, k2 = 0.05, 2.0, -0.5
    comps = [Component("g2", fmus["Gain"], {"k": k2}), Component("g1", fmus["Gain"], {"k": k1}),
             Component("int", fmus["Integrator"], {"x0": 1.0})]
    links = [Connection("g2.y", "int.u"), Connection("g1.y", "g2.u"), Connection("int.x", "g1.u")]
    data = simulate(comps, links, 2.0, h)
    n = np.arange(41)
    assert np.allclose(data["int.x"], (1 + h * k1 * k2) ** n, rtol=1e-12, atol=0)
    assert np.allclose(data["g2.y"], k1 * k2 * data["int.x"], rtol=1e-15, atol=0)


def test_declared_dependencies_break_a_false_loop(fmus):
    """split.y1 -> g.u -> g.y -> split.u2 is no loop since y1 depends on u1
    only; u1 = t from a two-row table (linear interpolation). Then
    z_n = h k sum_j (t_j + c) = k h (h n(n-1)/2 + c n)."""
    h, k, c = 0.1, 3.0, 0.25
    comps = [Component("split", fmus["Split"], {"c": c}), Component("g", fmus["Gain"], {"k": k})]
    links = [Connection("split.y1", "g.u"), Connection("g.y", "split.u2")]
    data = simulate(comps, links, 1.0, h, inputs=table(**{"time": [0, 10], "split.u1": [0, 10]}))
    n = np.arange(11)
    assert np.allclose(data["split.u1"], n * h, rtol=0, atol=1e-15)
    assert np.allclose(data["g.y"], k * (n * h + c), rtol=1e-14, atol=0)
    assert np.allclose(data["split.y2"], k * h * (h * n * (n - 1) / 2 + c * n), rtol=1e-12, atol=1e-15)


def test_undeclared_dependencies_make_it_a_loop(fmus):
    comps = [Component("split", fmus["SplitUndeclared"]), Component("g", fmus["Gain"])]
    links = [Connection("split.y1", "g.u"), Connection("g.y", "split.u2")]
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 1.0, 0.1)
    message = str(info.value)
    assert "algebraic loop" in message
    assert all(v in message for v in ("split.y1", "g.u", "g.y", "split.u2"))


def test_loop_of_gains_is_reported_with_its_variables(fmus):
    comps = [Component("a", fmus["Gain"]), Component("b", fmus["Gain"]),
             Component("int", fmus["Integrator"])]
    links = [Connection("a.y", "b.u"), Connection("b.y", "a.u"), Connection("int.x", "int.u")]
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, links, 1.0, 0.1)
    loop = str(info.value).split("ordered: ")[1]
    assert set(loop.split(" -> ")) == {"a.y", "b.u", "b.y", "a.u"}
    assert "int." not in loop  # the integrator's self-loop has no feedthrough


def test_integer_and_boolean_connections(fmus):
    """a.count (steps done) -> b.k, a.odd -> b.flag; b.twice = 2 count and
    b.negated = not odd, read after the set (Gauss-Seidel)."""
    comps = [Component("a", fmus["Logic"]), Component("b", fmus["Logic"])]
    links = [Connection("a.count", "b.k"), Connection("a.odd", "b.flag")]
    data = simulate(comps, links, 1.0, 0.1)
    n = np.arange(11)
    assert np.array_equal(data["a.count"], n)
    assert np.array_equal(data["b.k"], n)
    assert np.array_equal(data["b.twice"], 2 * n)
    assert np.array_equal(data["b.negated"], 1 - n % 2)


def test_table_interpolates_and_holds_outside(fmus):
    """Real inputs: linear between rows, first/last row held outside the
    table; Integer inputs: the last row at or before t."""
    comps = [Component("g", fmus["Gain"], {"k": 1.0}), Component("l", fmus["Logic"])]
    inputs = table(time=[0.2, 0.6], **{"g.u": [1.0, 3.0], "l.k": [4, 7]})
    data = simulate(comps, [], 1.0, 0.1, inputs=inputs)
    t = data["time"]
    expected = np.where(t < 0.2, 1.0, np.where(t > 0.6, 3.0, 1.0 + (t - 0.2) * 5.0))
    assert np.allclose(data["g.y"], expected, rtol=0, atol=1e-14)
    assert np.array_equal(data["l.twice"], 2 * np.where(t < 0.6 - 1e-12, 4, 7))


def test_record_picks_columns_including_parameters(fmus):
    comps = [Component("g", fmus["Gain"], {"k": 4.0})]
    data = simulate(comps, [], 0.3, 0.1, record=["g.y", "g.k"],
                    inputs=table(time=[0, 1], **{"g.u": [1, 1]}))
    assert data.dtype.names == ("time", "g.y", "g.k")
    assert np.array_equal(data["g.k"], [4.0] * 4) and np.array_equal(data["g.y"], [4.0] * 4)

"""Multi-rate (issue 23, item 4) and decimated recording: a component that
steps every n-th communication point, its outputs held in between, against
a hand-written loop, in both algorithms and both step loops; rows every
N-th point against the full run's rows."""
import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, CoSimulationError, simulate

H = 0.01
K = -0.5


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def feedback(fmus, gain_rate=1, int_rate=1):
    """x' = k x, x(0) = 1: the Integrator fed back through a Gain."""
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}, rate=int_rate),
             Component("g", fmus["Gain"], {"k": K}, rate=gain_rate)]
    return comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")]


def by_hand_gauss_seidel(n_steps, gain_rate):
    """The loop written out: the integrator steps at every point by Euler; the
    gain reads x and gives y = k x only at its points (k a multiple of its
    rate, or the last), holding y in between; the integrator's input is y."""
    x, y = 1.0, K * 1.0
    xs, ys = [x], [y]
    for k in range(1, n_steps + 1):
        x = x + H * y
        if k % gain_rate == 0 or k == n_steps:
            y = K * x
        xs.append(x)
        ys.append(y)
    return np.array(xs), np.array(ys)


def by_hand_jacobi(n_steps, gain_rate):
    """Jacobi (ecos's) written out: read every output, set every connected
    input from what was read, read every output again (the row); a gain of
    rate n is read and set only at its points, and not read again: its y is
    the one read after its step, held in between."""
    x, u_gain = 1.0, 1.0
    y = K * u_gain
    xs, ys = [x], [y]
    u_int = y
    for k in range(1, n_steps + 1):
        x = x + H * u_int
        point = k % gain_rate == 0 or k == n_steps
        if point:
            y = K * u_gain   # the first read: the gain still holds its old input
        u_int = y            # the sets, from what was read
        if point:
            u_gain = x
            if gain_rate == 1:
                y = K * u_gain   # the second read (every point's component only)
        xs.append(x)
        ys.append(y)
    return np.array(xs), np.array(ys)


@pytest.mark.parametrize("loop", ["python", "compiled"])
@pytest.mark.parametrize("rate, n_steps", [(3, 30), (4, 30), (1, 10)])
def test_a_slow_gain_holds_its_output_as_a_hand_written_loop(fmus, loop, rate, n_steps):
    comps, links = feedback(fmus, gain_rate=rate)
    data = simulate(comps, links, n_steps * H, H, loop=loop)
    xs, ys = by_hand_gauss_seidel(n_steps, rate)
    assert np.array_equal(data["int.x"], xs)
    assert np.array_equal(data["g.y"], ys)


@pytest.mark.parametrize("loop", ["python", "compiled"])
@pytest.mark.parametrize("rate", [3, 1])
def test_jacobi_with_a_slow_gain_as_a_hand_written_loop(fmus, loop, rate):
    comps, links = feedback(fmus, gain_rate=rate)
    data = simulate(comps, links, 0.3, H, algorithm="jacobi", loop=loop)
    xs, ys = by_hand_jacobi(30, rate)
    assert np.array_equal(data["int.x"], xs)
    assert np.array_equal(data["g.y"], ys)


@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_a_slow_component_steps_over_n_h_and_the_last_step_is_shorter(fmus, loop):
    # u = 1 on an integrator of rate 2 over 5 steps: doSteps from t_0, t_2 (2 h)
    # and t_4 (h, to t_5); x shows t at its points, held in between
    comps = [Component("int", fmus["Integrator"], {"u": 1.0}, rate=2)]
    data = simulate(comps, [], 5 * H, H, loop=loop, record=["int.x"])
    expected = [0.0, 0.0, 2 * H, 2 * H, 4 * H, 4 * H + H]
    assert np.allclose(data["int.x"], expected, rtol=0, atol=1e-15)


def test_the_rates_option_overrides_the_components(fmus):
    comps, links = feedback(fmus)
    data = simulate(comps, links, 0.3, H, rates={"g": 3})
    assert np.array_equal(data["int.x"], by_hand_gauss_seidel(30, 3)[0])


@pytest.mark.parametrize("rates, says", [
    ({"nobody": 2}, "rate of unknown instance(s) nobody"),
    ({"g": 0}, "the rate of g must be a whole number >= 1, got 0"),
    ({"g": 1.5}, "the rate of g must be a whole number >= 1, got 1.5"),
])
def test_a_bad_rate_is_refused(fmus, rates, says):
    comps, links = feedback(fmus)
    with pytest.raises(CoSimulationError) as err:
        simulate(comps, links, 0.3, H, rates=rates)
    assert says in str(err.value)


@pytest.mark.parametrize("loop", ["python", "compiled"])
@pytest.mark.parametrize("every, n_steps", [(10, 100), (7, 100), (1, 20), (200, 100)])
def test_record_every_keeps_every_nth_row_and_the_last(fmus, loop, every, n_steps, tmp_path):
    comps, links = feedback(fmus, gain_rate=2)
    full = simulate(comps, links, n_steps * H, H, loop=loop)
    kept = sorted(set(range(0, n_steps + 1, every)) | {n_steps})
    for output in (None, tmp_path / f"rows_{every}.csv"):
        data = simulate(comps, links, n_steps * H, H, loop=loop, record_every=every,
                        output_file=output)
        assert data.tobytes() == full[kept].tobytes()


def test_record_every_streams_more_rows_than_a_chunk(fmus, tmp_path):
    comps, links = feedback(fmus)
    full = simulate(comps, links, 30.0, H)            # 3001 rows
    data = simulate(comps, links, 30.0, H, record_every=3, output_file=tmp_path / "r.csv")
    assert data.tobytes() == full[::3].tobytes()


@pytest.mark.parametrize("every", [0, -2, 1.5, True])
def test_a_bad_record_every_is_refused(fmus, every):
    comps, links = feedback(fmus)
    with pytest.raises(CoSimulationError, match="record_every must be a whole number >= 1"):
        simulate(comps, links, 0.1, H, record_every=every)

"""The plant's sensors and its voltage saturation (issue 20) in the pure
equations (sensors.py, robot.py):

- the counter-based generator: splitmix64's published first output, its
  uniforms against an independent vectorized uint64 computation (bit for
  bit) and its normals against NumPy's Box-Muller (to an ulp or two), the
  mean and variance of 1e5 draws within statistical bounds, reproducible
  from the seed, different for other seeds and channels, independent of
  the order of the draws;
- quantize and the delay against closed forms; the defaults copy the
  state (no arithmetic: -0.0 stays -0.0);
- saturation against clip, before the effectiveness factor, and the
  defaults leave `advance_with_effects` as it was.
"""
import math

import numpy as np
import pytest

from mgsta_cosim.equations import robot, sensors

M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


def _splitmix64(x: np.ndarray) -> np.ndarray:
    """splitmix64 on a uint64 array (NumPy wraps modulo 2^64)."""
    with np.errstate(over="ignore"):
        z = x + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _uniforms(seed: int, k: np.ndarray, channel: int):
    s = _splitmix64(np.array([seed & 0xFFFFFFFFFFFFFFFF], np.uint64))
    r1 = _splitmix64(_splitmix64(_splitmix64(s ^ k.astype(np.uint64)) ^ np.uint64(channel)))
    r2 = _splitmix64(r1)
    one = np.uint64(1)
    return (((r1 >> np.uint64(11)) | one).astype(float) * 2.0 ** -53,
            ((r2 >> np.uint64(11)) | one).astype(float) * 2.0 ** -53)


def test_splitmix64_gives_its_published_first_outputs():
    """Seeded with 0, splitmix64's first outputs are 0xE220A8397B1DCDAF,
    0x6E789E6AA1B965F4 (the reference implementation's)."""
    assert sensors.splitmix64(0) == 0xE220A8397B1DCDAF
    assert sensors.splitmix64(0x9E3779B97F4A7C15) == 0x6E789E6AA1B965F4


def test_uniforms_and_normals_equal_an_independent_computation():
    k = np.arange(2000)
    for seed, channel in ((1, 0), (-7, 5), (2 ** 31 - 1, 3)):
        u1, u2 = _uniforms(seed, k, channel)
        ours = np.array([sensors.uniforms(seed, int(i), channel) for i in k])
        assert np.array_equal(ours[:, 0], u1) and np.array_equal(ours[:, 1], u2)
        assert u1.min() > 0.0 and u1.max() < 1.0
        normals = np.sqrt(-2.0 * np.log(u1)) * np.cos(2 * np.pi * u2)
        g = np.array([sensors.gauss(seed, int(i), channel) for i in k])
        np.testing.assert_allclose(g, normals, rtol=1e-14, atol=1e-15)


@pytest.mark.slow
def test_one_hundred_thousand_draws_are_standard_normal():
    """Mean 0 (|mean| < 5 / sqrt(N)), variance 1 (within 5 sqrt(2 / N)),
    P(|g| < 1) = 0.6827 and P(|g| < 2) = 0.9545 (within 5 binomial sigmas),
    the fourth moment 3 (within 5 sqrt(96 / N)); channels uncorrelated."""
    n = 100_000
    g = np.array([sensors.gauss(11, k, 2) for k in range(n)])
    assert abs(g.mean()) < 5 / math.sqrt(n)
    assert abs(g.var() - 1.0) < 5 * math.sqrt(2 / n)
    for c, p in ((1.0, 0.682689), (2.0, 0.954500)):
        assert abs(np.mean(np.abs(g) < c) - p) < 5 * math.sqrt(p * (1 - p) / n)
    assert abs(np.mean(g ** 4) - 3.0) < 5 * math.sqrt(96 / n)
    other = np.array([sensors.gauss(11, k, 3) for k in range(20_000)])
    assert abs(np.corrcoef(g[:20_000], other)[0, 1]) < 5 / math.sqrt(20_000)


def test_draws_are_reproducible_and_differ_by_seed_and_channel():
    draws = [sensors.gauss(1, k, 0) for k in range(100)]
    assert draws == [sensors.gauss(1, k, 0) for k in range(100)]
    for other in ([sensors.gauss(2, k, 0) for k in range(100)],
                  [sensors.gauss(1, k, 1) for k in range(100)],
                  [sensors.gauss(-1, k, 0) for k in range(100)]):
        assert not np.any(np.array(other) == np.array(draws))


def test_draws_do_not_depend_on_the_order_they_are_taken_in():
    order = np.random.default_rng(4).permutation(500)
    shuffled = {int(k): sensors.gauss(9, int(k), 4) for k in order}
    assert [shuffled[k] for k in range(500)] == [sensors.gauss(9, k, 4) for k in range(500)]


@pytest.mark.parametrize("x,step,expected", [
    (0.0004, 1e-3, 0.0), (0.0006, 1e-3, 1e-3), (-0.0006, 1e-3, -1e-3), (0.85, 0.25, 0.75),
    (0.88, 0.25, 1.0), (-0.88, 0.25, -1.0), (1.3, 0.5, 1.5), (7.0, 2.0, 8.0)])
def test_quantize_rounds_to_the_nearest_step(x, step, expected):
    """step floor(x / step + 0.5): the nearest multiple (a tie upwards, 7 -> 8 for step 2)."""
    assert sensors.quantize(x, step) == pytest.approx(expected, abs=1e-15)
    assert sensors.quantize(x, step) == step * math.floor(x / step + 0.5)


def test_the_defaults_copy_the_state():
    """sigma 0 and step 0: the measurement is x itself, -0.0 included."""
    q, dq = [-0.0, 1.2345678901234567, -3.0], [1e-300, -0.0, 5.5]
    qm, dqm = sensors.measured_state(q, dq, sensors.SensorModel(), 17)
    assert np.array(qm).tobytes() == np.array(q).tobytes()
    assert np.array(dqm).tobytes() == np.array(dq).tobytes()


def test_noise_then_quantization_closed_form():
    model = sensors.SensorModel(noise_q=(1e-3, 0.0, 2e-2), noise_dq=(0.0, 0.5, 0.0),
                                noise_seed=5, quant_q=(0.0, 1e-3, 1e-2), quant_dq=(0.1, 0.0, 0.0))
    q, dq = [0.3, -0.2, 1.0], [0.04, 1.5, -0.7]
    for k in (0, 1, 99):
        qm, dqm = sensors.measured_state(q, dq, model, k)
        g = [sensors.gauss(5, k, c) for c in range(6)]
        assert qm == [0.3 + 1e-3 * g[0], sensors.quantize(-0.2, 1e-3),
                      sensors.quantize(1.0 + 2e-2 * g[2], 1e-2)]
        assert dqm == [sensors.quantize(0.04, 0.1), 1.5 + 0.5 * g[4], -0.7]


@pytest.mark.parametrize("d", [0, 1, 5])
def test_delayed_index(d):
    assert [sensors.delayed_index(k, d) for k in range(8)] == [max(k - d, 0) for k in range(8)]


def test_saturation_is_clip_then_effectiveness():
    nu = np.array([13.0, -20.0, 4.0, -12.0])
    assert robot.saturated_voltages(nu, 0.0) is nu
    assert np.array_equal(robot.saturated_voltages(nu, 12.0), np.clip(nu, -12.0, 12.0))
    sc = robot.switched_constants(robot.RobotParameters(), robot.PlantEffects(
        effectiveness=(0.5, 1.0, 0.25, 1.0), fault_time=1.0, nu_max=12.0))
    assert np.array_equal(robot.applied_voltages(sc, nu, 0.5), np.clip(nu, -12, 12))
    assert np.array_equal(robot.applied_voltages(sc, nu, 1.0),
                          np.clip(nu, -12, 12) * [0.5, 1.0, 0.25, 1.0])
    assert np.array_equal(robot.last_applied_voltages(sc, nu, 0.9, 0.1, 4), np.clip(nu, -12, 12))
    assert np.array_equal(robot.last_applied_voltages(sc, nu, 0.9, 0.2, 2),
                          np.clip(nu, -12, 12) * [0.5, 1.0, 0.25, 1.0])


def test_saturated_plant_equals_the_plant_fed_clipped_voltages():
    par = robot.RobotParameters()
    w = lambda t: np.array([0.1 * t, 0.0, 0.01])  # noqa: E731
    nu = np.array([20.0, -3.0, 15.0, -30.0])
    q, dq = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.1, 0.5])
    limited = robot.switched_constants(par, robot.PlantEffects(nu_max=12.0))
    plain = robot.switched_constants(par, robot.PlantEffects())
    for integrator, n in ((1, 1), (2, 3)):
        got = robot.advance_with_effects(q, dq, nu, w, 0.0, 1e-3, n, integrator, limited)
        want = robot.advance_with_effects(q, dq, np.clip(nu, -12, 12), w, 0.0, 1e-3, n,
                                          integrator, plain)
        assert all(np.array_equal(a, b) for a, b in zip(got, want))
        # no limit (0) and a limit above every |nu_i| are the plant as it was
        base = robot.advance(q, dq, nu, w, 0.0, 1e-3, n, integrator, robot.constants(par))
        wide = robot.switched_constants(par, robot.PlantEffects(nu_max=30.0))
        for sc in (plain, wide):
            got = robot.advance_with_effects(q, dq, nu, w, 0.0, 1e-3, n, integrator, sc)
            assert all(np.array_equal(a, b) for a, b in zip(got, base))

"""The plant effects of issue 11 in the pure equations (robot.py): the
payload adds its mass and inertia to M (closed forms of M's entries and of
a constant push), a wheel's effectiveness scales its voltage (0 = that
wheel's nu_i = 0, 0.5 = half of it), each effect switches on at the first
substep whose start time is >= its switch time, and the defaults leave
`advance` bit for bit as it was."""
import math

import numpy as np
import pytest

from mgsta_cosim.equations import robot, validation

PAR = robot.RobotParameters()
FRICTIONLESS = robot.RobotParameters(fv=(0.0, 0.0, 0.0), fd=(0.0, 0.0, 0.0))
NO_W = lambda t: np.zeros(3)  # noqa: E731  (the disturbance w(t) = 0)
PUSH_X = robot.wheel_pinv(PAR.L, PAR.r) @ np.array([1.0, 0.0, 0.0])  # E nu = [1, 0, 0] (1/m V)


def _shaft(par):
    return par.J2 + par.Jm * par.re ** 2  # kg m^2


def test_loaded_inertia_matrix_closed_form():
    """M11 = M22 = m1 + m_p + 4 m2 + 4 (J2 + Jm re^2) / r^2 and
    M33 = 4 m2 (l1^2 + l2^2) + J1 + J_p + 4 J3 + 4 L^2 (J2 + Jm re^2) / r^2;
    E E^T is diagonal, so M is; M^-1 is its inverse."""
    mp, jp = 1.4, 0.03
    sc = robot.switched_constants(PAR, robot.PlantEffects(payload_mass=mp, payload_inertia=jp))
    for k, (m, j) in ((sc.unloaded, (0.0, 0.0)), (sc.loaded, (mp, jp))):
        m11 = PAR.m1 + m + 4 * PAR.m2 + 4 * _shaft(PAR) / PAR.r ** 2
        m33 = (4 * PAR.m2 * (PAR.l1 ** 2 + PAR.l2 ** 2) + PAR.J1 + j + 4 * PAR.J3
               + 4 * PAR.L ** 2 * _shaft(PAR) / PAR.r ** 2)
        np.testing.assert_allclose(k.M, np.diag([m11, m11, m33]), rtol=1e-14, atol=1e-12)
        np.testing.assert_allclose(k.Minv, np.diag([1 / m11, 1 / m11, 1 / m33]), rtol=1e-13,
                                   atol=1e-12)
    assert sc.loaded.M[0, 0] - sc.unloaded.M[0, 0] == pytest.approx(mp, rel=1e-14)
    assert sc.loaded.M[2, 2] - sc.unloaded.M[2, 2] == pytest.approx(jp, rel=1e-12)
    assert (sc.loaded.gain, sc.loaded.coriolis) == (sc.unloaded.gain, sc.unloaded.coriolis)


def _push(effects, t, h=1e-3, substeps=1, integrator=1, par=FRICTIONLESS, nu=PUSH_X):
    """q, dq after one step of length h from rest at time t (s)."""
    sc = robot.switched_constants(par, effects)
    return robot.advance_with_effects(np.zeros(3), np.zeros(3), nu, NO_W, t, h, substeps,
                                      integrator, sc)


@pytest.mark.parametrize("integrator", [1, 2])
def test_constant_push_uses_the_loaded_mass_from_payload_time(integrator):
    """From rest with no friction: x'' = gain (E nu)_x / M11, M11 with
    payload_mass from payload_time on, the Table I value before."""
    h, mp, tp = 1e-3, 1.4, 0.5
    gain = PAR.ka * PAR.re / PAR.ra
    m11 = PAR.m1 + 4 * PAR.m2 + 4 * _shaft(PAR) / PAR.r ** 2
    effects = robot.PlantEffects(payload_mass=mp, payload_time=tp)
    before = _push(effects, tp - h, h, integrator=integrator)[1]
    after = _push(effects, tp, h, integrator=integrator)[1]
    assert before[0] == pytest.approx(h * gain / m11, rel=1e-13)
    assert after[0] == pytest.approx(h * gain / (m11 + mp), rel=1e-13)
    assert abs(before[1]) < 1e-18 and abs(after[2]) < 1e-18


def test_payload_inertia_slows_the_turn():
    """A pure torque (E nu = [0, 0, 1]): theta'' = gain / M33, M33 with
    payload_inertia once the payload is on."""
    h, jp = 1e-3, 0.05
    gain = PAR.ka * PAR.re / PAR.ra
    m33 = (4 * PAR.m2 * (PAR.l1 ** 2 + PAR.l2 ** 2) + PAR.J1 + 4 * PAR.J3
           + 4 * PAR.L ** 2 * _shaft(PAR) / PAR.r ** 2)
    torque = robot.wheel_pinv(PAR.L, PAR.r) @ np.array([0.0, 0.0, 1.0])
    dq = _push(robot.PlantEffects(payload_inertia=jp, payload_time=0.0), 0.0, h, nu=torque)[1]
    assert dq[2] == pytest.approx(h * gain / (m33 + jp), rel=1e-12)


def _random_step(rng, effects, nu, substeps=3, integrator=2):
    q, dq = rng.normal(size=3), rng.normal(size=3)
    sc = robot.switched_constants(PAR, effects)
    w = lambda t: np.array([0.3, -0.2, 0.05]) * np.sin(t)  # noqa: E731
    return robot.advance_with_effects(q, dq, nu, w, 0.25, 1e-2, substeps, integrator, sc)


def test_dead_wheel_equals_its_voltage_zero_and_half_effectiveness_halves_it():
    rng_seed = 4
    nu = np.array([6.0, -3.0, 2.5, 9.0])
    for wheel in range(4):
        eff = [1.0] * 4
        eff[wheel] = 0.0
        dead = _random_step(np.random.default_rng(rng_seed), robot.PlantEffects(effectiveness=eff), nu)
        zero = nu.copy()
        zero[wheel] = 0.0
        off = _random_step(np.random.default_rng(rng_seed), robot.PlantEffects(), zero)
        assert all(np.array_equal(a, b) for a, b in zip(dead, off)), wheel
        eff[wheel] = 0.5
        half = _random_step(np.random.default_rng(rng_seed), robot.PlantEffects(effectiveness=eff), nu)
        halved = nu.copy()
        halved[wheel] = nu[wheel] / 2
        ref = _random_step(np.random.default_rng(rng_seed), robot.PlantEffects(), halved)
        assert all(np.array_equal(a, b) for a, b in zip(half, ref)), wheel
        assert not np.array_equal(half[1], off[1])
    assert np.array_equal(robot.effective_voltages(nu, [1, 0.5, 0, 0.25]), [6.0, -1.5, 0.0, 2.25])


@pytest.mark.parametrize("j_switch", [0, 1, 2, 3])
def test_switch_at_the_first_substep_starting_at_or_after_the_time(j_switch):
    """4 Euler substeps of hs = 2^-12 s from t = 1 s (exact binary times):
    with the payload time on the start of substep j, substeps j.. carry the
    loaded mass, so dq_x = hs (j a0 + (4 - j) a1); one ulp later the switch
    moves to substep j + 1. The fault the same on effectiveness 0."""
    h, n, t = 2.0 ** -10, 4, 1.0
    hs = h / n
    gain = PAR.ka * PAR.re / PAR.ra
    m11 = PAR.m1 + 4 * PAR.m2 + 4 * _shaft(PAR) / PAR.r ** 2
    a0, a1 = gain / m11, gain / (m11 + 2.0)
    t_switch = t + j_switch * hs
    for when, j in ((t_switch, j_switch), (math.nextafter(t_switch, math.inf), j_switch + 1)):
        dq = _push(robot.PlantEffects(payload_mass=2.0, payload_time=when), t, h, n)[1]
        assert dq[0] == pytest.approx(hs * (j * a0 + (n - j) * a1), rel=1e-13), (when, j)
        dq = _push(robot.PlantEffects(effectiveness=(0.0,) * 4, fault_time=when), t, h, n)[1]
        assert dq[0] == pytest.approx(hs * j * a0, rel=1e-13, abs=1e-300), (when, j)


def test_rk4_holds_the_substep_constants_over_its_stages():
    """A switch time inside a substep (at its midpoint stage) leaves that
    substep unloaded: RK4 on a constant push gives dq = h a0 exactly."""
    h = 1e-3
    gain = PAR.ka * PAR.re / PAR.ra
    m11 = PAR.m1 + 4 * PAR.m2 + 4 * _shaft(PAR) / PAR.r ** 2
    dq = _push(robot.PlantEffects(payload_mass=3.0, payload_time=0.2 + h / 2), 0.2, h,
               integrator=2)[1]
    assert dq[0] == pytest.approx(h * gain / m11, rel=1e-13)


@pytest.mark.parametrize("integrator,substeps", [(1, 1), (1, 5), (2, 1), (2, 3)])
def test_defaults_leave_advance_bit_identical(integrator, substeps):
    rng = np.random.default_rng(7)
    sc = robot.switched_constants(PAR, robot.PlantEffects())
    k = robot.constants(PAR)
    w = lambda t: np.array([0.5 * np.sin(t), 0.5 * np.cos(t), 0.05 * np.sin(2 * t)])  # noqa: E731
    for _ in range(50):
        q, dq, nu = rng.normal(size=3), rng.normal(size=3) * 2, rng.normal(size=4) * 12
        t = rng.uniform(0, 10)
        new = robot.advance_with_effects(q, dq, nu, w, t, 1e-3, substeps, integrator, sc)
        old = robot.advance(q, dq, nu, w, t, 1e-3, substeps, integrator, k)
        assert all(np.array_equal(a, b) for a, b in zip(new, old))


@pytest.mark.parametrize("value,reason", [
    (-0.1, "must lie in [0, 1]"), (1.5, "must lie in [0, 1]"), (math.nan, "is not finite"),
    (math.inf, "is not finite"), (-math.inf, "is not finite")])
def test_fraction_refuses_outside_the_unit_interval(value, reason):
    assert validation.fraction("effectiveness[2]", value) == f"effectiveness[2] = {value!r} {reason}"


@pytest.mark.parametrize("value", [0.0, 1.0, 0.5, 5e-324])
def test_fraction_admits_the_unit_interval(value):
    assert validation.fraction("effectiveness[1]", value) is None

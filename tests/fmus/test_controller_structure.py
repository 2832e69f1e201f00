"""The controllers' `structure` (issue 21, item 4): 1 the paper's law
u = -k1 phi1(s) + b G0(q)^-1 v (eq:GSTA, the default), 2 the G0-normalised
u = G0(q)^-1 (-k1 phi1(s) + b v), in both controller FMUs. Structure 2's
outputs equal a hand-written law at random states (and both twins agree bit
for bit); structure 1 set explicitly is the default run, bit for bit; the
closed loop with structure 2 is the same in both twins, its controller
columns recomputed from its inputs; its implicit step (G0 replaced by I in
the solve) solves its equations and runs in both twins bit for bit; bad
codes are refused with a reason."""
import numpy as np
import pytest

from helpers import hand_written_law
from hosts.fmu_driver import INPUTS, OUTPUTS, Driven, drive
from mgsta_cosim import study
from mgsta_cosim.equations import implicit as im
from mgsta_cosim.equations import mgsta

H = 1e-3
CONTROLLERS = ["MGSTAController.fmu", "MGSTAControllerNative.fmu"]
PAR = mgsta.ControllerParameters()
SCENARIO_PAR = {"paper": PAR, "matched": mgsta.matched_parameters()}   # study's nominal models
NU, U, S, V = (slice(OUTPUTS.index(f"{n}[1]"), OUTPUTS.index(f"{n}[1]") + k)
               for n, k in (("nu", 4), ("u", 3), ("s", 3), ("v", 3)))


def random_inputs(seed, n=25):
    """n rows of random q, dq, qd, dqd (INPUTS order); row 7 has s = 0."""
    rng = np.random.default_rng(seed)
    rows = rng.normal(scale=2.0, size=(n, 12))
    rows[7, 6:12] = rows[7, 0:6]
    return rows


@pytest.mark.parametrize("seed", range(3))
def test_structure_two_is_the_normalised_law_at_random_states(models, seed):
    """Both twins: nu, u, s, v equal the hand-written law (to rounding), G0 u
    = -k1 phi1(s) + b v, and the twins agree bit for bit with each other and
    with mgsta.control(structure=2)."""
    inputs = random_inputs(seed)
    v0 = np.random.default_rng(100 + seed).normal(size=3)
    start = {"structure": 2, **{f"v0[{i + 1}]": v0[i] for i in range(3)}}
    got = {fmu: drive(models / fmu, inputs, H, start) for fmu in CONTROLLERS}
    assert np.array_equal(got[CONTROLLERS[0]], got[CONTROLLERS[1]])
    out, v = got[CONTROLLERS[0]], v0.copy()
    for k, row in enumerate(inputs):
        q, dq, qd, dqd = row[0:3], row[3:6], row[6:9], row[9:12]
        s, u, nu, vdot = hand_written_law(q, dq, qd, dqd, v, structure=2)
        np.testing.assert_allclose(out[k, S], s, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(out[k, U], u, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(out[k, NU], nu, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(out[k, V], v, rtol=1e-12, atol=1e-14)
        G0 = mgsta.nominal_input_matrix(q[2], PAR.Mn, PAR.kan, PAR.ran, PAR.ren)
        f = mgsta.phi1(out[k, S], PAR.alpha, PAR.beta, PAR.p)
        np.testing.assert_allclose(G0 @ out[k, U], -PAR.k1 * f + PAR.b * out[k, V],
                                   rtol=1e-12, atol=1e-12)
        law = mgsta.control(q, dq, qd, dqd, out[k, V], PAR, structure=mgsta.G0_NORMALISED)
        assert np.array_equal(out[k, :V.start], np.concatenate([law.nu, law.u, law.s]))
        v = v + H * vdot
    assert np.all(out[7, S] == 0.0)
    paper = drive(models / CONTROLLERS[1], inputs, H,
                  {k: x for k, x in start.items() if k != "structure"})
    assert not np.array_equal(paper[:, U], out[:, U])      # another law
    assert np.array_equal(paper[:1, S], out[:1, S])         # the same s


def test_the_two_structures_differ_by_where_g0_inverse_applies():
    """mgsta.control_input: at v = 0 they differ (G0^-1 on phi1 or not), at
    s = 0 they coincide (b G0^-1 v in both); an unknown code raises."""
    s, v, theta = np.array([0.3, -0.1, 0.2]), np.array([0.5, 0.2, -0.4]), 0.7
    G0inv = mgsta.nominal_input_matrix_inv(theta, PAR.Mn, PAR.kan, PAR.ran, PAR.ren)
    f = mgsta.phi1(s, PAR.alpha, PAR.beta, PAR.p)
    zero = np.zeros(3)
    np.testing.assert_allclose(mgsta.control_input(s, zero, theta, PAR, 1), -PAR.k1 * f)
    np.testing.assert_allclose(mgsta.control_input(s, zero, theta, PAR, 2), G0inv @ (-PAR.k1 * f))
    np.testing.assert_allclose(mgsta.control_input(zero, v, theta, PAR, 1),
                               mgsta.control_input(zero, v, theta, PAR, 2), rtol=1e-15)
    with pytest.raises(ValueError, match=r"structure = 3 must be one of 1 \(paper\)"):
        mgsta.control_input(s, v, theta, PAR, 3)


def test_structure_one_set_is_the_default_paper_run(models):
    """structure = 1 set explicitly: the paper run of the default, every
    column bit for bit (both twins; the recorded run of before is
    test_native_golden's and test_controller_sampling's)."""
    for fmus in ("native", "python"):
        default = study.run(models, "paper", stop_time=0.5, step=H, fmus=fmus)
        one = study.run(models, "paper", stop_time=0.5, step=H, fmus=fmus,
                        start_values={"controller.structure": 1})
        assert default.error is None and one.error is None
        for name in default.data.dtype.names:
            assert np.array_equal(default.data[name], one.data[name]), name


@pytest.mark.slow
@pytest.mark.parametrize("scenario, sample_steps", [("paper", 1), ("matched", 5)])
def test_closed_loop_with_structure_two_is_the_same_in_both_twins(models, scenario,
                                                                   sample_steps):
    """1 s with structure 2 (sampled too): native = python in every column;
    the controller's nu, u, s, v recomputed from its recorded inputs by
    mgsta.control(structure=2) and the sampled Euler integrator. (The paper
    scenario with N = 5 diverges: docs/fmus.md, "The controller structure".)"""
    start = {"controller.structure": 2, "controller.sample_steps": sample_steps}
    runs = {fmus: study.run(models, scenario, stop_time=1.0, step=H, fmus=fmus,
                            start_values=start) for fmus in ("native", "python")}
    native, python = runs["native"].data, runs["python"].data
    assert runs["native"].error is None and runs["python"].error is None
    for name in native.dtype.names:
        assert np.array_equal(native[name], python[name]), name
    inputs = np.stack([native[f"controller.{n}"] for n in INPUTS], axis=1)
    outputs = np.stack([native[f"controller.{n}"] for n in OUTPUTS], axis=1)
    v, held = np.zeros(3), None
    for k, row in enumerate(inputs):
        if k % sample_steps == 0:
            par = SCENARIO_PAR[scenario]
            law = mgsta.control(row[0:3], row[3:6], row[6:9], row[9:12], v, par,
                                structure=mgsta.G0_NORMALISED)
            held = np.concatenate([law.nu, law.u, law.s])
            step_v = v + (sample_steps * H) * mgsta.integrator_rate(law.s, par)
        assert np.array_equal(outputs[k], np.concatenate([held, v])), k
        if k % sample_steps == 0:
            v = step_v
    assert np.all(np.isfinite(outputs))
    paper = study.run(models, scenario, stop_time=1.0, step=H, fmus="native").data
    assert not np.array_equal(paper["controller.u[1]"], native["controller.u[1]"])


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_structure_is_a_unitless_integer_parameter(models, fmu):
    inst = Driven(models / fmu)
    [var] = [v for v in inst.md.modelVariables if v.name == "structure"]
    assert (var.type, var.causality, var.variability, var.start) == (
        "Integer", "parameter", "fixed", "1")
    assert "no unit" in var.description and "G0-normalised" in var.description
    assert var.unit is None
    inst.close()


@pytest.mark.parametrize("value", [0, 3, -1, 2147483647, -2147483648])
def test_bad_structure_is_refused_with_the_same_reason(models, value):
    """fmi2Error, the structure kept at 1, the same logged reason from both twins."""
    reasons = []
    for fmu in CONTROLLERS:
        inst = Driven(models / fmu)
        status = inst.status_of(inst.slave.setInteger, [inst.vr["structure"]], [value])
        assert status == "error"
        assert inst.get_integer(["structure"]) == [1]
        [message] = [e for e in inst.errors() if "structure = " in e]
        reasons.append(message)
        inst.close()
    assert reasons[0] == reasons[1] == (
        f"structure = {value} must be one of 1 (paper), 2 (G0-normalised)")


def hand_phi(y, power):
    """(alpha ||y||^-p + beta) y and c(y) phi1(y) at the default alpha, beta, p,
    by NumPy's norm (independent of mgsta)."""
    n = np.linalg.norm(y)
    r = n ** -0.4 if n > 0 else 0.0
    f1 = (r + 1.0) * y
    return f1 if power == 1 else (0.6 * r + 1.0) * f1


@pytest.mark.parametrize("variant", [im.IMPLICIT, im.IMPLICIT_D])
@pytest.mark.parametrize("seed", range(4))
def test_implicit_step_of_structure_two_solves_its_equations(variant, seed):
    """implicit_step(structure=2), at any heading (also |theta| >= pi/2, where
    the paper structure's solve fails): y = p_{k+1} + e_k solves y + h k1
    phi1(y) + h^2 b k2 phi2(y) = w (G0 replaced by I), v_{k+1} = v_k - h k2
    phi2(y), G0 u_k = -k1 phi1(y) + b v_{k+1}, s_k + h G0 u_k = p_{k+1}."""
    rng = np.random.default_rng(seed)
    s, v, prediction = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    theta, h = rng.uniform(-3.0, 3.0), 10.0 ** rng.uniform(-4, -1)
    step = im.implicit_step(s, v, prediction, theta, h, PAR, variant, mgsta.G0_NORMALISED)
    assert step.status == im.OK and step.iterations > 0
    e = s - prediction if variant == im.IMPLICIT_D else np.zeros(3)
    y = step.p_next + e
    w = s + e + h * 3.0 * v
    np.testing.assert_allclose(y + h * 42.0 * hand_phi(y, 1) + h * h * 3.0 * 13.0 * hand_phi(y, 2),
                               w, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(step.v_next, v - h * 13.0 * hand_phi(y, 2), rtol=1e-11, atol=1e-12)
    G0 = mgsta.nominal_input_matrix(theta, PAR.Mn, PAR.kan, PAR.ran, PAR.ren)
    np.testing.assert_allclose(G0 @ step.u, -42.0 * hand_phi(y, 1) + 3.0 * step.v_next,
                               rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(s + h * (G0 @ step.u), step.p_next, rtol=1e-11, atol=1e-12)
    paper = im.implicit_step(s, v, prediction, theta, h, PAR, variant)
    assert not np.array_equal(paper.u, step.u)


@pytest.mark.parametrize("mode", [im.IMPLICIT, im.IMPLICIT_D])
@pytest.mark.parametrize("order", ["structure first", "discretization first"])
def test_implicit_structure_two_in_both_twins(models, mode, order):
    """Structure 2 with discretization 2 or 3 (set in either order): both
    twins give the outputs of implicit_step(structure=2) chained over random
    inputs (v and the prediction p carried), bit for bit, with heading
    beyond pi/2 too; the iterations are the solve's."""
    inputs = random_inputs(11, n=20)
    pairs = [("structure", 2), ("discretization", mode)]
    if order == "discretization first":
        pairs.reverse()
    got = {}
    for fmu in CONTROLLERS:
        inst = Driven(models / fmu).initialize(**dict(pairs), h=H)
        rows = []
        for k, row in enumerate(inputs):
            inst.set(INPUTS, row)
            rows.append(inst.get(OUTPUTS + ["iterations[1]"]))
            inst.step(k, H)
            assert not inst.errors(), inst.log
        inst.close()
        got[fmu] = np.array(rows)
    assert np.array_equal(got[CONTROLLERS[0]], got[CONTROLLERS[1]])
    v, prediction = np.zeros(3), None
    for k, row in enumerate(inputs):
        s = mgsta.sliding_variable(row[0:3], row[3:6], row[6:9], row[9:12], PAR.Theta)
        step = im.implicit_step(s, v, prediction, row[2], H, PAR, mode, mgsta.G0_NORMALISED)
        expected = np.concatenate([mgsta.voltages(step.u, PAR), step.u, s, v,
                                   [step.iterations]])
        assert np.array_equal(got[CONTROLLERS[0]][k], expected), k
        v, prediction = step.v_next, step.p_next
    assert np.any(np.abs(inputs[:, 2]) > np.pi / 2)


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_fmu_state_keeps_the_structure(models, fmu):
    """A state saved with structure 2 and restored into a paper-law
    instance continues as structure 2 (serialized and restored)."""
    inputs = random_inputs(5, n=12)
    reference = drive(models / fmu, inputs, H, {"structure": 2})
    source = Driven(models / fmu).initialize(structure=2)
    for k in range(6):
        source.set(INPUTS, inputs[k])
        source.step(k, H)
    blob = source.slave.serializeFMUstate(source.slave.getFMUstate())
    source.close()
    target = Driven(models / fmu, name="target").initialize()
    target.slave.setFMUstate(target.slave.deSerializeFMUstate(blob))
    assert target.get_integer(["structure"]) == [2]
    for k in range(6, 12):
        target.set(INPUTS, inputs[k])
        assert np.array_equal(target.get(OUTPUTS), reference[k]), k
        target.step(k, H)
    target.close()

"""The per-plant certificate (issue 21, item 1) against independent
computations: closed forms for a scalar input-gain mismatch, the general
sampler of bounds.estimate_constants on robot_model, and the verdicts."""
import math
import time
from dataclasses import replace

import numpy as np
import pytest

from mgsta_cosim.design.algorithm import feasibility_margin
from mgsta_cosim.design.bounds import FEASIBILITY_TERMS, Sampling, estimate_constants
from mgsta_cosim.design.certificate import (Case, case_from_values, certify, fast_constants,
                                            margin_of, verdict)
from mgsta_cosim.design.examples import PLANT, RobotBox, loaded_plant, robot_controller, robot_model

MATCHED = robot_controller("matched")
FAST = Sampling(directions=24, decades=(-12, 12), per_decade=1)


def _scalar_margin(d, p):
    """Normalised law, I + Delta_G = d I: g_m = gamma1 = 2d, gamma3 = d^2/(1-p)^2,
    gamma4 = 2d(d-1) lambda with lambda = 1/(1-p) if d > 1 else 1, gamma5 = (d-1)^2."""
    lam = 1 / (1 - p) if d > 1 else 1.0
    return 4 * d * d - 2 * d * (d - 1) * lam - 2 * d / (1 - p) * abs(d - 1)


@pytest.mark.parametrize("d", [0.3, 0.8, 1.0, 1.5, 2.4])
def test_normalised_margin_is_the_closed_form_for_a_scalar_mismatch(d):
    """A torque constant k_a = d k_an with the matched nominal: kappa = d in every channel."""
    case = Case(plant=replace(PLANT, ka=d * PLANT.ka), ctrl=MATCHED, structure="normalised")
    margin, _ = margin_of(fast_constants(case))
    assert margin == pytest.approx(_scalar_margin(d, 0.4), rel=1e-9, abs=1e-12)


def test_normalised_scalar_mismatch_is_certified_between_one_quarter_and_five_halves():
    """At p = 0.4 the closed form is 4d^2 - 2d(1-d)p/(1-p) (d < 1) and 4d^2 - 4d(d-1)/(1-p)
    (d > 1): zero at d = 1/4 and d = 1/p = 5/2."""
    for d, sign in ((0.24, -1), (0.26, 1), (2.49, 1), (2.51, -1)):
        case = Case(plant=replace(PLANT, ka=d * PLANT.ka), ctrl=MATCHED, structure="normalised")
        assert math.copysign(1, margin_of(fast_constants(case))[0]) == sign


@pytest.mark.parametrize("nominal", ["paper", "table", "matched"])
@pytest.mark.parametrize("structure", ["paper", "normalised"])
def test_fast_margin_agrees_with_the_general_sampler(nominal, structure):
    """Same constants from bounds.estimate_constants (||x|| over 25 decades, the
    RobotBox's contexts): the fast path's lambda = 1/(1-p) is the closure, so it
    is at most as large, and close."""
    ctrl = robot_controller(nominal)
    k = fast_constants(Case(ctrl=ctrl, structure=structure))
    c = estimate_constants(robot_model(RobotBox(grid=9), ctrl=ctrl, structure=structure), FAST,
                           FEASIBILITY_TERMS)
    fast, sampled = margin_of(k)[0], feasibility_margin(c)
    assert fast <= sampled + 1e-9
    assert fast == pytest.approx(sampled, rel=2e-3, abs=1e-6)


def test_paper_nominal_margin_is_minus_540_and_table_nominal_normalised_is_feasible():
    assert margin_of(fast_constants(Case()))[0] == pytest.approx(-540.06, abs=0.05)
    table = robot_controller("table")
    assert margin_of(fast_constants(Case(ctrl=table)))[0] == pytest.approx(-0.1535, abs=1e-3)
    assert margin_of(fast_constants(Case(ctrl=table, structure="normalised")))[0] == \
        pytest.approx(_scalar_margin(58 / 57, 0.4), rel=1e-9)


def test_the_phases_are_taken_jointly():
    """With a payload and a weak wheel the constants are extremes over the
    four phases, so the margin is at most each phase's."""
    case = Case(ctrl=MATCHED, payload_mass=0.3, payload_inertia=0.005, effectiveness=(0.9, 1, 1, 1))
    assert len(case.phases()) == 4
    joint = margin_of(fast_constants(case))[0]
    for plant, eff in case.phases():
        alone = Case(plant=plant, ctrl=MATCHED, effectiveness=eff)
        assert joint <= margin_of(fast_constants(alone))[0] + 1e-12
    assert case.phases()[2][0] == loaded_plant(0.3, 0.005) and case.phases()[1][1] == (0.9, 1, 1, 1)


def test_case_from_run_values():
    case = case_from_values({"robot.m1": 3.0, "robot.fv[2]": 2e-4, "controller.Mn[3]": 0.2,
                             "controller.k1": 50, "controller.structure": 2,
                             "robot.payload_mass": 0.5, "robot.effectiveness[1]": 0.7,
                             "robot.w_amp[1]": 0.5, "robot.w_freq[1]": 1.0, "robot.q0[1]": 0.3})
    assert case.plant.m1 == 3.0 and case.plant.fv == (1e-4, 2e-4, 1e-4)
    assert case.ctrl.Mn == (7.7341, 7.7341, 0.2) and case.ctrl.k1 == 50.0
    assert case.structure == "normalised" and case.payload_mass == 0.5
    assert case.effectiveness == (0.7, 1.0, 1.0, 1.0) and case.w_amp == (0.5, 0.0, 0.0)
    assert case_from_values({}) == Case()


def test_verdicts():
    paper = certify(Case())
    assert paper.margin < 0 and not paper.certified and paper.q_min_eig is None
    assert "Assumption 1.2 fails" in paper.assumption
    assert verdict(paper, "converged") == "not certified"
    assert verdict(paper, "diverged") == verdict(paper, "not converged") == "falsified"
    assert verdict(paper, "failed") == "not certified"
    # matched nominal at p = 1/2: the margin holds but 42/13 fail the Q check
    m = certify(Case(ctrl=replace(MATCHED, p=0.5)))
    assert m.margin > 0 and m.assumption == "" and m.q_min_eig < 0 and not m.certified


@pytest.mark.slow
def test_algorithm_1_gains_are_certified_on_the_matched_plant():
    """k1 = 544.6, k2 = 6.70e5, Algorithm 1's at p = 1/2 (docs/design.md)."""
    ctrl = replace(MATCHED, p=0.5, k1=544.59, k2=670178.0)
    cert = certify(Case(ctrl=ctrl))
    assert cert.certified and cert.q_min_eig > 0 and verdict(cert, "converged") == "certified"


def test_a_few_ms_per_plant():
    case = Case(ctrl=MATCHED, payload_mass=0.3, payload_inertia=0.005, effectiveness=(0.9, 1, 1, 1))
    certify(case)
    start = time.perf_counter()
    for _ in range(10):
        certify(case)
    assert (time.perf_counter() - start) / 10 < 0.1   # ~12 ms here with 4 phases, ~3 ms with 1
    assert np.isfinite(certify(case).margin)


@pytest.mark.slow
def test_the_normalised_law_gets_modest_certified_gains():
    """58/57 nominal, p = 1/2, normalised: Algorithm 1 finds k1 ~ 19, k2 ~ 140
    (docs/design.md, section 7) and Q is positive definite on fresh samples."""
    from mgsta_cosim.design.algorithm import check_q, design_gains
    ctrl = replace(robot_controller("table"), p=0.5)
    model = robot_model(RobotBox(grid=3), ctrl=ctrl, structure="normalised")
    c = estimate_constants(model, Sampling(directions=12, per_decade=1))
    d = design_gains(c, model.b)
    assert d.feasible and 5 < d.k1 < 50 and 20 < d.k2 < 500
    assert check_q(model, d, Sampling(directions=12, per_decade=1, seed=1)).min_eig_exact > 0

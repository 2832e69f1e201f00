"""The largest certified box (issue 21, item 2) against independent
computations: a closed form for the normalised law when only the motor
constants vary, and a separate bisection with the general sampler
(bounds.estimate_constants on robot_model) for the paper's structure."""
import itertools
from dataclasses import replace

import numpy as np
import pytest

from mgsta_cosim.design.algorithm import feasibility_margin
from mgsta_cosim.design.bounds import FEASIBILITY_TERMS, Sampling, estimate_constants
from mgsta_cosim.design.box import centre_values, largest_box, matched_nominal, scaled
from mgsta_cosim.design.certificate import (case_from_values, default_values, fast_constants,
                                            margin_of)
from mgsta_cosim.design.examples import PLANT, RobotBox, robot_controller, robot_model

BASE = default_values()
KA, RA = PLANT.ka, PLANT.ra


def test_scaling_about_the_centre_and_clamping():
    ranges = {"robot.m1": (2.24, 3.36), "robot.payload_mass": (0.0, 1.4),
              "robot.effectiveness[1]": (0.5, 1.0)}
    centre = centre_values(BASE, ranges)
    assert centre == {"robot.m1": 2.8, "robot.payload_mass": 0.0, "robot.effectiveness[1]": 1.0}
    v = scaled(centre, ranges, 0.1, np.array([1.0, 1.0, -1.0]))
    assert v == pytest.approx({"robot.m1": 2.856, "robot.payload_mass": 0.14,
                               "robot.effectiveness[1]": 0.95})


def test_normalised_box_of_the_motor_constants_is_the_closed_form():
    """k_a and r_a -+ 50 % (eps scales both): kappa = d = (1 + x)/(1 - x) at the
    worst corner, x = eps/2; the normalised law's scalar closed form is
    certified for d in (1/4, 5/2) at p = 0.4, so eps* = 2 * 3/7 = 6/7."""
    ranges = {"robot.ka": (0.5 * KA, 1.5 * KA), "robot.ra": (0.5 * RA, 1.5 * RA),
              "robot.fv[1]": (0.0, 1.0)}
    r = largest_box(BASE, ranges, "normalised", tol=1e-3)
    assert r.inner <= 6 / 7 <= r.outer and r.outer / r.inner < 1.0011
    assert r.held == ["robot.fv[1]"] and r.checked["corners"] == "all 4 corners"
    assert r.breaker["robot.ka"] > KA and r.breaker["robot.ra"] < RA   # the upper end d -> 5/2


def test_a_box_certified_up_to_one_and_a_centre_that_is_not():
    r = largest_box(BASE, {"robot.ka": (0.9 * KA, 1.1 * KA)}, "normalised")
    assert r.epsilon == 1.0 and r.outer is None
    bad = largest_box(BASE, {"robot.ka": (0.9 * KA, 1.1 * KA)}, "paper", nominal="spec")
    assert bad.epsilon == 0.0 and bad.outer == 0.0 and bad.centre_margin == pytest.approx(-540.06, abs=0.05)


def _sampler_margin(d_ka, structure):
    """(eq:FeasibCond) by the general sampler for k_a = d_ka k_a(Table I), matched nominal."""
    plant = replace(PLANT, ka=d_ka * KA)
    model = robot_model(RobotBox(grid=5, omega_max=1e-9), plant=plant,
                        ctrl=robot_controller("matched"), structure=structure)
    c = estimate_constants(model, Sampling(directions=16, per_decade=1), FEASIBILITY_TERMS)
    return feasibility_margin(c)


@pytest.mark.slow
def test_paper_structure_box_against_a_separate_bisection_with_the_sampler():
    """k_a -+ 20 %: bisect the sampler's margin at both ends of the box on its own
    (the margin does not depend on theta' or the error box: few contexts)."""
    ranges = {"robot.ka": (0.8 * KA, 1.2 * KA)}
    r = largest_box(BASE, ranges, "paper", tol=1e-3)
    lo, hi = 0.0, 1.0
    while hi - lo > 2e-3:
        mid = 0.5 * (lo + hi)
        ok = min(_sampler_margin(1 + 0.2 * mid, "paper"), _sampler_margin(1 - 0.2 * mid, "paper")) > 0
        lo, hi = (mid, hi) if ok else (lo, mid)
    assert r.inner == pytest.approx(lo, rel=0.03, abs=2e-3)   # the fast path's closure of lambda
    assert r.inner <= hi
    assert "2 sqrt(gamma3 gamma5)" in r.binding


def test_matched_nominal_is_the_centre_plant():
    """Delta_G = 0: gamma4 = gamma5 = 0, gamma1 = 2 and the margin is 2 g_m with
    g_m = 2 (k_a r_e / r_a) cos(theta_max) / M11 (M11 of the section's formula)."""
    values = matched_nominal({**BASE, "robot.m1": 3.0, "robot.re": 60.0})
    case = case_from_values(values)
    assert case.ctrl.ren == 60.0 and case.ctrl.kan == KA
    k = fast_constants(case)
    p = case.plant
    shaft = p.J2 + p.Jm * p.re ** 2
    m11 = p.m1 + 4 * p.m2 + 4 * shaft / p.r ** 2
    assert k["gamma5"] < 1e-24 and abs(k["gamma4"]) < 1e-12
    assert k["g_m"] == pytest.approx(2 * p.ka * p.re / p.ra * np.cos(RobotBox().theta_max) / m11,
                                     rel=1e-12)
    assert margin_of(k)[0] == pytest.approx(2 * k["g_m"], rel=1e-9)


def test_the_inner_bound_holds_on_every_corner_of_a_small_box():
    """Six parameters (64 corners, all checked) and the claim re-checked by hand."""
    ranges = {"robot.m1": (2.24, 3.36), "robot.J1": (0.0486, 0.073), "robot.re": (55.1, 60.9),
              "robot.ka": (0.01235, 0.01365), "robot.payload_mass": (0.0, 1.4),
              "robot.effectiveness[1]": (0.5, 1.0)}
    r = largest_box(BASE, ranges, "paper")
    centre = centre_values(BASE, ranges)
    fixed = matched_nominal({**BASE, **centre})
    for u in itertools.product((-1.0, 1.0), repeat=len(ranges)):
        v = scaled(centre, ranges, r.inner, np.array(u))
        assert margin_of(fast_constants(case_from_values({**fixed, **v})))[0] > 0
    assert margin_of(fast_constants(case_from_values({**fixed, **r.breaker})))[0] <= 0

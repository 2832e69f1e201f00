"""A run's verdict from its trajectory (issue #20, items 1 and 4), on
trajectories whose answer is known in closed form: exponential decay
(reaching time ln(s0/0.01)/a), exponential growth, a bounded oscillation;
the last entry into the ball; the plant's events and the floor's window."""
import math

import numpy as np
import pytest

from mgsta_cosim.study import verdict
from mgsta_cosim.study.verdict import CONVERGED, DIVERGED, NOT_CONVERGED

H = 1e-3


def times(stop):
    """The times of a run to `stop` s at 1 ms, computed as k h."""
    return np.arange(round(stop / H) + 1) * H


def first_step_after(t_cross):
    """The first grid time k h strictly after `t_cross` (s)."""
    return (math.floor(t_cross / H) + 1) * H


def test_an_exponential_decay_converges_at_its_closed_form_reaching_time():
    t = times(10.0)
    s = 2.0 * np.exp(-1.5 * t)
    crossing = math.log(2.0 / verdict.REACHED) / 1.5           # 2 e^{-1.5 t} = 0.01
    assert verdict.reaching_time(t, s) == pytest.approx(first_step_after(crossing), abs=1e-12)
    judged = verdict.verdict(t, s)
    assert judged.status == CONVERGED
    assert f"from t = {first_step_after(crossing):.6g} s" in judged.reason


def test_the_reaching_time_is_the_last_entry_into_the_ball():
    """||s|| dips below 0.01 at 1 s, leaves it at 2 s, enters again at 3 s."""
    t = times(10.0)
    s = np.where((t >= 1.0) & (t < 2.0), 5e-3, 1.0)
    s = np.where(t >= 3.0, 1e-3, s)
    assert verdict.reaching_time(t, s) == pytest.approx(3.0, abs=1e-12)
    assert verdict.reaching_time(t, np.full_like(t, 1e-3)) == 0.0    # in the ball from t0
    assert math.isnan(verdict.reaching_time(t, np.where(t < 9.0, 1e-3, 1.0)))   # out at the end


def test_an_exponential_growth_diverges():
    """e^{0.32 t} (the robot's growth rate at large ||s||): the second half's
    peak is e^{0.32 * 10} = 24.5 times the first's, far above 2."""
    t = times(20.0)
    judged = verdict.verdict(t, np.exp(0.32 * t))
    assert judged.status == DIVERGED
    assert judged.reason.startswith(f"||s|| is growing: its peak is {math.exp(6.4):.3g} ")
    assert judged.reason.endswith(f"against {math.exp(0.32 * (10 - H)):.3g} in the first")


def test_a_non_finite_s_diverges_where_it_stops_being_finite():
    t = times(1.0)
    s = np.where(t < 0.25, 1.0, np.inf)
    s[-1] = np.nan
    judged = verdict.verdict(t, s)
    assert judged.status == DIVERGED and judged.reason == "||s|| is not finite from t = 0.25 s"


def test_a_bounded_oscillation_is_not_converged():
    t = times(10.0)
    s = 1.0 + 0.5 * np.sin(2 * np.pi * t)
    judged = verdict.verdict(t, s)
    assert judged.status == NOT_CONVERGED
    assert "||s|| = 1 at the end" in judged.reason


def test_growth_at_the_floor_level_is_no_divergence():
    """A floor wobbling up from 1e-3 to 3e-2 triples but stays below LARGE:
    not converged (it ends outside the ball), not diverged."""
    t = times(10.0)
    s = 1e-3 * np.exp(math.log(30.0) * t / 10.0)
    assert s[-1] < verdict.LARGE and s[-1] > verdict.GROWTH * s[t < 5.0].max()
    assert verdict.verdict(t, s).status == NOT_CONVERGED


def test_entering_the_ball_too_late_is_not_converged():
    """Reaching at 95 % of the run: the last 5 % is under the 10 % dwell."""
    t = times(10.0)
    s = np.where(t < 9.5, 0.5, 1e-3)
    judged = verdict.verdict(t, s)
    assert judged.status == NOT_CONVERGED
    assert "entered the ball at t = 9.5 s, too late to tell" in judged.reason
    assert verdict.verdict(t, np.where(t < 8.9, 0.5, 1e-3)).status == CONVERGED


def test_the_plant_events_are_the_payload_and_the_fault_after_the_start():
    assert verdict.plant_events({}) == []                     # the defaults: no payload, no fault
    assert verdict.plant_events({"robot.payload_mass": 2.0, "robot.payload_time": 4.0}) == [4.0]
    assert verdict.plant_events({"robot.payload_inertia": 0.1, "robot.payload_time": 3.0,
                                 "robot.effectiveness[1]": 0.6, "robot.fault_time": 7.5}) \
        == [3.0, 7.5]
    assert verdict.plant_events({"robot.effectiveness[3]": 0.9, "robot.fault_time": 0.0}) == []
    assert verdict.plant_events({"robot.payload_time": 4.0}) == []     # a time, but no payload


def test_the_floor_window_starts_after_the_second_half_and_the_settling():
    assert verdict.floor_start(0.0, 10.0, []) == 5.0
    assert verdict.floor_start(0.0, 10.0, [2.0]) == 5.0                 # 2 + 2 s < 5 s
    assert verdict.floor_start(0.0, 10.0, [4.0, 6.5]) == 6.5 + verdict.SETTLE
    assert verdict.floor_start(0.0, 10.0, [12.0]) == 5.0               # after the run: ignored

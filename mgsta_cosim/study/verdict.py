"""A run's verdict from its trajectory of ||s||: converged, not converged or
diverged, with the reason in words; and the plant events (a payload, a
fault) after which the floor of ||s|| is measured.

- converged: ||s|| < REACHED from its last entry into that ball (the
  reaching time) to the end, and that stay is at least DWELL of the run;
- diverged: ||s|| is not finite, or still growing at the end: the peak of
  the second half is more than GROWTH times the peak of the first half and
  above LARGE (a growth test on the trajectory, not a fixed value);
- not converged: neither (bounded over the run, never settled in the ball).

A finite run can only say what its horizon shows: a slowly diverging loop
run briefly is "not converged", and so is one converging after the stop time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..equations.robot import PlantEffects

__all__ = ["REACHED", "DWELL", "GROWTH", "LARGE", "SETTLE", "CONVERGED", "NOT_CONVERGED",
           "DIVERGED", "STATUSES", "Verdict", "reaching_time", "verdict", "plant_events", "event_ends",
           "floor_start"]

REACHED = 1e-2
"""The ball ||s|| < REACHED (||s|| mixes m/s and rad/s) a converged run ends in."""
DWELL = 0.1
"""The least fraction of the run a converged run stays in the ball at the end."""
GROWTH = 2.0
"""Second-half peak / first-half peak of ||s|| above which a run is growing."""
LARGE = 1.0
"""The second-half peak of ||s|| a diverging run exceeds (no floor-level wobble diverges)."""
SETTLE = 2.0
"""s after a plant event before the floor of ||s|| is measured again."""
CONVERGED, NOT_CONVERGED, DIVERGED = "converged", "not converged", "diverged"
STATUSES = (CONVERGED, NOT_CONVERGED, DIVERGED)
"""The verdicts of a run that ran to its stop time."""


@dataclass(frozen=True)
class Verdict:
    """The verdict of a run.

    Parameters
    ----------
    status : one of STATUSES
    reason : why, in one line (times in s)
    """

    status: str
    reason: str


def reaching_time(t: np.ndarray, s_norm: np.ndarray, threshold: float = REACHED) -> float:
    """The last entry of ||s|| into the ball ||s|| < `threshold`.

    Parameters
    ----------
    t : the times, s
    s_norm : ||s|| at those times
    threshold : the ball's radius

    Returns
    -------
    the first time after which `s_norm` stays below `threshold` to the end,
    s (t[0] if it always does); nan if it is not below at the end
    """
    above = np.nonzero(~(s_norm < threshold))[0]
    if above.size == 0:
        return float(t[0])
    k = above[-1] + 1
    return float(t[k]) if k < t.size else float("nan")


def verdict(t: np.ndarray, s_norm: np.ndarray) -> Verdict:
    """The Verdict of a run (see the module docstring for the rules).

    Parameters
    ----------
    t : the times, s, increasing
    s_norm : ||s|| at those times
    """
    bad = np.nonzero(~np.isfinite(s_norm))[0]
    if bad.size:
        return Verdict(DIVERGED, f"||s|| is not finite from t = {t[bad[0]]:.6g} s")
    span = float(t[-1] - t[0])
    half = t >= t[0] + span / 2
    first, second = float(s_norm[~half].max(initial=0.0)), float(s_norm[half].max())
    if second > LARGE and second > GROWTH * first:
        return Verdict(DIVERGED, f"||s|| is growing: its peak is {second:.3g} in the second half "
                                 f"of the run against {first:.3g} in the first")
    reached = reaching_time(t, s_norm)
    if not math.isnan(reached) and t[-1] - reached >= DWELL * span:
        return Verdict(CONVERGED, f"||s|| < {REACHED:g} from t = {reached:.6g} s to the end "
                                  f"({t[-1]:.6g} s)")
    where = (f"it entered the ball at t = {reached:.6g} s, too late to tell" if not math.isnan(reached)
             else f"||s|| = {s_norm[-1]:.3g} at the end")
    return Verdict(NOT_CONVERGED, f"||s|| did not settle below {REACHED:g}: {where} "
                                  f"(peak {second:.3g} in the second half, {first:.3g} in the first)")


def event_ends(events) -> list[float]:
    """When each timed event of a run (cosim.events.Events; None: none) has
    done its change, s: its time plus its ramp, those > 0; for the floor,
    as a plant event.

    Parameters
    ----------
    events : the run's Events, or None
    """
    ends = [e.time + e.ramp for e in events.events] if events is not None else []
    return [t for t in ends if t > 0]


def plant_events(values: dict) -> list[float]:
    """The times of the plant's events in a run: the payload switching on
    (if it adds a mass or an inertia) and the fault (if a wheel's
    effectiveness is below 1), after the start.

    Parameters
    ----------
    values : the run's start values, "instance.variable" -> value (the
        scenario's and the run's); missing ones are PlantEffects' defaults

    Returns
    -------
    the event times, s, those > 0 only (an effect on from t = 0 is no event)
    """
    base = PlantEffects()
    get = values.get
    events = []
    if get("robot.payload_mass", base.payload_mass) > 0 \
            or get("robot.payload_inertia", base.payload_inertia) > 0:
        events.append(float(get("robot.payload_time", base.payload_time)))
    if any(get(f"robot.effectiveness[{i + 1}]", e) < 1 for i, e in enumerate(base.effectiveness)):
        events.append(float(get("robot.fault_time", base.fault_time)))
    return [e for e in events if e > 0]


def floor_start(t0: float, t_end: float, events: list[float]) -> float:
    """Where the floor of ||s|| is measured from: the second half of the
    run, and at least SETTLE after the last event.

    Parameters
    ----------
    t0, t_end : the run's start and end, s
    events : plant_events' times, s

    Returns
    -------
    the window's start, s (> t_end when the run ends too soon after an event)
    """
    late = [e for e in events if e <= t_end]
    return max([t0 + (t_end - t0) / 2] + [e + SETTLE for e in late])

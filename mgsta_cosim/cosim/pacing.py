"""Real-time pacing: a run held to the wall clock, and how well it kept up.

With a factor f the row of t_k is released at wall time w0 + (t_k - t0)/f,
w0 the end of initialization (f = 1: real time, 2: twice as fast). After
each step the loop sleeps until that deadline; per point it notes the
slack (the deadline minus the time the step's work ended: negative for a
late step) and the lateness (the time it was released minus the deadline:
the wake-up jitter of an on-time step, how late a late one was). `report`
sums them up as a hardware-in-the-loop user checks before connecting
hardware.
"""
from __future__ import annotations

import math
import time

import numpy as np

__all__ = ["Pacer", "check_factor"]


def check_factor(factor) -> float:
    """`factor` as a float if it is a positive finite number.

    Raises
    ------
    ValueError
        otherwise, saying what it must be
    """
    try:
        value = float(factor)
    except (TypeError, ValueError):
        value = math.nan
    if isinstance(factor, bool) or not (value > 0 and math.isfinite(value)):
        raise ValueError(f"real-time factor must be a positive number, got {factor!r}")
    return value


class Pacer:
    """The deadlines of a paced run and the slack and lateness of each point.

    Parameters
    ----------
    factor : simulated seconds per wall-clock second (1: real time)
    start : t0, s
    clock : the wall clock, s (the compiled loop's own, so both sides agree;
        default time.monotonic)
    """

    def __init__(self, factor: float, start: float, clock=time.monotonic):
        self.factor, self.start, self.clock = check_factor(factor), start, clock
        self.origin = clock()
        self.slack: list = []      # floats (the Python loop) and arrays (the compiled one)
        self.lateness: list = []
        self._window: tuple = (np.empty(0), np.empty(0))

    def begin(self) -> None:
        """The run's t0 is now (called at the end of initialization)."""
        self.origin = self.clock()

    def wait(self, t: float) -> None:
        """Sleep until the deadline of the point t (s) and note its slack and lateness."""
        point = self.origin + (t - self.start) / self.factor
        slack = point - self.clock()
        while self.clock() < point:
            time.sleep(max(0.0, point - self.clock()))
        self.slack.append(slack)
        self.lateness.append(self.clock() - point)

    def window(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Buffers the compiled loop fills for its next n points: (slack, lateness)."""
        self._window = (np.zeros(n), np.zeros(n))
        return self._window

    def done(self, n: int) -> None:
        """The compiled loop paced the first n points of its window: keep them."""
        slack, lateness = self._window
        self.slack.append(slack[:n].copy())
        self.lateness.append(lateness[:n].copy())

    def report(self) -> dict:
        """How the run kept up: factor, points paced, late points (slack < 0),
        the lateness (s) at its 50th, 90th, 99th percentile and its maximum,
        the smallest slack (s), the wall time from t0 to the last point (s)."""
        slack = np.hstack(self.slack) if self.slack else np.empty(0)
        late = np.hstack(self.lateness) if self.lateness else np.empty(0)
        pick = (lambda q: float(np.percentile(late, q))) if late.size else (lambda q: math.nan)
        return {"factor": self.factor, "points": int(late.size),
                "late_points": int(np.count_nonzero(slack < 0)),
                "lateness_p50_s": pick(50), "lateness_p90_s": pick(90),
                "lateness_p99_s": pick(99),
                "lateness_max_s": float(late.max()) if late.size else math.nan,
                "min_slack_s": float(slack.min()) if slack.size else math.nan,
                "wall_time_s": self.clock() - self.origin}

"""Figures of merit of a tracking run (the run summary)."""
from __future__ import annotations

import numpy as np

from .closed_loop import vectors

__all__ = ["REACHED", "DIVERGED", "sliding_norm", "reaching_time", "summary", "format_summary",
           "divergence"]

REACHED = 1e-2
"""Threshold on ||s|| for the reaching time (first t after which ||s|| < 1e-2 for good)."""
DIVERGED = 10.0
"""A run diverged if its last ||s|| exceeds DIVERGED times its first (or REACHED)."""
REACHING = "reaching time (s)"


def sliding_norm(data: np.ndarray) -> np.ndarray:
    """||s|| (Euclidean, over s1, s2 in m/s and s3 in rad/s) of every row of
    run table `data`."""
    return np.linalg.norm(vectors(data, "controller.s", 3), axis=1)


def reaching_time(t: np.ndarray, s_norm: np.ndarray, threshold: float = REACHED) -> float:
    """First time of `t` (s) after which `s_norm` (||s|| at those times)
    stays below `threshold`; nan if never."""
    above = np.nonzero(s_norm >= threshold)[0]
    if above.size == 0:
        return float(t[0])
    k = above[-1] + 1
    return float(t[k]) if k < t.size else float("nan")


def summary(data: np.ndarray, wall_time: float) -> dict[str, float]:
    """The summary of run table `data`: reaching time (s), steady sup||s||
    and max |q - q_d| over the last half, max |nu| (V), chattering index
    (total variation of nu per second over the last half, V/s), the run's
    `wall_time` (s) and the real-time factor. Returns name -> value."""
    t = data["time"]
    s = sliding_norm(data)
    nu = vectors(data, "controller.nu", 4)
    err = vectors(data, "robot.q", 3) - vectors(data, "reference.qd", 3)
    half = t >= t[0] + (t[-1] - t[0]) / 2
    duration = float(t[half][-1] - t[half][0]) if half.sum() > 1 else float("nan")
    simulated = float(t[-1] - t[0])
    return {
        REACHING: reaching_time(t, s),
        "steady sup ||s||": float(s[half].max()),
        "max |q - q_d| last half": float(np.abs(err[half]).max()),
        "max |nu| (V)": float(np.abs(nu).max()),
        "chattering index (V/s)": float(np.abs(np.diff(nu[half], axis=0)).sum() / duration),
        "simulated time (s)": simulated,
        "wall time (s)": wall_time,
        "real-time factor": simulated / wall_time if wall_time > 0 else float("nan"),
    }


def format_summary(values: dict[str, float], title: str) -> str:
    """`values` (summary's) as a text table under `title`; a reaching time
    that was never reached (nan) shows as 'not reached'."""
    width = max(map(len, values))
    lines = [title, "-" * (width + 16)]
    lines += [f"{k:<{width}}  {'not reached':>13}" if k == REACHING and np.isnan(v)
              else f"{k:<{width}}  {v:>13.6g}" for k, v in values.items()]
    return "\n".join(lines)


def divergence(data: np.ndarray) -> str | None:
    """Whether run table `data` diverged: its last ||s|| is not finite or
    exceeds DIVERGED times the larger of its first ||s|| and REACHED.
    Returns a line saying so (||s|| first and last, with their times), or
    None if the run did not diverge."""
    t = data["time"]
    s = sliding_norm(data)
    if np.isfinite(s[-1]) and s[-1] <= DIVERGED * max(s[0], REACHED):
        return None
    return (f"the run diverged: ||s|| went from {s[0]:.3g} at t = {t[0]:.6g} s "
            f"to {s[-1]:.3g} at t = {t[-1]:.6g} s")

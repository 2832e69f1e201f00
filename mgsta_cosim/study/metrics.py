"""Figures of merit of a tracking run (the run summary)."""
from __future__ import annotations

import numpy as np

from .closed_loop import vectors

__all__ = ["REACHED", "reaching_time", "summary", "format_summary"]

REACHED = 1e-2
"""Threshold on ||s|| for the reaching time (first t after which ||s|| < 1e-2 for good)."""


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
    s = np.linalg.norm(vectors(data, "controller.s", 3), axis=1)
    nu = vectors(data, "controller.nu", 4)
    err = vectors(data, "robot.q", 3) - vectors(data, "reference.qd", 3)
    half = t >= t[0] + (t[-1] - t[0]) / 2
    duration = float(t[half][-1] - t[half][0]) if half.sum() > 1 else float("nan")
    simulated = float(t[-1] - t[0])
    return {
        "reaching time (s)": reaching_time(t, s),
        "steady sup ||s||": float(s[half].max()),
        "max |q - q_d| last half": float(np.abs(err[half]).max()),
        "max |nu| (V)": float(np.abs(nu).max()),
        "chattering index (V/s)": float(np.abs(np.diff(nu[half], axis=0)).sum() / duration),
        "simulated time (s)": simulated,
        "wall time (s)": wall_time,
        "real-time factor": simulated / wall_time if wall_time > 0 else float("nan"),
    }


def format_summary(values: dict[str, float], title: str) -> str:
    """`values` (summary's) as a text table under `title`."""
    width = max(map(len, values))
    lines = [title, "-" * (width + 16)]
    lines += [f"{k:<{width}}  {v:>13.6g}" for k, v in values.items()]
    return "\n".join(lines)

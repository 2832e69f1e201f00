"""Figures of merit of a tracking run (the run summary) and its verdict
(the rules are in study.verdict)."""
from __future__ import annotations

import numpy as np

from .closed_loop import vectors
from .verdict import REACHED, Verdict, floor_start, reaching_time, verdict

__all__ = ["REACHED", "REACHING", "FLOOR", "sliding_norm", "reaching_time", "summary",
           "format_summary", "run_verdict"]

REACHING = "reaching time (s)"
FLOOR = "floor sup ||s||"


def sliding_norm(data: np.ndarray) -> np.ndarray:
    """||s|| (Euclidean, over s1, s2 in m/s and s3 in rad/s) of every row of
    run table `data`."""
    return np.linalg.norm(vectors(data, "controller.s", 3), axis=1)


def summary(data: np.ndarray, wall_time: float, events: list[float] = (),
            s: np.ndarray | None = None) -> dict[str, float]:
    """The summary of a run.

    Parameters
    ----------
    data : the run's table (time, controller.s, controller.nu, robot.q, reference.qd, ...)
    wall_time : the run's wall-clock time, s
    events : the plant's event times, s (verdict.plant_events), for the floor
    s : sliding_norm(data) if already computed (None: computed here)

    Returns
    -------
    name -> value: the reaching time (s, the last entry into ||s|| < REACHED;
    nan if not in the ball at the end); steady sup||s|| over the last half;
    the floor, sup||s|| from verdict.floor_start (the last half, and SETTLE
    s after the last event; nan if that leaves less than a tenth of the
    run); max |q - q_d| over the last half; max |nu| (V); the chattering
    index (total variation of nu per second over the last half, V/s); the
    simulated and wall times (s) and the real-time factor
    """
    t = data["time"]
    s = sliding_norm(data) if s is None else s
    nu = vectors(data, "controller.nu", 4)
    err = vectors(data, "robot.q", 3) - vectors(data, "reference.qd", 3)
    half = t >= t[0] + (t[-1] - t[0]) / 2
    duration = float(t[half][-1] - t[half][0]) if half.sum() > 1 else float("nan")
    simulated = float(t[-1] - t[0])
    start = floor_start(float(t[0]), float(t[-1]), list(events))
    window = t >= start
    enough = t[-1] - start >= 0.1 * simulated and window.any()
    return {
        REACHING: reaching_time(t, s),
        "steady sup ||s||": float(s[half].max()),
        FLOOR: float(s[window].max()) if enough else float("nan"),
        "max |q - q_d| last half": float(np.abs(err[half]).max()),
        "max |nu| (V)": float(np.abs(nu).max()),
        "chattering index (V/s)": float(np.abs(np.diff(nu[half], axis=0)).sum() / duration),
        "simulated time (s)": simulated,
        "wall time (s)": wall_time,
        "real-time factor": simulated / wall_time if wall_time > 0 else float("nan"),
    }


def run_verdict(data: np.ndarray, s: np.ndarray | None = None) -> Verdict:
    """The Verdict (study.verdict) of the run table `data`, from its ||s||.

    Parameters
    ----------
    data : the run table
    s : sliding_norm(data) if already computed (None: computed here)
    """
    return verdict(data["time"], sliding_norm(data) if s is None else s)


def format_summary(values: dict[str, float], title: str, judged: Verdict | None = None) -> str:
    """The summary as a text table.

    Parameters
    ----------
    values : summary's
    title : the table's first line
    judged : the run's Verdict, shown as the second line (None: no line)

    A reaching time never reached (nan) shows as 'not reached', a floor not
    measurable as 'too late'.
    """
    width = max(map(len, values))
    lines = [title]
    if judged is not None:
        lines.append(f"verdict: {judged.status} ({judged.reason})")
    lines.append("-" * (width + 16))
    empty = {REACHING: "not reached", FLOOR: "too late"}
    lines += [f"{k:<{width}}  {empty[k]:>13}" if k in empty and np.isnan(v)
              else f"{k:<{width}}  {v:>13.6g}" for k, v in values.items()]
    return "\n".join(lines)

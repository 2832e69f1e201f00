"""The region of attraction that a campaign over initial states shows: each
run's verdict at its sampled initial state (the plant's q0, m, m, rad;
dq0, m/s, m/s, rad/s; the controller's v0), as the points of the region
figure (region.png) and as lines of summary.txt saying how far from the
origin each verdict was found (the share converged by distance)."""
from __future__ import annotations

import numpy as np

__all__ = ["INITIAL_STATES", "REGION", "initial_states", "region_axes", "region_points",
           "distance", "region_lines"]

INITIAL_STATES = ("robot.q0[", "robot.dq0[", "controller.v0[")
"""The prefixes of the initial states a campaign may sample."""
REGION = "region.png"
"""The region figure, drawn when the campaign samples two initial states or more."""
PREFERRED = ("robot.q0[1]", "robot.q0[3]")
"""The panel drawn first when both are sampled: the (x0, theta0) plane."""
POSITION = ("robot.q0[1]", "robot.q0[2]")
"""The position offsets (m) whose norm is a run's distance from the origin."""
BINS = 5
"""The distance bins of summary.txt's region lines."""


def initial_states(parameters: list[str]) -> list[str]:
    """The sampled initial states.

    Parameters
    ----------
    parameters : the sampled parameters' names

    Returns
    -------
    those naming an entry of robot.q0, robot.dq0 or controller.v0, in their order
    """
    return [name for name in parameters if name.startswith(INITIAL_STATES)]


def region_axes(parameters: list[str]) -> list[tuple[str, str]]:
    """The (x, y) axes of the region figure's panels.

    Parameters
    ----------
    parameters : the sampled parameters' names

    Returns
    -------
    every pair of the first three sampled initial states, (x0, theta0)
    first when both are sampled; [] if fewer than two are
    """
    states = initial_states(parameters)[:3]
    pairs = [(a, b) for i, a in enumerate(states) for b in states[i + 1:]]
    return sorted(pairs, key=lambda pair: pair != PREFERRED)


def region_points(rows: list[dict], x: str, y: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The points of one panel, by status.

    Parameters
    ----------
    rows : the campaign's table (runs.csv's rows)
    x, y : the sampled initial states on the panel's axes

    Returns
    -------
    status -> (the x values, the y values) of the rows with that status,
    for the statuses present, in the order of their first row
    """
    points: dict[str, tuple[list, list]] = {}
    for row in rows:
        xs, ys = points.setdefault(row["status"], ([], []))
        xs.append(row[x])
        ys.append(row[y])
    return {status: (np.array(xs, float), np.array(ys, float)) for status, (xs, ys) in points.items()}


def distance(rows: list[dict], parameters: list[str]) -> tuple[str, np.ndarray]:
    """How far from the origin each run starts: the norm of its sampled
    position offsets (robot.q0[1], robot.q0[2], m), or if neither is
    sampled the |value| of the first sampled initial state.

    Parameters
    ----------
    rows : the campaign's table
    parameters : the sampled parameters' names (at least one initial state)

    Returns
    -------
    (the distance's name, its value for each row)
    """
    position = [name for name in POSITION if name in parameters]
    names = position or initial_states(parameters)[:1]
    values = np.array([[r[name] for name in names] for r in rows], float).reshape(len(rows), -1)
    label = f"||({', '.join(names)})||" if len(names) > 1 else f"|{names[0]}|"
    return label, np.sqrt((values ** 2).sum(axis=1))


def region_lines(rows: list[dict], parameters: list[str], bins: int = BINS) -> list[str]:
    """summary.txt's lines on the region: the verdicts by distance from the
    origin (`distance`), in `bins` equal bins up to the farthest run, and
    the nearest diverged and the farthest converged run.

    Parameters
    ----------
    rows : the campaign's table
    parameters : the sampled parameters' names
    bins : the number of bins, default BINS

    Returns
    -------
    the lines, [] if no initial state is sampled or there are no rows
    """
    if not initial_states(parameters) or not rows:
        return []
    label, far = distance(rows, parameters)
    status = np.array([r["status"] for r in rows])
    edges = np.linspace(0.0, far.max(), bins + 1)
    where = np.clip(np.searchsorted(edges, far, side="right") - 1, 0, bins - 1)
    lines = [f"by {label}:"]
    for k in range(bins):
        inside = where == k
        if inside.any():
            counts = ", ".join(f"{s} {int((status[inside] == s).sum())}"
                               for s in ("converged", "not converged", "diverged", "failed")
                               if (status[inside] == s).any())
            share = 100 * (status[inside] == "converged").mean()
            lines.append(f"  {edges[k]:.3g} to {edges[k + 1]:.3g}: {inside.sum()} runs, "
                         f"{share:.0f} % converged ({counts})")
    for word, pick, which in (("the nearest diverged run", np.argmin, "diverged"),
                              ("the farthest converged run", np.argmax, "converged")):
        chosen = status == which
        lines.append(f"{word}: " + (f"{label} = {far[chosen][pick(far[chosen])]:.3g} "
                                    f"(id {rows[int(np.flatnonzero(chosen)[pick(far[chosen])])]['id']})"
                                    if chosen.any() else "none"))
    return lines

"""A candidate's campaign rows as the statistics a tune judges: the
converged fraction and p50/p95/max/mean of every metric column
(campaign.METRICS), its objective and its constraints' penalty.

A run that did not converge has no reaching time (nan), a diverged one may
have an infinite floor: every statistic counts a missing value (nan) as
+inf, so that a percentile is never made better by the runs that failed.
"""
from __future__ import annotations

import math

import numpy as np

from ..campaign.spec import METRICS
from ..study.settings import brief
from ..study.verdict import CONVERGED

__all__ = ["CONVERGED_FRACTION", "STATS", "INFEASIBLE", "MAX_VIOLATION", "statistics", "statistic_problem",
           "violation", "objective_value", "statistic_names"]

CONVERGED_FRACTION = "converged"
"""The statistic: the fraction of the runs whose verdict is converged."""
STATS = {"p50": 50, "p95": 95, "max": 100, "mean": None}
"""Statistic suffix -> its percentile (None: the mean)."""
INFEASIBLE = 1e6
"""The weight of the constraints' violation in the objective (and the
objective of a candidate whose objective statistic is infinite)."""
MAX_VIOLATION = 3.0
"""The most one broken bound adds to the violation (a thousandfold)."""


def statistic_names() -> list[str]:
    """Every statistic a spec may name: `converged`, then METRIC.STAT."""
    return [CONVERGED_FRACTION] + [f"{m}.{s}" for m in METRICS for s in STATS]


def statistic_problem(name) -> str | None:
    """The problem of a statistic's name, or None.

    Parameters
    ----------
    name : the name, e.g. "reaching_time.p95" or "converged"
    """
    if name in statistic_names():
        return None
    return (f"unknown statistic {brief(name)} (converged, or METRIC.STAT with METRIC one of "
            f"{', '.join(METRICS)} and STAT one of {', '.join(STATS)})")


def statistics(rows: list[dict]) -> dict[str, float]:
    """Every statistic (statistic_names) of a campaign's rows.

    Parameters
    ----------
    rows : the campaign's rows (campaign.campaign's table)

    Returns
    -------
    statistic -> value; nan for all of an empty campaign
    """
    found = {CONVERGED_FRACTION: (sum(r["status"] == CONVERGED for r in rows) / len(rows))
             if rows else math.nan}
    for metric in METRICS:
        values = np.array([r[metric] for r in rows], float)
        values[np.isnan(values)] = np.inf
        for suffix, q in STATS.items():
            if not len(values):
                found[f"{metric}.{suffix}"] = math.nan
            elif q is None:
                found[f"{metric}.{suffix}"] = float(values.mean())
            else:
                found[f"{metric}.{suffix}"] = float(np.percentile(values, q, method="higher"))
    return found


def violation(stats: dict[str, float], constraints: dict) -> float:
    """The violation of `constraints` by `stats`: 0 when every bound holds;
    each broken bound adds log10(1 + |value - bound| / max(|bound|, 1e-12)),
    at most MAX_VIOLATION (which an infinite or missing value adds), so that
    a bound broken a thousandfold weighs as much as any other.

    Parameters
    ----------
    stats : statistic -> value
    constraints : statistic -> {"max": bound, "min": bound}
    """
    total = 0.0
    for name, bounds in constraints.items():
        value = stats[name]
        for side, bound in bounds.items():
            broken = value > bound if side == "max" else value < bound
            if math.isnan(value) or (broken and math.isinf(value)):
                total += MAX_VIOLATION
            elif broken:
                total += min(math.log10(1 + abs(value - bound) / max(abs(bound), 1e-12)),
                             MAX_VIOLATION)
    return total


def objective_value(stats: dict[str, float], objective: str, constraints: dict) -> float:
    """The number the search makes small: the objective statistic (an
    infinite or missing one counts as INFEASIBLE), plus INFEASIBLE times
    the violation of the constraints: the violation outweighs the
    objective, so the search first meets the constraints (or comes as
    close as it can), then shortens the objective.

    Parameters
    ----------
    stats : statistic -> value
    objective : the statistic minimised
    constraints : statistic -> bounds
    """
    value = stats[objective]
    return (value if math.isfinite(value) else INFEASIBLE) + INFEASIBLE * violation(stats, constraints)

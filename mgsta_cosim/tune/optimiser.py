"""The search: SciPy's differential evolution over the design variables,
each candidate evaluated by a function given to it (a campaign, in a tune).

Deterministic: the same seed proposes the same candidates in the same
order. A cache keyed by the candidate's values holds what was evaluated
(a resumed tune fills it from trials.csv), so that a resumed search
replays the same candidates and evaluates only the new ones. `trials`
caps the number of distinct candidates evaluated: the search stops
cleanly at the first new candidate beyond it. A continuous variable is
searched on [low, high] (log10 of it if `log`), a choice by its index
(DE's `integrality`).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np
from scipy.optimize import differential_evolution

from .spec import Variable

__all__ = ["Trial", "search", "candidate", "key", "best"]

MAX_GENERATIONS = 1000
"""DE's generations at most (`trials` stops it first in practice)."""


class _Enough(Exception):
    """Raised inside DE's objective when `trials` candidates are evaluated."""


class Trial(dict):
    """One evaluated candidate: "values" (variable -> value), "stats"
    (statistic -> value) and "objective" (the number minimised)."""


def candidate(variables: list[Variable], x) -> dict:
    """The values (variable -> value) of DE's point `x`.

    Parameters
    ----------
    variables : the design variables
    x : DE's coordinates, one per variable
    """
    values = {}
    for v, xi in zip(variables, x):
        if v.choices:
            values[v.name] = v.choices[min(max(int(round(float(xi))), 0), len(v.choices) - 1)]
        else:
            value = 10.0 ** float(xi) if v.log else float(xi)
            values[v.name] = min(max(value, v.low), v.high)
    return values


def key(values: dict) -> tuple:
    """The cache key of a candidate's values: (name, value) pairs, in order.

    Parameters
    ----------
    values : variable -> value
    """
    return tuple((name, float(value)) for name, value in values.items())


def search(variables: list[Variable], evaluate: Callable[[dict], Trial], trials: int,
           seed: int, popsize: int = 4, cache: dict | None = None,
           done: Callable[[Trial], None] | None = None) -> list[Trial]:
    """Search the design variables for the smallest objective.

    Parameters
    ----------
    variables : the design variables
    evaluate : evaluate(values) -> Trial with "values", "stats", "objective",
        called once per new candidate
    trials : the most distinct candidates (cached ones included)
    seed : DE's seed
    popsize : DE's population per variable
    cache : key(values) -> Trial already evaluated (e.g. read from trials.csv);
        filled as candidates are evaluated
    done : called with each newly evaluated Trial (to write it down)

    Returns
    -------
    the distinct candidates in the order the search first proposed them
    """
    cache = {} if cache is None else cache
    seen: dict[tuple, Trial] = {}

    def cost(x) -> float:
        """DE's objective at `x`: the candidate's, evaluated or cached.

        Parameters
        ----------
        x : DE's coordinates
        """
        values = candidate(variables, x)
        k = key(values)
        if k not in seen:
            if len(seen) >= trials:
                raise _Enough
            if k not in cache:
                cache[k] = evaluate(values)
                if done:
                    done(cache[k])
            seen[k] = cache[k]
        value = seen[k]["objective"]
        return value if math.isfinite(value) else float(np.finfo(float).max)

    bounds = [(0, len(v.choices) - 1) if v.choices
              else ((math.log10(v.low), math.log10(v.high)) if v.log else (v.low, v.high))
              for v in variables]
    integrality = [bool(v.choices) for v in variables]
    try:
        differential_evolution(cost, bounds, seed=seed, popsize=popsize, maxiter=MAX_GENERATIONS,
                               polish=False, init="latinhypercube", updating="immediate",
                               integrality=integrality, tol=0.0, atol=0.0)
    except _Enough:
        pass
    return list(seen.values())


def best(found: list[Trial]) -> Trial | None:
    """The trial of the smallest objective (the first of equals), None if none.

    Parameters
    ----------
    found : the trials
    """
    return min(found, key=lambda t: t["objective"], default=None)


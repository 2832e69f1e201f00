"""Distributions of the sampled parameters and the sampling methods.

Every method gives each run a point u of the unit hypercube (one
coordinate per parameter, in (0, 1)); a distribution maps its coordinate
to the parameter's value (`Distribution.value`). Methods:

- "lhs": a Latin hypercube of all the runs (scipy.stats.qmc.LatinHypercube,
  seeded with the campaign seed): each parameter's range is cut into
  `runs` equal-probability strata and every stratum holds one run; a
  run's point depends on the seed and on the number of runs;
- "random": plain Monte Carlo, run i drawn from its own generator seeded
  with `run_seed(seed, i)`: a run's point depends on the seed and i only;
- "grid": the full grid of each parameter's `levels` stratum centres
  (u = (j + 1/2) / levels; a choices parameter: every choice), run i the
  i-th grid point in row-major order (the last parameter varies fastest).

A run's values never depend on the workers: they are computed before any
run starts, from the seed and the run id alone.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import norm, qmc

__all__ = ["METHODS", "Distribution", "run_seed", "unit_points", "grid_size"]

METHODS = ("lhs", "random", "grid")
"""The sampling methods (see the module docstring)."""


@dataclass(frozen=True)
class Distribution:
    """The distribution of one parameter `name` ("instance.variable" or
    "instance.variable[i]"): `kind` "uniform" (on [low, high]), "normal"
    (mean `mean`, standard deviation `sd`, clipped to [low, high], each
    end optional: -inf/inf) or "choices" (the list `choices`, equally
    likely); `levels`, its number of grid levels (choices: their count)."""

    name: str
    kind: str
    low: float = -math.inf
    high: float = math.inf
    mean: float = 0.0
    sd: float = 1.0
    choices: tuple = ()
    levels: int = 3

    def value(self, u: float):
        """The parameter's value at the unit coordinate `u` (0 <= u < 1):
        the inverse of the distribution function at u (a choice: the one
        of index floor(u * count)), clipped to [low, high] for "normal"."""
        if self.kind == "uniform":
            return self.low + u * (self.high - self.low)
        if self.kind == "normal":
            return float(min(max(norm.ppf(u, self.mean, self.sd), self.low), self.high))
        return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]

    def grid_levels(self) -> int:
        """The number of grid points of this parameter: the count of its
        choices, else `levels`."""
        return len(self.choices) if self.kind == "choices" else self.levels


def run_seed(seed: int, run_id: int) -> int:
    """The seed (a 32-bit whole number) of one run: numpy's
    SeedSequence(seed, spawn_key=(run_id,)).

    Parameters
    ----------
    seed : the campaign's seed
    run_id : the run
    """
    return int(np.random.SeedSequence(seed, spawn_key=(run_id,)).generate_state(1)[0])


def grid_size(distributions: list[Distribution]) -> int:
    """The number of points of the full grid of `distributions`."""
    return math.prod(d.grid_levels() for d in distributions)


def unit_points(method: str, distributions: list[Distribution], runs: int,
                seed: int) -> np.ndarray:
    """The unit-hypercube points of runs 0..runs-1.

    Parameters
    ----------
    method : the sampling method (METHODS)
    distributions : the Distributions sampled
    runs : the number of runs; for "grid", runs beyond grid_size(distributions)
        are not there (the array has at most that many rows)
    seed : the campaign's seed

    Returns
    -------
    the points, (runs, len(distributions))
    """
    d = len(distributions)
    if d == 0:
        return np.zeros((runs, 0))
    if method == "lhs":
        return qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed)).random(runs)
    if method == "random":
        return np.array([np.random.default_rng(run_seed(seed, i)).random(d) for i in range(runs)])
    counts = [dist.grid_levels() for dist in distributions]
    ids = np.arange(min(runs, grid_size(distributions)))
    index = np.stack(np.unravel_index(ids, counts), axis=1)
    return (index + 0.5) / np.array(counts)

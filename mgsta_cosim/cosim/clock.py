"""The communication points of a run, computed a window at a time.

t_k = t0 + k h ("exact", never a sum of h; FMPy #887) or t_k = t_k-1 + h
("summed", the grid of engines that add up the step, e.g. ecos). Nothing
holds the whole grid: a run of any number of steps asks for the times of
the next window of steps only.
"""
from __future__ import annotations

import itertools

import numpy as np

__all__ = ["Clock", "CLOCKS"]

CLOCKS = ("exact", "summed")
"""exact: t_k = t0 + k h; summed: t_k = t_k-1 + h (ecos)."""


class Clock:
    """The points t_0 ... t_N of a fixed-step run."""

    def __init__(self, start_time: float, step: float, n_steps: int, kind: str = "exact"):
        """The clock of N steps of h from t0.

        Parameters
        ----------
        start_time : t0, s
        step : h, s
        n_steps : N
        kind : one of CLOCKS, default "exact"
        """
        self.start, self.step, self.n_steps, self.kind = start_time, step, n_steps, kind
        self._marks = [(0, float(start_time))]  # summed: (k, t_k) of recent windows

    def times(self, first: int, stop: int) -> np.ndarray:
        """t_k for first <= k < stop (clipped to N), in s, as a float array.

        The summed clock adds up from the latest window start or end at or before
        `first`, so windows asked for in order cost their own length.

        Parameters
        ----------
        first, stop : step indices (a window)
        """
        stop = min(stop, self.n_steps + 1)
        if stop <= first:
            return np.empty(0)
        if self.kind == "exact":
            return self.start + np.arange(first, stop) * self.step
        k, t = max((m for m in self._marks if m[0] <= first), default=(0, float(self.start)))
        for _ in range(first - k):
            t = t + self.step
        window = list(itertools.accumulate([t] + [self.step] * (stop - first - 1)))
        self._marks = [(first, t), (stop - 1, window[-1])]
        return np.array(window)

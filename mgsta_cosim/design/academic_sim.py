"""Closed loop of the academic example: x' = (I + Delta_G(t)) u + f(t, x) with the
MGSTA (eq:GSTA) (G0 = I) and the worst-case switching g(t) = gbar sign(sin 5t),
integrated by explicit Euler (the paper's method) for a batch of initial states.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..equations.mgsta import phi1, phi2
from .examples import AcademicPlant

__all__ = ["SimResult", "initial_ring", "reaching", "simulate"]


@dataclass(frozen=True)
class SimResult:
    """Result of `simulate`.

    Parameters
    ----------
    t : the time grid, s, (steps+1,)
    xnorm : the ||x|| of each initial state, (steps+1, m)
    h : the Euler step, s
    """

    t: np.ndarray        # (steps+1,) s
    xnorm: np.ndarray    # (steps+1, m) ||x|| of each initial state
    h: float


def initial_ring(radius: float = 2.0, count: int = 8) -> np.ndarray:
    """`count` initial states on a circle of the given radius about 0.

    Parameters
    ----------
    radius : the circle's radius, default 2
    count : the number of states, default 8

    Returns
    -------
    x0 of shape (count, 2)
    """
    a = 2.0 * np.pi * np.arange(count) / count
    return radius * np.stack([np.cos(a), np.sin(a)], -1)


def simulate(plant: AcademicPlant, k1: float, k2: float, x0: np.ndarray,
             T: float = 8.0, h: float = 1e-4) -> SimResult:
    """Euler integration of (eq:sys)-(eq:GSTA) from x0, v(0) = 0.

    Parameters
    ----------
    plant : the AcademicPlant (alpha, beta, p, b and the worst-case g(t))
    k1, k2 : MGSTA gains
    x0 : the initial states, (m, 2)
    T : simulated time, s, default 8
    h : Euler step, s, default 1e-4

    Returns
    -------
    a SimResult
    """
    a, b_, p = plant.alpha, plant.beta, plant.p
    x = np.array(x0, float)
    v = np.zeros_like(x)
    steps = int(round(T / h))
    norms = np.empty((steps + 1, len(x)))
    norms[0] = np.linalg.norm(x, axis=-1)
    for j in range(steps):
        t = j * h
        g = plant.g_worst(t)
        u = -k1 * phi1(x, a, b_, p) + plant.b * v
        dx = u @ (np.eye(2) + plant.delta_g(g)).T + plant.f(t, x, g)
        v = v - h * k2 * phi2(x, a, b_, p)
        x = x + h * dx
        norms[j + 1] = np.linalg.norm(x, axis=-1)
    return SimResult(t=h * np.arange(steps + 1), xnorm=norms, h=h)


def reaching(r: SimResult, tail: float = 0.25, factor: float = 2.0):
    """Reaching time and floor of a run.

    floor = max ||x|| over the last `tail` of the run (all initial states);
    reaching time = first t after which every ||x|| stays <= factor * floor.

    Parameters
    ----------
    r : the SimResult
    tail : the fraction of the run the floor is taken over, default 0.25
    factor : multiple of the floor ||x|| has to stay under, default 2

    Returns
    -------
    the tuple (t_reach, floor), t_reach in s
    """
    n0 = int(len(r.t) * (1.0 - tail))
    floor = float(r.xnorm[n0:].max())
    above = np.nonzero(r.xnorm.max(axis=1) > factor * floor)[0]
    t_reach = float(r.t[above[-1] + 1]) if len(above) else 0.0
    return t_reach, floor

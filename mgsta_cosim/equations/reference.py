"""Desired trajectories q_d(t), q_d'(t) for the tracking study.

The paper's reference is the straight line q_d(t) = [0.5 t, 0.5 t, pi/4]
(section "The Motivation Example"); a circle is offered as a second shape.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["CIRCLE", "LINE", "SHAPES", "circle", "line"]

LINE = 1
CIRCLE = 2
SHAPES = {LINE: "line", CIRCLE: "circle"}
"""Codes of the Reference FMU's `shape` parameter."""


def line(t: float, start, velocity):
    """Straight line q_d = start + velocity t, q_d' = velocity.

    Parameters
    ----------
    t : time, s
    start : q_d(0), (m, m, rad)
    velocity : q_d', (m/s, m/s, rad/s)

    Returns
    -------
    (q_d, q_d'), arrays (3,)
    """
    start = np.asarray(start, float)
    velocity = np.asarray(velocity, float)
    return start + velocity * t, velocity.copy()


def circle(t: float, center, radius: float, omega: float, heading: float):
    """x, y on a circle starting at angle 0, with a constant heading.

    Parameters
    ----------
    t : time, s
    center : the circle's centre, (m, m)
    radius : m
    omega : angular rate, rad/s
    heading : the constant heading theta_d, rad

    Returns
    -------
    (q_d, q_d'), arrays (3,)
    """
    a = omega * t
    qd = np.array([center[0] + radius * math.cos(a), center[1] + radius * math.sin(a), heading])
    dqd = np.array([-radius * omega * math.sin(a), radius * omega * math.cos(a), 0.0])
    return qd, dqd

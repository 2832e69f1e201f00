"""The robot design's operating box and nominal models, light to import
(no NumPy) for the command line's defaults and choices."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["NOMINALS", "RobotBox"]

NOMINALS = ("paper", "table", "matched")
"""The nominal models of the robot design (examples.robot_controller)."""


@dataclass(frozen=True)
class RobotBox:
    """Operating box of the robot design (SI units).

    |theta| <= theta_max < pi/2 (rad), |theta'| <= omega_max (rad/s),
    |q~_x|, |q~_y| <= err_max (m) (only the planar error enters Delta_3),
    |x'|, |y'| <= speed_max (m/s), and q_d' = qd_dot constant (paper: q_d = [0.5t, 0.5t, pi/4]).
    grid: points per box axis (corners included).
    """

    theta_max: float = 1.0472    # pi/3: the reference heading pi/4 plus a 15 deg transient
    omega_max: float = 2.0
    err_max: float = 0.5
    speed_max: float = 2.0
    qd_dot: tuple = (0.5, 0.5, 0.0)
    grid: int = 5          # points per box axis (corners included)

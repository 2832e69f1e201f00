"""The robot design's operating box and nominal models, light to import
(no NumPy) for the command line's defaults and choices."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DISTURBED", "NOMINALS", "RobotBox", "STRUCTURES"]

NOMINALS = ("paper", "table", "matched")
"""The nominal models of the robot design (examples.robot_controller)."""
STRUCTURES = ("paper", "normalised")
"""The controller structures: 1 = the paper's u = -k1 phi1(s) + b G0^-1 v,
2 = the G0-normalised u = G0^-1 (-k1 phi1(s) + b v) (controller.structure)."""
DISTURBED = (0.5, 0.5, 0.05)
"""w_amp of the `disturbed` scenario: w = [0.5 sin t, 0.5 cos t, 0.05 sin 2t]."""


@dataclass(frozen=True)
class RobotBox:
    """Operating box of the robot design (SI units).

    |theta| <= theta_max < pi/2 (rad), |theta'| <= omega_max (rad/s),
    |q~_x|, |q~_y| <= err_max (m) (only the planar error enters Delta_3),
    |x'|, |y'| <= speed_max (m/s), and q_d' = qd_dot constant (paper: q_d = [0.5t, 0.5t, pi/4]).
    grid: points per box axis (corners included). w_amp, w_freq, w_phase: the
    external disturbance w_i(t) = w_amp_i sin(w_freq_i t + w_phase_i) (N, N, N m;
    rad/s; rad), none by default; `disturbed` is DISTURBED.
    """

    theta_max: float = 1.0472    # pi/3: the reference heading pi/4 plus a 15 deg transient
    omega_max: float = 2.0
    err_max: float = 0.5
    speed_max: float = 2.0
    qd_dot: tuple = (0.5, 0.5, 0.0)
    grid: int = 5          # points per box axis (corners included)
    w_amp: tuple = (0.0, 0.0, 0.0)      # disturbance amplitudes (N, N, N m)
    w_freq: tuple = (1.0, 1.0, 2.0)     # rad/s
    w_phase: tuple = (0.0, 1.5707963267948966, 0.0)   # rad

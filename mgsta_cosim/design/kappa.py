"""The true/nominal input-gain ratio kappa per channel, and which discrete
MGSTA laws it admits.

The s-dynamics (eq:S_dynamics) have the true input matrix
Mbar(theta) = (k_a r_e / r_a) M^-1 R(theta)^T; the controller inverts the
nominal G0(theta) = (k_an r_en / r_an) M_n^-1 R(theta)^T. Their ratio
Mbar G0^-1 = (k_a r_e r_an / (r_a k_an r_en)) M^-1 M_n does not depend on
theta; with M and M_n diagonal its eigenvalues are the per-channel ratios
kappa_i. Near s = 0 the implicit discretization needs kappa_i in (0, 2),
the implicit one with disturbance prediction ("implicit-d") in (0, 4/3);
explicit Euler has no such limit (docs/discretization.md).
"""
from __future__ import annotations

import numpy as np

from ..equations.mgsta import ControllerParameters, nominal_input_matrix_inv
from ..equations.robot import RobotParameters, constants
from .examples import effective_input_matrix

__all__ = ["KAPPA_RANGES", "channel_gain_ratios", "admitted"]

KAPPA_RANGES = {"explicit": (0.0, np.inf), "implicit": (0.0, 2.0), "implicit-d": (0.0, 4.0 / 3.0)}
"""Open interval of kappa each discretization admits (explicit: any kappa > 0)."""


def channel_gain_ratios(plant: RobotParameters, ctrl: ControllerParameters,
                        effectiveness=(1.0, 1.0, 1.0, 1.0)) -> np.ndarray:
    """kappa per channel (x, y, theta): the eigenvalues of Mbar G0^-1, sorted as
    the channels (sorted if Mbar G0^-1 is not diagonal, e.g. a weak wheel).

    Mbar = (k_a r_e / r_a) M^-1 R^T W, W = E diag(effectiveness) E^+: a payload
    is in `plant` (equations.robot.loaded_parameters), the wheels' effectiveness in W.
    The eigenvalues are real and do not depend on theta (M^-1, M_n commute with R).

    Parameters
    ----------
    plant : the true plant (Table I), with its payload if any
    ctrl : the controller's nominal model (M_n, k_an, r_an, r_en)
    effectiveness : factor per wheel on nu, (4,), default healthy

    Returns
    -------
    kappa, (3,), -
    """
    ratio = effective_input_matrix(0.0, constants(plant), effectiveness) @ nominal_input_matrix_inv(
        0.0, ctrl.Mn, ctrl.kan, ctrl.ran, ctrl.ren)
    return np.real(np.diag(ratio)) if np.allclose(ratio, np.diag(np.diag(ratio)), rtol=0,
                                                    atol=1e-12 * np.abs(ratio).max()) \
        else np.sort(np.real(np.linalg.eigvals(ratio)))


def admitted(kappa) -> list[str]:
    """The discretizations whose KAPPA_RANGES hold every entry of `kappa`."""
    kappa = np.asarray(kappa, float)
    return [name for name, (low, high) in KAPPA_RANGES.items()
            if np.all((kappa > low) & (kappa < high))]

"""A robot design as `mgsta-cosim design robot --nominal matched --json`
prints it (its keys; values shortened), for the tests of `run --gains`."""
import copy

_DESIGN = {
    "model": "robot",
    "parameters": {"alpha": 1.0, "beta": 1.0, "p": 0.4, "b": 3.0, "theta_max": 1.0472,
                   "omega_max": 2.0, "err_max": 0.5, "speed_max": 2.0,
                   "qd_dot": [0.5, 0.5, 0.0], "grid": 5},
    "samples": {"pairs": 784000, "contexts": 12250, "states": 64, "decades": [-12, 12],
                "directions": 64},
    "constants": {"g_m": 0.5, "g_M": 1.5},
    "feasib_margin": 0.2, "feasib_cond": True,
    "algorithm1": {"feasible": True, "message": "gains found", "failed_step": None,
                   "p2": 0.87, "p1_star": 153.4, "p1_sharp": 1.3e5, "p1": 1.47e5,
                   "k2": 12.5, "k1_low": 30.0, "k1_high": 50.0, "k1": 40.0,
                   "alpha0": 1.6e6, "alpha1": -6208.3, "alpha2": 5.46},
    "q_check": {"min_eig_exact": 3.0, "min_eig_paper": 1.5, "pairs": 784000},
    "kappa": [1.0, 1.0, 1.0], "discretizations_admitted": ["explicit", "implicit", "implicit-d"],
    "paper_gains_42_13_inside": False, "paper_gains_design": None,
    "paper_gains_best_q": {"min_eig_exact": -1.0, "p2": 0.1},
}


def robot_design(**algorithm1) -> dict:
    """A fresh copy of the design, its `algorithm1` fields replaced."""
    design = copy.deepcopy(_DESIGN)
    design["algorithm1"].update(algorithm1)
    return design

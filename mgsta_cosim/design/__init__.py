"""Gain design of the MGSTA (paper sections "Problem Statement", "Main Result"):
sampled constants of Assumption 1 / (eq:MainBounds2) / (eq:DefMus) /
(eq:DefThetas), the key condition (eq:FeasibCond), Algorithm 1 and an
independent check of Q (eq:DefQ). See docs/design.md."""
from ..cosim.lazy import exports

__all__, __getattr__ = exports(__name__, {
    "algorithm": ["Design", "bisect_feasible", "check_q", "design_gains", "feasibility_margin",
                  "gains_inside"],
    "bounds": ["Constants", "Sampling", "UncertaintyModel", "estimate_constants"],
    "box": ["BoxResult", "largest_box"],
    "certificate": ["Case", "Certificate", "certify", "verdict"],
    "examples": ["AcademicPlant", "academic_model", "robot_model"],
    "options": ["RobotBox"],
})

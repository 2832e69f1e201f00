"""Gain design of the MGSTA (paper sections "Problem Statement", "Main Result"):
sampled constants of Assumption 1 / (eq:MainBounds2) / (eq:DefMus) /
(eq:DefThetas), the key condition (eq:FeasibCond), Algorithm 1 and an
independent check of Q (eq:DefQ). See docs/design.md."""
from .algorithm import (Design, bisect_feasible, check_q, design_gains, feasibility_margin,
                        gains_inside)
from .bounds import Constants, Sampling, UncertaintyModel, estimate_constants
from .examples import AcademicPlant, RobotBox, academic_model, robot_model

__all__ = ["AcademicPlant", "Constants", "Design", "RobotBox", "Sampling", "UncertaintyModel",
           "academic_model", "bisect_feasible", "check_q", "design_gains", "estimate_constants",
           "feasibility_margin", "gains_inside", "robot_model"]

"""Pure equations of the MGSTA robot study (NumPy only, no FMI).

This package is the single source of truth: the FMUs carry a copy of it
(build_fmus.py bundles it as `mgsta_equations`), and the monolithic
reference simulation and the design tool import it from here.
"""
from . import implicit, mgsta, reference, robot, sensors, validation

__all__ = ["implicit", "mgsta", "reference", "robot", "sensors", "validation"]

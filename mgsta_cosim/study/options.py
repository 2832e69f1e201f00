"""The study's defaults and choices a command line offers, light to import
(no fmpy, no NumPy): `SCENARIO_NAMES`, `INSTANCES`, `IMPLEMENTATIONS`,
`PAPER_STEP`."""
from __future__ import annotations

__all__ = ["SCENARIO_NAMES", "INSTANCES", "IMPLEMENTATIONS", "PAPER_STEP"]

SCENARIO_NAMES = ("paper", "disturbed", "matched", "matched-disturbed")
"""The scenarios (the keys of closed_loop.SCENARIOS)."""
INSTANCES = ("robot", "controller", "reference")
"""The closed loop's instances: the plant, the MGSTA controller, the reference."""
IMPLEMENTATIONS = ("native", "python")
"""The implementations of each FMU: the native C twin, the pythonfmu FMU."""
PAPER_STEP = 1e-3
"""The paper's communication step h, s (its Section V simulations)."""

"""The study's defaults and choices a command line offers, light to import
(no fmpy, no NumPy): `SCENARIO_NAMES`, `INSTANCES`, `IMPLEMENTATIONS`,
`FMI_VERSIONS`, `FMI3`, `PAPER_STEP`."""
from __future__ import annotations

__all__ = ["SCENARIO_NAMES", "INSTANCES", "IMPLEMENTATIONS", "FMI_VERSIONS", "FMI3", "PAPER_STEP"]

SCENARIO_NAMES = ("paper", "disturbed", "matched", "matched-disturbed")
"""The scenarios (the keys of closed_loop.SCENARIOS)."""
INSTANCES = ("robot", "controller", "reference")
"""The closed loop's instances: the plant, the MGSTA controller, the reference."""
IMPLEMENTATIONS = ("native", "python")
"""The implementations of each FMU: the native C twin, the pythonfmu FMU."""
FMI_VERSIONS = (2, 3)
"""The FMI versions a run's FMUs may speak (`run --fmi`): 2 for every
implementation, 3 for the native twins' FMI 3.0 builds."""
FMI3 = "native-fmi3"
"""The implementation a run with `fmi = 3` uses for every instance: the
native twin built for FMI 3.0."""
PAPER_STEP = 1e-3
"""The paper's communication step h, s (its Section V simulations)."""

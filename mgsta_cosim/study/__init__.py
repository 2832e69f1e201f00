"""The paper's robot tracking study on the co-simulation engine.

`closed_loop`: the three-FMU closed loop, its scenarios and ClosedLoop.ssp;
`runner`: one call from the models folder to the recorded table;
`metrics`: the run summary; `plots`: the paper's figures; `monolithic`:
the independent NumPy simulation the tests compare with; `run_config`: a
run's settings from a TOML file and the command line, `gains`: the gains
of a design JSON; `provenance`: a run's record (`<name>.json`).
"""
from .closed_loop import (CONTROLLER_FMUS, FMU_FILES, IMPLEMENTATIONS, INSTANCES, SCENARIOS,
                          SSP_FILES, build_models, connections, implementations, system, vectors,
                          write_closed_loop)
from .runner import PAPER_STEP, StudyRun, run

__all__ = ["CONTROLLER_FMUS", "FMU_FILES", "IMPLEMENTATIONS", "INSTANCES", "SCENARIOS",
           "SSP_FILES", "build_models", "connections", "implementations", "system", "vectors",
           "write_closed_loop", "PAPER_STEP", "StudyRun", "run"]

"""The paper's robot tracking study on the co-simulation engine.

`closed_loop`: the three-FMU closed loop, its scenarios and ClosedLoop.ssp;
`runner`: one call from the models folder to the recorded table;
`metrics`: the run summary; `verdict`: converged, not converged or
diverged, from the trajectory; `plots`: the paper's figures; `plot_input`:
a run CSV read for them, streamed and decimated; `monolithic`:
the independent NumPy simulation the tests compare with; `settings`: the
run settings' schema (run files, campaign specs, options); `run_config`: a
run's settings from a TOML file and the command line, `gains`: the gains
of a design JSON; `provenance`: a run's record (`<name>.json`); `options`:
the defaults and choices of the command line, light to import.
"""
from ..cosim.lazy import exports

__all__, __getattr__ = exports(__name__, {
    "closed_loop": ["CONTROLLER_FMUS", "FMU_FILES", "INSTANCES", "SCENARIOS", "SSP_FILES",
                    "build_models", "connections", "default_fmus", "implementations", "system", "vectors",
                    "write_closed_loop"],
    "options": ["FMI3", "FMI_VERSIONS", "IMPLEMENTATIONS", "PAPER_STEP"],
    "runner": ["STUDY_OPTIONS", "StudyRun", "run"],
})

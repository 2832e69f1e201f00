"""A generic FMI 2.0 co-simulation engine (nothing here knows the robot).

Data model (`model`): Component, Connection, System. Files: SSP 1.0
(`ssp`), CSV (`csv_files`), MAT v5 and Parquet results (`results_files`),
input tables (`inputs`). The run: `master`
(`simulate`) building an `execution` (`Execution`, the run as an object;
its settings, one `options.RunOptions` record) with its algorithms
(`algorithms`), the coupling of values (`coupling`, `exchange`,
`schedule`), the clock (`clock`), the recorder (`recorder`), the checks
(`validate`), timed events (`events`), real-time pacing (`pacing`), the FMU instance (`instance`, and `FmuLibrary` keeping FMUs
loaded across runs), the compiled step loop (`step_loop`, `compiler`); on
top, `simulate_system`. What an FMU or SSP holds, without running it:
`describe`, `describe_text`. Light to import: `options` (the defaults and
choices a command line offers, RunOptions) and this package, whose names
are imported on first use (`lazy`).
"""
from .lazy import exports

__all__, __getattr__ = exports(__name__, {
    "algorithms": ["ALGORITHMS", "GaussSeidel", "Jacobi"],
    "csv_files": ["read_csv", "write_csv"],
    "errors": ["CoSimulationError", "Interrupted", "StoppedEarly"],
    "events": ["Event", "Events", "read_events"],
    "execution": ["Execution"],
    "inputs": ["InputTable"],
    "instance": ["FmuLibrary"],
    "master": ["simulate"],
    "model": ["Component", "Connection", "System"],
    "options": ["RunOptions"],
    "results_files": ["read_results"],
    "ssp": ["open_ssp", "read_ssp", "write_ssp"],
    "status": ["Status"],
    "system": ["simulate_system"],
})

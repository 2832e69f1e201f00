"""A generic FMI 2.0 co-simulation engine (nothing here knows the robot).

Data model (`model`): Component, Connection, System. Files: SSP 1.0
(`ssp`), CSV (`csv_files`), input tables (`inputs`). The run: `master`
(`simulate`) with its algorithms (`algorithms`), the coupling of values
(`coupling`, `exchange`, `schedule`), the recorder (`recorder`), the checks
(`validate`), the FMU instance (`instance`, and `FmuLibrary` keeping FMUs
loaded across runs), the compiled step loop (`step_loop`, `compiler`); on
top, `simulate_system`. What an FMU or SSP holds, without running it:
`describe`, `describe_text`.
"""
from .algorithms import ALGORITHMS, GaussSeidel, Jacobi
from .csv_files import read_csv, write_csv
from .errors import CoSimulationError, Interrupted, StoppedEarly
from .inputs import InputTable
from .instance import FmuLibrary
from .master import simulate
from .model import Component, Connection, System
from .ssp import open_ssp, read_ssp, write_ssp
from .status import Status
from .system import simulate_system

__all__ = ["ALGORITHMS", "GaussSeidel", "Jacobi", "read_csv", "write_csv", "CoSimulationError",
           "Interrupted", "StoppedEarly", "InputTable", "FmuLibrary", "simulate", "Component", "Connection",
           "System", "open_ssp", "read_ssp", "write_ssp", "Status", "simulate_system"]

"""Running the paper's scenarios: one call from models folder to table."""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..cosim import CoSimulationError, simulate_system
from .closed_loop import SCENARIOS, system
from .options import PAPER_STEP

__all__ = ["PAPER_STEP", "StudyRun", "run"]



@dataclass
class StudyRun:
    """A finished (or partial) run of `scenario`: `data`, the recorded
    table; `wall_time` (s); `error`, why it stopped early (None if it did
    not); `failure`, the exception that stopped it (None if none did)."""

    scenario: str
    data: np.ndarray
    wall_time: float
    error: str | None = None
    failure: CoSimulationError | None = None


def run(models: Path, scenario: str = "paper", stop_time: float = 10.0, step: float = PAPER_STEP,
        start_values: dict | None = None, controller: str | None = None, progress=None,
        output_file: Path | None = None, plant: str | None = None,
        fmus: str = "python", on_complete=None) -> StudyRun:
    """Co-simulate a scenario of the closed loop.

    Parameters: models, the folder of the built FMUs; scenario, a key of
    SCENARIOS; stop_time and step in s; start_values, "instance.variable"
    -> value on top of the scenario's; fmus, the implementation of all
    three FMUs, "python" or "native"; controller and plant (the robot),
    that of one, overriding fmus when given (see closed_loop.system);
    progress(k), called with the steps done; output_file, a CSV the rows
    stream to; on_complete(rows), called once that file holds every row
    and is closed, before it is read back (returning the file's new path
    if it moved it). Returns a StudyRun; on an FMU failure the partial table is
    kept and the reason is in `error`.
    """
    if scenario not in SCENARIOS:
        raise CoSimulationError(f"unknown scenario '{scenario}' (choose from {', '.join(SCENARIOS)})")
    closed_loop = system(models, controller, plant, fmus)
    start = time.perf_counter()
    try:
        data = simulate_system(closed_loop, stop_time, step, parameter_set=scenario,
                               start_values=start_values, output_file=output_file, progress=progress,
                               on_complete=on_complete)
    except CoSimulationError as exc:
        if exc.result is None:
            raise
        return StudyRun(scenario, exc.result, time.perf_counter() - start, str(exc), exc)
    return StudyRun(scenario, data, time.perf_counter() - start)

"""The engine's defaults and choices a command line offers, and the options
record of a run, light to import (no fmpy, no NumPy): `MAX_UNPACKED_SIZE`,
`ALGORITHM_NAMES`, `RESULT_FORMATS`, `RunOptions`."""
from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Callable, Sequence

__all__ = ["MAX_UNPACKED_SIZE", "ALGORITHM_NAMES", "RESULT_FORMATS", "RESULT_SUFFIXES",
           "RunOptions", "SYSTEM_FIELDS", "run_options"]

MAX_UNPACKED_SIZE = 2 * 1024**3
"""Default limit (bytes) on the declared uncompressed size of an archive
(FMU or SSP) the master unpacks."""
ALGORITHM_NAMES = ("gauss-seidel", "jacobi")
"""The names of the master algorithms (the keys of algorithms.ALGORITHMS)."""
RESULT_SUFFIXES = {"csv": ".csv", "mat": ".mat", "parquet": ".parquet"}
"""The file suffix of each format a run's table is written in (results_files)."""
RESULT_FORMATS = tuple(RESULT_SUFFIXES)
"""The formats a run's table is written in: CSV (streamed as the run goes),
MAT v5, Parquet."""


@dataclass(frozen=True)
class RunOptions:
    """The settings of one run.

    The record `study.run` hands to `simulate_system` and that to `simulate`
    (`execution.Execution`). parameter_set, start_values and max_unpacked_size
    belong to a System (SYSTEM_FIELDS): `simulate_system` applies them,
    `simulate` does not.

    Parameters
    ----------
    stop_time : t_N, s (None: the system's DefaultExperiment)
    step : the communication step h, s
    start_time : t_0, s (None: the system's; `simulate`: 0)
    algorithm : "gauss-seidel", "jacobi" or an algorithm object (`algorithms`)
    clock : "exact" (t_k = t0 + k h) or "summed" (t_k = t_k-1 + h, as ecos)
    loop : "auto" (the compiled step loop where it can run, else the Python
        one), "compiled" or "python", the same rows either way
    parameter_set : the system's named set of start values (None: the first)
    start_values : "instance.variable" -> value, set on top of the set
    inputs : an InputTable driving unconnected inputs (`simulate_system`:
        also the path of its CSV)
    record : the names recorded (None: every input and output)
    record_every : a row every record_every-th communication point (and at
        t_N), default 1: every point
    events : timed events (`events`): an Events, the path of an events
        TOML file, or None
    rates : instance -> n, the instance steps every n-th point (over n h),
        its outputs held in between (over the Component's own rate)
    real_time : pace the loop to the wall clock, simulated s per wall s (1:
        real time; None: as fast as it goes)
    on_pacing : on_pacing(report), called once with a paced run's
        `pacing.Pacer.report` (complete or stopped)
    output_file : a CSV file the rows stream to while the run goes
    check_finite : stop on NaN/inf on a Real connection
    progress : progress(k, n), called after step k of the run's n steps
        (k = 0 after initialization, every 250th step, k = n at the end)
    on_complete : on_complete(rows), called once output_file holds every row
        of a complete run and is closed, before it is read back; it may move
        the file (it returns the new path, else None)
    max_unpacked_size : the largest declared uncompressed size (bytes) of an
        SSP archive unpacked (see ssp.read_ssp)
    library : an FmuLibrary keeping the FMUs loaded across runs, by file
        (None: each FMU is unpacked and loaded for the run, removed after)
    """

    stop_time: float | None = None
    step: float = 1e-3
    start_time: float | None = None
    algorithm: Any = "gauss-seidel"
    clock: str = "exact"
    loop: str = "auto"
    parameter_set: str | None = None
    start_values: dict | None = None
    inputs: Any = None  # an InputTable, a Path or str, None (light: not imported)
    record: Sequence[str] | None = None
    record_every: int = 1
    events: Any = None  # an events.Events, a Path or str, None (light: not imported)
    rates: dict | None = None
    real_time: float | None = None
    on_pacing: Callable[[dict], None] | None = None
    output_file: Path | str | None = None
    check_finite: bool = True
    progress: Callable[[int, int], None] | None = None
    on_complete: Callable[[int], Path | None] | None = None
    max_unpacked_size: int = MAX_UNPACKED_SIZE
    library: Any = None  # an instance.FmuLibrary or None


SYSTEM_FIELDS = ("parameter_set", "start_values", "max_unpacked_size")
"""The RunOptions fields that apply to a System (`simulate_system`)."""
_FIELDS = tuple(f.name for f in fields(RunOptions))


def run_options(options: RunOptions | None, given: dict, settings: dict) -> RunOptions:
    """The options of a run from a public function's arguments.

    Parameters
    ----------
    options : the RunOptions passed (None: the defaults)
    given : the positional fields (stop_time, ...) -> value, None: not given
    settings : keyword fields -> value, each applied as given

    Raises
    ------
    TypeError
        for an unknown name, naming the fields
    """
    unknown = sorted(set(settings) - set(_FIELDS))
    if unknown:
        raise TypeError(f"unknown run option(s) {', '.join(unknown)} "
                        f"(RunOptions fields: {', '.join(_FIELDS)})")
    chosen = {name: value for name, value in given.items() if value is not None}
    return replace(options or RunOptions(), **chosen, **settings)

"""The one-call `simulate_system` (FMPy style) on a System or SSP file.

    result = simulate_system("ClosedLoop.ssp", stop_time=10, step=1e-3)
    result["robot.q[1]"]

runs any SSP 1.0 whose components are FMI 2.0 co-simulation FMUs coupled by
Real, Integer and Boolean connections, with the master (`master.simulate`).
"""
from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .errors import CoSimulationError
from .inputs import InputTable
from .instance import FmuLibrary
from .master import simulate
from .model import System
from .options import MAX_UNPACKED_SIZE
from .ssp import open_ssp

__all__ = ["simulate_system", "with_start_values"]


def with_start_values(system: System, parameter_set: str | None = None,
                      start_values: dict | None = None) -> list:
    """The system's components with the values of `parameter_set` (default:
    the first set, if any) and then `start_values` ("instance.variable" ->
    value) as their start values. A component that has bindings only in
    other sets gets a warning naming those sets. Returns a new Component
    list; raises CoSimulationError for an unknown set or instance."""
    if parameter_set is None:
        parameter_set = next(iter(system.parameter_sets), None)
    elif parameter_set not in system.parameter_sets:
        known = ", ".join(system.parameter_sets) or "none"
        raise CoSimulationError(f"{system.name}: no parameter set '{parameter_set}' "
                                f"(the system has: {known})")
    chosen = system.parameter_sets.get(parameter_set, {})
    _warn_unapplied(system, parameter_set)
    values = {**chosen, **(start_values or {})}
    names = {c.name for c in system.components}
    per_instance: dict[str, dict] = {name: {} for name in names}
    for qualified, value in values.items():
        instance, sep, variable = qualified.partition(".")
        if instance not in names or not variable:
            raise CoSimulationError(f"parameter {qualified}: instance must be one of "
                                    f"{', '.join(sorted(names))} (as instance.variable)")
        per_instance[instance][variable] = value
    return [replace(c, start_values={**c.start_values, **per_instance[c.name]})
            for c in system.components]


def _warn_unapplied(system: System, chosen: str | None) -> None:
    """Warn, per component, about parameter bindings that are not applied
    because none of them is in the set `chosen` of `system`."""
    for comp in system.components:
        mine = [name for name, values in system.parameter_sets.items()
                if any(q.partition(".")[0] == comp.name for q in values)]
        if mine and chosen not in mine:
            listed = ", ".join(f"'{name}'" for name in mine)
            warnings.warn(f"{comp.name}: its parameter bindings are not applied: they are in "
                          f"set(s) {listed}, and set '{chosen}' is selected", stacklevel=3)


def simulate_system(system: System | Path | str, stop_time: float | None = None,
                    step: float = 1e-3, start_time: float | None = None, *,
                    algorithm: str = "gauss-seidel", parameter_set: str | None = None,
                    start_values: dict | None = None, input=None,
                    record: Sequence[str] | None = None,
                    output_file: Path | str | None = None, check_finite: bool = True,
                    progress: Callable[[int], None] | None = None,
                    clock: str = "exact",
                    max_unpacked_size: int = MAX_UNPACKED_SIZE, loop: str = "auto",
                    library: FmuLibrary | None = None,
                    on_complete: Callable[[int], Path | None] | None = None) -> np.ndarray:
    """Co-simulate a System or an SSP file with a fixed communication step.

    Parameters: system, a System or the path of an .ssp archive or folder;
    stop_time / start_time (s), default the system's DefaultExperiment;
    step, the communication step (s); algorithm, "gauss-seidel" or "jacobi";
    parameter_set, a named set (default: the first); start_values,
    "instance.variable" -> value set on top; input, a CSV path or
    InputTable driving unconnected inputs; record, the recorded variables
    (default: every input and output); output_file, a CSV receiving the
    rows while the run goes; check_finite, stop on NaN/inf on a
    connection; progress(k), called with the steps done; clock, "exact"
    (t_k = t0 + k h) or "summed" (t_k = t_k-1 + h, as ecos);
    max_unpacked_size, the largest declared uncompressed size (bytes) of
    an SSP archive it unpacks (see read_ssp); loop, "auto", "compiled" or
    "python" (see master.simulate); library, an FmuLibrary keeping the
    FMUs loaded across runs, by file (an SSP archive given by path is
    unpacked anew each run, into new files: open it once with `open_ssp`
    and pass the System, or pass an SSP folder); on_complete(rows), called
    once the output_file holds every row and is closed (see master.simulate).
    Returns: a structured array with `time` and one field per recorded
    variable. Raises CoSimulationError (with the completed rows in
    `.result`) on a bad system or an FMU failure.
    """
    if not isinstance(system, System):
        with open_ssp(system, max_unpacked_size) as loaded:
            return simulate_system(loaded, stop_time, step, start_time, algorithm=algorithm,
                                   parameter_set=parameter_set, start_values=start_values,
                                   input=input, record=record, output_file=output_file,
                                   check_finite=check_finite, progress=progress, clock=clock,
                                   loop=loop, library=library, on_complete=on_complete)
    start = system.start_time if start_time is None else start_time
    stop = system.stop_time if stop_time is None else stop_time
    if stop is None:
        raise CoSimulationError(f"{system.name}: no stop time given and none in the "
                                f"system's DefaultExperiment")
    table = InputTable.from_csv(input) if isinstance(input, (str, Path)) else input
    return simulate(with_start_values(system, parameter_set, start_values), system.connections,
                    stop, step, start, algorithm=algorithm, inputs=table, record=record,
                    output_file=output_file, check_finite=check_finite, progress=progress,
                    clock=clock, problems=system.problems, loop=loop, library=library,
                    on_complete=on_complete)

"""The one-call `simulate_system` (FMPy style) on a System or SSP file.

    result = simulate_system("ClosedLoop.ssp", stop_time=10, step=1e-3)
    result["robot.q[1]"]

runs any SSP 1.0 whose components are FMI 2.0 or 3.0 co-simulation FMUs coupled by
Real, Integer and Boolean connections, with the master (`master.simulate`).
"""
from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from .errors import CoSimulationError
from .inputs import InputTable
from .master import simulate
from .model import System
from .names import NameProblem, instance_of, split_name
from .options import RunOptions, run_options
from .ssp import open_ssp

__all__ = ["simulate_system", "with_start_values"]


def with_start_values(system: System, parameter_set: str | None = None,
                      start_values: dict | None = None) -> list:
    """The system's components with the values of a parameter set and then
    `start_values` as their start values.

    A component that has bindings only in other sets gets a warning naming
    those sets.

    Parameters
    ----------
    system : the System
    parameter_set : the set applied first, default the first set, if any
    start_values : "instance.variable" -> value, applied after the set

    Returns
    -------
    a new Component list

    Raises
    ------
    CoSimulationError
        for an unknown set or instance
    """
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
        try:
            instance, variable = split_name(qualified)
        except NameProblem:
            instance = None
        if instance not in names:
            raise CoSimulationError(f"parameter {qualified}: instance must be one of "
                                    f"{', '.join(sorted(names))} (as instance.variable)")
        per_instance[instance][variable] = value
    return [replace(c, start_values={**c.start_values, **per_instance[c.name]})
            for c in system.components]


def _warn_unapplied(system: System, chosen: str | None) -> None:
    """Warn, per component, about parameter bindings that are not applied.

    Not applied: none of them is in the set `chosen`.

    Parameters
    ----------
    system : the System
    chosen : the selected set's name, or None
    """
    for comp in system.components:
        mine = [name for name, values in system.parameter_sets.items()
                if any(instance_of(q) == comp.name for q in values)]
        if mine and chosen not in mine:
            listed = ", ".join(f"'{name}'" for name in mine)
            warnings.warn(f"{comp.name}: its parameter bindings are not applied: they are in "
                          f"set(s) {listed}, and set '{chosen}' is selected", stacklevel=3)


def simulate_system(system: System | Path | str, stop_time: float | None = None,
                    step: float | None = None, start_time: float | None = None, *,
                    options: RunOptions | None = None, **settings) -> np.ndarray:
    """Co-simulate a System or an SSP file with a fixed communication step.

    Parameters
    ----------
    system : a System or the path of an .ssp archive or folder (an archive
        given by path is unpacked anew each run, into new files: with a
        `library`, open it once with `open_ssp` and pass the System)
    stop_time, step, start_time : t_N, h and t_0 in s (None: those of
        `options`, else t_N and t_0 of the system's DefaultExperiment, h = 1e-3 s)
    options : a RunOptions, the run's settings (None: the defaults)
    settings : RunOptions fields by keyword, over `options` (algorithm,
        parameter_set, start_values, inputs (or `input`): a CSV path or an
        InputTable, record, output_file, check_finite, progress(k, n),
        clock, max_unpacked_size, loop, library, on_complete; see RunOptions)

    Returns
    -------
    a structured array with `time` and one field per recorded variable

    Raises
    ------
    CoSimulationError
        (with the completed rows in `.result`) on a bad system or an FMU failure
    """
    if "input" in settings:
        settings["inputs"] = settings.pop("input")
    chosen = run_options(options, {"stop_time": stop_time, "step": step,
                                   "start_time": start_time}, settings)
    if not isinstance(system, System):
        with open_ssp(system, chosen.max_unpacked_size) as loaded:
            return simulate_system(loaded, options=chosen)
    start = system.start_time if chosen.start_time is None else chosen.start_time
    stop = system.stop_time if chosen.stop_time is None else chosen.stop_time
    if stop is None:
        raise CoSimulationError(f"{system.name}: no stop time given and none in the "
                                f"system's DefaultExperiment")
    given = chosen.inputs
    table = InputTable.from_csv(given) if isinstance(given, (str, Path)) else given
    return simulate(with_start_values(system, chosen.parameter_set, chosen.start_values),
                    system.connections, problems=system.problems,
                    options=replace(chosen, start_time=start, stop_time=stop, inputs=table))

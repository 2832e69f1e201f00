"""A co-simulation system and the one-call `simulate_system` (FMPy style).

    result = simulate_system("ClosedLoop.ssp", stop_time=10, step=1e-3)
    result["robot.q[1]"]

runs any SSP 1.0 whose components are FMI 2.0 co-simulation FMUs coupled by
Real, Integer and Boolean connections, with the master (`master.simulate`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .errors import CoSimulationError


@dataclass
class System:
    """FMU components, connections and named parameter sets
    (set name -> {"instance.variable": value}, in document order).
    `problems` are lines found while reading the system file (a component
    whose FMU is missing has fmu None); they are reported with the
    master's checks."""

    name: str
    components: list
    connections: list
    parameter_sets: dict = field(default_factory=dict)
    start_time: float = 0.0
    stop_time: float | None = None
    problems: list = field(default_factory=list)

    def parameterized(self, parameter_set: str | None = None, parameters: dict | None = None) -> list:
        """The components with the values of `parameter_set` (default: the
        first set, if any) and then `parameters` as start values."""
        if parameter_set is None:
            chosen = next(iter(self.parameter_sets.values()), {})
        elif parameter_set in self.parameter_sets:
            chosen = self.parameter_sets[parameter_set]
        else:
            known = ", ".join(self.parameter_sets) or "none"
            raise CoSimulationError(f"{self.name}: no parameter set '{parameter_set}' "
                                    f"(the system has: {known})")
        values = {**chosen, **(parameters or {})}
        names = {c.name for c in self.components}
        per_instance: dict[str, dict] = {name: {} for name in names}
        for qualified, value in values.items():
            instance, sep, variable = qualified.partition(".")
            if instance not in names or not variable:
                raise CoSimulationError(f"parameter {qualified}: instance must be one of "
                                        f"{', '.join(sorted(names))} (as instance.variable)")
            per_instance[instance][variable] = value
        return [replace(c, parameters={**c.parameters, **per_instance[c.name]})
                for c in self.components]


def simulate_system(system: System | Path | str, stop_time: float | None = None,
                    step: float = 1e-3, start_time: float | None = None, *,
                    algorithm: str = "gauss-seidel", parameter_set: str | None = None,
                    parameters: dict | None = None, input=None,
                    record: Sequence[str] | None = None,
                    output_file: Path | str | None = None, check_finite: bool = True,
                    progress: Callable[[int], None] | None = None,
                    clock: str = "exact") -> np.ndarray:
    """Co-simulate a System or an SSP file with a fixed communication step.

    stop_time / start_time default to the system's DefaultExperiment;
    `parameter_set` picks a named set (default: the first), `parameters`
    ("instance.variable" -> value) are set on top; `input` (CSV path or
    InputTable) drives unconnected inputs; `record` picks the recorded
    variables (default: every input and output); `output_file` receives the
    rows as CSV while the run goes; `clock` is "exact" (t_k = t0 + k h) or
    "summed" (t_k = t_k-1 + h, as ecos). Returns a structured array with `time`
    and one field per recorded variable. Raises CoSimulationError (with the
    completed rows in `.result`) on a bad system or an FMU failure.
    """
    from .inputs import InputTable
    from .master import simulate
    from .ssp import open_ssp

    if not isinstance(system, System):
        with open_ssp(system) as loaded:
            return simulate_system(loaded, stop_time, step, start_time, algorithm=algorithm,
                                   parameter_set=parameter_set, parameters=parameters,
                                   input=input, record=record, output_file=output_file,
                                   check_finite=check_finite, progress=progress, clock=clock)
    start = system.start_time if start_time is None else start_time
    stop = system.stop_time if stop_time is None else stop_time
    if stop is None:
        raise CoSimulationError(f"{system.name}: no stop time given and none in the "
                                f"system's DefaultExperiment")
    table = InputTable.from_csv(input) if isinstance(input, (str, Path)) else input
    return simulate(system.parameterized(parameter_set, parameters), system.connections,
                    stop, step, start, algorithm=algorithm, inputs=table, record=record,
                    output_file=output_file, check_finite=check_finite, progress=progress,
                    clock=clock, problems=system.problems)

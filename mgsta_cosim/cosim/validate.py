"""Checks of a system before anything runs: every problem is one line.

Missing or unloadable FMU, unknown instance or variable, a connection from
something that is not an output or into something that is not an input, a
type mismatch, an input fed twice, a start value for a variable that is not
a parameter (or input), for an input that is connected, or of the wrong
type (an Integer must be whole and fit an fmi2Integer), input-table columns
and cells and recorded names that do not fit; and the time grid.
"""
from __future__ import annotations

import math
import numbers
import warnings
from pathlib import Path

from .errors import CoSimulationError, shown
from .instance import SETTABLE, TYPES, RunFmus, value_type
from .names import NameProblem, split_name
from .values import INT32, is_int32

__all__ = ["check_system", "event_problems", "check_span", "step_count", "MAX_STEPS"]

MAX_STEPS = 2**53
"""Most communication steps of a run (k h is exact for integers k up to 2**53)."""


def check_span(start_time: float, stop_time: float, step: float) -> float:
    """Refuse a run that cannot count its steps; else return the span (s).

    Refused: a step that is not a positive number, a stop time not after the
    start time, more than MAX_STEPS steps.

    Parameters
    ----------
    start_time : s
    stop_time : s
    step : the communication step, s

    Raises
    ------
    CoSimulationError
        for a run refused
    """
    if not (isinstance(step, numbers.Real) and step > 0 and math.isfinite(step)):
        raise CoSimulationError(f"communication step must be a positive number, got {step!r}")
    span = stop_time - start_time
    if not (span > 0 and math.isfinite(span)):
        raise CoSimulationError(f"stop time {stop_time!r} must be after start time {start_time!r}")
    if not span / step <= MAX_STEPS:
        raise CoSimulationError(f"step {step:g} s is too small for the span {span:g} s: more than "
                                f"{MAX_STEPS:.3g} steps (the most t_k = t0 + k h counts exactly)")
    return span


def step_count(start_time: float, stop_time: float, step: float) -> int:
    """Number of communication steps of `step` from start_time to stop_time.

    A step that does not divide the span into whole steps gives a warning
    saying where the run will stop (the last whole step before stop_time).

    Parameters
    ----------
    start_time : s
    stop_time : s
    step : the communication step, s

    Returns
    -------
    N, so that the communication points are t_0 ... t_N
    """
    span = check_span(start_time, stop_time, step)
    n = round(span / step)
    if n >= 1 and abs(n * step - span) <= 1e-9 * span:
        return n
    n = math.floor(span / step)
    if n < 1:
        raise CoSimulationError(f"step {step:g} s is longer than the simulated span {span:g} s")
    warnings.warn(f"step {step:g} s does not divide the span {span:g} s into whole steps: "
                  f"the run stops at t = {start_time + n * step:.9g} s after {n} step(s)",
                  stacklevel=4)  # the caller of master.simulate (through Execution)
    return n


INTEGER_RANGE = f"a whole number in [{INT32[0]}, {INT32[1]}]"


def _is_double(value) -> bool:
    """Whether the real number `value` converts to a double (a huge int does not)."""
    try:
        float(value)
    except OverflowError:
        return False
    return True


def _value_fits(var, value) -> bool:
    """Whether `value` fits the type of variable `var` (an Integer within
    fmi2Integer, a Boolean 0 or 1, a Real a double, a String a str).

    Parameters
    ----------
    var : the fmpy ScalarVariable
    value : the start value
    """
    kind = value_type(var)
    if kind == "String":
        return isinstance(value, str)
    if isinstance(value, str) or not isinstance(value, numbers.Real):
        return False
    if kind == "Integer":
        return is_int32(value)
    if kind == "Boolean":
        return value in (0, 1)
    return _is_double(value)


class _Checker:
    def __init__(self, instances: dict):
        self.instances = instances
        self.missing: set[str] = set()  # instances whose FMU could not be loaded
        self.problems: list[str] = []

    def variable(self, qualified: str, context: str):
        """The variable named `instance.variable`, or None (problem noted).

        Parameters
        ----------
        qualified : instance.variable
        context : starts the problem's line
        """
        try:
            instance, name = split_name(qualified)
        except NameProblem as exc:
            self.problems.append(f"{context}: {exc}")
            return None
        inst = self.instances.get(instance)
        if inst is None:
            if instance not in self.missing:
                self.problems.append(f"{context}: unknown instance '{instance}'")
            return None
        var = inst.variables.get(name)
        if var is None:
            self.problems.append(f"{context}: no variable '{name}' in {instance} ({inst.md.modelName})")
        return var


def check_system(components, connections, instances: dict, inputs=None, record=None,
                 known=(), library=None, events=None) -> None:
    """Load the components' FMUs into `instances` and check everything.

    A component whose fmu is None is missing, already known.

    Parameters
    ----------
    components : the system's Component list
    connections : the system's Connection list
    instances : an empty dict filled with the loaded FmuInstance by name
    inputs : the InputTable, or None
    record : the recorded names (None: the default)
    known : problems found before (e.g. reading the system file), reported first
    library : an FmuLibrary the FMUs are taken from (None: each is loaded for this run)
    events : the run's events.Events, or None

    Raises
    ------
    CoSimulationError
        listing every problem, one per line
    """
    check = _Checker(instances)
    problems = check.problems
    problems += known
    seen = set()
    loader = RunFmus() if library is None else library
    for comp in components:
        if comp.name in seen or "." in comp.name or not comp.name:
            problems.append(f"instance name '{comp.name}' is empty, holds a '.' or is used twice")
            continue
        seen.add(comp.name)
        if comp.fmu is None:
            check.missing.add(comp.name)
            continue
        path = Path(comp.fmu)
        if not path.is_file():
            problems.append(f"{comp.name}: FMU file not found: {path}")
            check.missing.add(comp.name)
            continue
        try:
            instances[comp.name] = loader.instance(comp.name, path)
        except CoSimulationError as exc:
            problems.append(f"{comp.name}: cannot load {path.name}: {exc}")
            check.missing.add(comp.name)

    sources: dict[str, str] = {}
    for c in connections:
        context = f"connection {c.source} -> {c.target}"
        out = check.variable(c.source, context)
        inp = check.variable(c.target, context)
        if out is not None and out.causality != "output":
            problems.append(f"{context}: {c.source} is {_article(out.causality)}, not an output")
        if inp is not None and inp.causality != "input":
            problems.append(f"{context}: {c.target} is {_article(inp.causality)}, not an input")
        if out is not None and inp is not None:
            if value_type(out) not in TYPES or value_type(inp) not in TYPES:
                problems.append(f"{context}: only Real, Integer and Boolean can be connected")
            elif value_type(out) != value_type(inp):
                problems.append(f"{context}: type mismatch, {c.source} is {value_type(out)} "
                                f"and {c.target} is {value_type(inp)}")
        if c.target in sources:
            problems.append(f"input {c.target} is fed twice ({sources[c.target]} and {c.source})")
        sources.setdefault(c.target, c.source)
    for comp in components:
        if comp.name in instances:
            _check_start_values(comp, instances[comp.name], sources, problems)

    for name in (inputs.names if inputs is not None else []):
        context = f"{inputs.source}: column {name}"
        var = check.variable(name, context)
        if var is None:
            continue
        if var.causality != "input":
            problems.append(f"{context}: {name} is {_article(var.causality)}, not an input")
        elif value_type(var) not in TYPES:
            problems.append(f"{context}: {value_type(var)} inputs are not supported "
                            f"(only Real, Integer and Boolean)")
        elif name in sources:
            problems.append(f"{context}: {name} is connected to {sources[name]}, "
                            f"it cannot also be driven by the table")
        else:
            problems += _bad_cells(inputs, name, value_type(var), context)

    driven = set(inputs.names) if inputs is not None else set()
    for event in (events.events if events is not None else []):
        context = f"{events.source}: event at t = {event.time:g} s"
        for name, value in event.values.items():
            var = check.variable(name, context)
            if var is not None:
                problems += event_problems(var, name, value, event.ramp, sources, driven, context)

    if record is not None:
        if len(set(record)) != len(record):
            problems.append("a recorded variable is named twice")
        for name in record:
            var = check.variable(name, "record")
            if var is not None and value_type(var) not in TYPES:
                problems.append(f"record: {name} is {value_type(var)}, only Real, Integer and "
                                f"Boolean can be recorded")
    if problems:
        raise CoSimulationError("\n".join(map(shown, problems)))  # one line each


def _check_start_values(comp, inst, sources: dict, problems: list) -> None:
    """Note in `problems` each start value of `comp` that its instance cannot take.

    Parameters
    ----------
    comp : the Component
    inst : its FmuInstance
    sources : connected inputs -> their source
    problems : where each is noted
    """
    for name, value in comp.start_values.items():
        var = inst.variables.get(name)
        where = f"{comp.name}.{name}"
        if var is None:
            problems.append(f"{comp.name}: no variable '{name}' in {inst.md.modelName}")
        elif var.causality not in SETTABLE or var.variability == "constant":
            what = "a constant" if var.variability == "constant" else _article(var.causality)
            problems.append(f"{where} is {what}, not a parameter: its value cannot be set")
        elif where in sources:
            problems.append(f"{where} is connected to {sources[where]}: its value comes from "
                            f"there and cannot be set")
        elif value_type(var) not in inst.set_types:
            problems.append(f"{where} is {value_type(var)}: only {', '.join(inst.set_types)} "
                            f"values can be set")
        elif not _value_fits(var, value):
            need = f" (it must be {INTEGER_RANGE})" if value_type(var) == "Integer" else ""
            problems.append(f"{where} is {value_type(var)}, cannot be set to {value!r}{need}")


def event_problems(var, name: str, value, ramp: float, sources: dict, driven: set,
                    context: str) -> list[str]:
    """What keeps an event from setting `name` to `value`: a variable that is
    neither an input nor a tunable parameter, a connected or table-driven
    input, a value of the wrong type, a ramp of a variable that is not Real.

    Parameters
    ----------
    var : the variable's fmpy ScalarVariable
    name : instance.variable
    value : the event's value
    ramp : the event's ramp, s (0: none)
    sources : connected inputs -> their source
    driven : the table-driven inputs
    context : starts each problem's line

    Returns
    -------
    the problems (empty if none)
    """
    kind = value_type(var)
    if var.causality == "parameter" and var.variability != "tunable":
        return [f"{context}: {name} is a {var.variability or 'fixed'} parameter, not tunable: "
                f"an event cannot change it during the run"]
    if var.causality not in SETTABLE:
        return [f"{context}: {name} is {_article(var.causality)}: an event sets only inputs "
                f"and tunable parameters"]
    if name in sources:
        return [f"{context}: {name} is connected to {sources[name]}: an event cannot set it"]
    if name in driven:
        return [f"{context}: {name} is driven by the input table: an event cannot also set it"]
    if kind not in TYPES:
        return [f"{context}: {name} is {kind}: an event sets only Real, Integer and Boolean"]
    if not _value_fits(var, value):
        need = f" (it must be {INTEGER_RANGE})" if kind == "Integer" else ""
        return [f"{context}: {name} is {kind}, cannot be set to {value!r}{need}"]
    if ramp and kind != "Real":
        return [f"{context}: {name} is {kind}: only a Real can ramp"]
    return []


def _bad_cells(inputs, name: str, kind: str, context: str) -> list[str]:
    """The first cell of table column `name` that an input of type `kind` cannot take.

    An Integer must be whole and fit an fmi2Integer, a Boolean 0 or 1.

    Parameters
    ----------
    inputs : the InputTable
    name : the column
    kind : the input's type
    context : starts the problem's line

    Returns
    -------
    a one-item list of problems (empty if every cell fits)
    """
    if kind == "Real":
        return []
    for row, value in enumerate(inputs.columns[name]):
        fits = is_int32(float(value)) if kind == "Integer" else value in (0.0, 1.0)
        if not fits:
            need = INTEGER_RANGE if kind == "Integer" else "0 or 1"
            return [f"{context}: data row {row + 1} holds {float(value)!r}, but {name} is {kind} "
                    f"(it must be {need})"]
    return []


def _article(causality: str) -> str:
    return f"{'an' if causality[0] in 'aeiou' else 'a'} {causality}"

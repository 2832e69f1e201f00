"""The timed events of a campaign spec: fixed, or sampled like a parameter.

A spec names an events file (cosim.events' format, relative to the spec)
whose events every run has, and/or gives [[event]] tables of its own, in
that format, where `time`, `ramp` and each value of `set` is a number (a
boolean for a value) or a distribution table as in [parameters] (uniform,
normal with clip, choices; levels; no percent: an event has no nominal):

    events = "faults.toml"                  # fixed events of every run
    [[event]]
    time = {uniform = [1.0, 5.0]}           # s
    ramp = 0.2                              # s, optional
    set = {"g.k" = {uniform = [-2, 2]}, "g.u" = 1.0}

Each sampled field of the i-th table is a column of runs.csv, sampled
with the campaign's method and seed after the parameters:
`event{i}.time`, `event{i}.ramp`, `event{i}.{instance.variable}`. A run's
Events (`run_events`) are the file's, then the tables' with its sampled
values; the nominal run has the file's and the tables that sample nothing.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..cosim import CoSimulationError
from ..cosim.events import Event, Events, read_events
from ..cosim.instance import value_type
from ..cosim.names import NameProblem, split_name
from ..cosim.validate import event_problems
from ..study.settings import brief

__all__ = ["EventTable", "parse_events", "event_columns", "run_events", "event_problems_in"]

_KEYS = ("time", "ramp", "set")


@dataclass(frozen=True)
class EventTable:
    """One [[event]] table of a spec, checked.

    Parameters
    ----------
    index : its number, from 1, in the spec
    time : s, a number or a distribution table
    ramp : s, a number or a distribution table (0: a step)
    values : "instance.variable" -> a number, a boolean or a distribution table
    """

    index: int
    time: object
    ramp: object
    values: dict

    def fields(self) -> dict:
        """Column name -> field value, of every field (time, ramp, each value)."""
        prefix = f"event{self.index}."
        return {prefix + "time": self.time, prefix + "ramp": self.ramp,
                **{prefix + name: value for name, value in self.values.items()}}


def parse_events(data: dict, folder: Path, entry_problem) -> tuple:
    """The events of a spec's table: its events file's and its [[event]] tables.

    Parameters
    ----------
    data : the spec's TOML table
    folder : the spec's folder (a relative events file is taken from there)
    entry_problem : the check of a distribution table, entry -> problem or None

    Returns
    -------
    (Events of the file or None, [EventTable], problems)
    """
    fixed, problems = None, []
    if "events" in data:
        given = data["events"]
        if not isinstance(given, str) or not given:
            problems.append(f"events: the path of an events file, not {brief(given)}")
        else:
            try:
                fixed = read_events(Path(folder) / given)
            except CoSimulationError as exc:
                problems.append(f"events: {exc}")
    tables = data.get("event", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        return fixed, [], problems + ["event: must be [[event]] tables"]
    found = []
    for i, table in enumerate(tables, 1):
        before = len(problems)
        event = _table(i, table, entry_problem, problems)
        if len(problems) == before:
            found.append(event)
    return fixed, found, problems


def _table(index: int, table: dict, entry_problem, problems: list) -> EventTable:
    """The EventTable of one [[event]] table; its problems noted.

    Parameters
    ----------
    index : its number, from 1
    table : the table
    entry_problem : the check of a distribution table
    problems : where problems are noted
    """
    where = f"event {index}"
    problems += [f"{where}: unknown key '{k}' (keys: {', '.join(_KEYS)})" for k in table
                 if k not in _KEYS]
    time, ramp, values = table.get("time"), table.get("ramp", 0.0), table.get("set")
    if time is None:
        problems.append(f"{where}: no time")
    else:
        _field(f"{where}: time", time, entry_problem, problems)
    _field(f"{where}: ramp", ramp, entry_problem, problems, low=0.0)
    if not isinstance(values, dict) or not values:
        problems.append(f'{where}: set must be a table of "instance.variable" = value')
        values = {}
    ramps = ramp != 0
    for name, value in values.items():
        try:
            split_name(name)
        except NameProblem as exc:
            problems.append(f"{where}: {exc}")
            continue
        _field(f"{where}: set.{name}", value, entry_problem, problems, booleans=True)
        if ramps and any(isinstance(v, bool) for v in _possible(value)):
            problems.append(f"{where}: set.{name} is a boolean, it cannot ramp")
    return EventTable(index, time, ramp, dict(values))


def _field(where: str, value, entry_problem, problems: list, low: float | None = None,
           booleans: bool = False) -> None:
    """Note the problem of one field: a number (or a boolean, with
    `booleans`), or a distribution table; at least `low` if given.

    Parameters
    ----------
    where : names the field in the problem
    value : its value
    entry_problem : the check of a distribution table
    problems : where the problem is noted
    low : the least value (None: any)
    booleans : whether a boolean is a value
    """
    what = "a number" + (", a boolean" if booleans else "") + " or a distribution table"
    if isinstance(value, dict) and not booleans \
            and any(isinstance(v, bool) for v in _possible(value)):
        problems.append(f"{where}: its choices must be numbers, not booleans")
    elif isinstance(value, dict):
        if "percent" in value:
            problems.append(f"{where}: percent needs a nominal value, an event has none "
                            f"(use uniform, normal or choices)")
            return
        problem = entry_problem(value)
        if problem:
            problems.append(f"{where}: {problem}")
            return
        if low is not None and _least(value) < low:
            problems.append(f"{where}: every value it takes must be >= {low:g} "
                            f"(a normal one needs clip = [{low:g}, ...])")
    elif isinstance(value, bool):
        if not booleans:
            problems.append(f"{where}: must be {what}, not {brief(value)}")
    elif not _finite(value):
        problems.append(f"{where}: must be {what}, not {brief(value)}")
    elif low is not None and value < low:
        problems.append(f"{where}: must be >= {low:g}, not {brief(value)}")


def _finite(x) -> bool:
    """Whether `x` is a finite number (not a bool)."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and abs(x) <= 1e308 \
        and x == x


def _least(entry: dict) -> float:
    """The least value a checked distribution table can give."""
    if "uniform" in entry:
        return entry["uniform"][0]
    if "normal" in entry:
        return entry.get("clip", (-float("inf"),))[0]
    return min(float(v) for v in entry["choices"])


def _possible(value) -> list:
    """The values a field can take that matter to a check: a fixed value,
    the choices; [] for a continuous distribution."""
    if isinstance(value, dict):
        choices = value.get("choices")
        return list(choices) if isinstance(choices, list) else []
    return [value]


def event_columns(tables: list[EventTable]) -> dict:
    """The sampled fields of `tables`: column name -> distribution table, in order.

    Parameters
    ----------
    tables : the EventTables
    """
    return {name: entry for table in tables for name, entry in table.fields().items()
            if isinstance(entry, dict)}


def run_events(fixed: Events | None, tables: list[EventTable], values: dict,
               source: str) -> Events | None:
    """The Events of one run.

    Parameters
    ----------
    fixed : the events file's Events (None: none)
    tables : the spec's EventTables
    values : the run's sampled values, column name -> value (a table whose
        sampled fields are not all there is left out: the nominal run's)
    source : the spec's name, for messages

    Returns
    -------
    the file's events then the tables', None if there are none
    """
    events = list(fixed.events) if fixed is not None else []
    for table in tables:
        filled = {name: values.get(name, entry) if isinstance(entry, dict) else entry
                  for name, entry in table.fields().items()}
        if any(isinstance(v, dict) for v in filled.values()):
            continue
        prefix = f"event{table.index}."
        events.append(Event(float(filled[prefix + "time"]),
                            {name: filled[prefix + name] for name in table.values},
                            float(filled[prefix + "ramp"])))
    return Events(events, source) if events else None


def event_problems_in(fixed: Events | None, tables: list[EventTable], variables: dict,
                      fed: dict, where: str) -> list[str]:
    """What keeps the events of a spec from running on a system, before any
    run: each set variable must be an unconnected input or a tunable
    parameter that takes every value it may be given (an Integer or a
    Boolean sampled by choices only), a ramp on a Real only.

    Parameters
    ----------
    fixed : the events file's Events (None: none)
    tables : the spec's EventTables
    variables : instance -> its variables by name (fmpy ScalarVariables)
    fed : connected input -> its source
    where : the system, as the messages name it

    Returns
    -------
    the problems, one per line's part (empty if none)
    """
    checks = []
    for event in (fixed.events if fixed is not None else []):
        for name, value in event.values.items():
            checks.append((f"events: {fixed.source}: event at t = {event.time:g} s", name,
                           [value], event.ramp, False))
    for table in tables:
        ramp = 1.0 if isinstance(table.ramp, dict) or table.ramp else 0.0
        for name, value in table.values.items():
            checks.append((f"event {table.index}", name, _possible(value), ramp,
                           isinstance(value, dict) and "choices" not in value))
    problems = []
    for context, name, values, ramp, continuous in checks:
        instance, variable = split_name(name)
        var = variables.get(instance, {}).get(variable)
        if instance not in variables:
            problems.append(f"{context}: {name}: no such instance in {where}")
        elif var is None:
            problems.append(f"{context}: {name}: no variable '{variable}' in {instance}")
        else:
            found = [p for v in (values or [0.0]) for p in
                     event_problems(var, name, v, ramp, fed, set(), context)]
            if continuous and value_type(var) in ("Integer", "Boolean"):
                found = found[:1] or [f"{context}: {name} is {value_type(var)}: sample it with "
                                      f"choices = [...] (a sampled number is not whole)"]
            problems += list(dict.fromkeys(found))
    return problems

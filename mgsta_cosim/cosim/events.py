"""Timed events (scenario files): changes of inputs and tunable parameters.

An events file is TOML, a public format:

    [[event]]
    time = 2.0                      # s
    set = { "robot.w_amp" = 0.5 }   # "instance.variable" = value
    ramp = 0.5                      # optional, s: a linear change over 0.5 s

Each event sets its variables at a communication point: the first t_k =
t0 + k h at or after its time (within 1e-9 h, so 0.3 on a 0.1 s grid is
t_3), t_0 for a time before the start, never for a time after the stop.
A `ramp` (Real variables only) goes linearly from the variable's value at
that point to the event's value, reaching it ramp s later: at t_k the
value is v0 + (v1 - v0) min(1, (k - k_e) h / ramp). A later event on the
same variable takes over from the value it finds. The value before any
event is the variable's start value (the run's, else the modelDescription's).

Events are applied where the table-driven inputs are (`coupling.drive`):
after the FMUs stepped to t_k, before the exchange at t_k, so the row of
t_k shows them (at t_0: in initialization mode). Only inputs that are not
connected or table-driven, and parameters with variability "tunable", can
be set (`validate.check_system`).
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import CoSimulationError
from .names import NameProblem, split_name

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

__all__ = ["Event", "Events", "read_events", "event_step", "GRID_TOLERANCE"]

GRID_TOLERANCE = 1e-9
"""An event at t applies at the first t_k >= t - GRID_TOLERANCE h."""
_KEYS = {"time", "set", "ramp"}


@dataclass(frozen=True)
class Event:
    """One change.

    Parameters
    ----------
    time : s
    values : "instance.variable" -> value (a number or a bool)
    ramp : s, the duration of a linear change (0: a step)
    """

    time: float
    values: dict
    ramp: float = 0.0


@dataclass
class Events:
    """The events of a run, in file order.

    Parameters
    ----------
    events : the Event list
    source : where they come from (a file name), for messages
    """

    events: list = field(default_factory=list)
    source: str = "events"

    @property
    def names(self) -> list[str]:
        """The variables the events set, in the order first named."""
        return list(dict.fromkeys(n for e in self.events for n in e.values))

    def record(self, start: float, step: float, n_steps: int) -> list[dict]:
        """The events as a run record lists them: each with the point it applies at.

        Parameters
        ----------
        start : t_0, s
        step : h, s
        n_steps : N

        Returns
        -------
        [{"time", "set", "ramp", "applied_at" (s, None: after the stop time)}]
        """
        rows = []
        for e in self.events:
            k = event_step(e.time, start, step)
            rows.append({"time": e.time, "set": dict(e.values), "ramp": e.ramp,
                         "applied_at": start + k * step if k <= n_steps else None})
        return rows

    def tracks(self, start: float, step: float, initial: dict) -> dict:
        """Each variable's course over the steps: name -> Track.

        Parameters
        ----------
        start : t_0, s
        step : h, s
        initial : name -> the value before any event
        """
        order = sorted(range(len(self.events)),
                       key=lambda i: (event_step(self.events[i].time, start, step), i))
        tracks = {name: Track(float(initial[name])) for name in self.names}
        for i in order:
            e = self.events[i]
            k = event_step(e.time, start, step)
            span = math.ceil(e.ramp / step - GRID_TOLERANCE) if e.ramp > 0 else 0
            for name, value in e.values.items():
                tracks[name].add(k, span, float(value), e.ramp / step if e.ramp > 0 else 0.0)
        return tracks


class Track:
    """The value of one variable at each step k: piecewise constant or linear.

    Parameters
    ----------
    initial : the value before the first segment
    """

    def __init__(self, initial: float):
        self.initial = initial
        self.segments: list[tuple[int, int, float, float, float]] = []  # k, span, v0, v1, ramp/h

    def value(self, k: int) -> float:
        """The value at step k (k: the step index)."""
        return float(self.values(np.array([k]))[0])

    def add(self, k: int, span: int, target: float, steps: float) -> None:
        """A change at step k to `target`, over `steps` steps (0: at once).

        Parameters
        ----------
        k : the step it applies at
        span : the steps it takes to reach the target (0 for a step change)
        target : the value reached
        steps : ramp / h (0 for a step change)
        """
        self.segments.append((k, span, self.value(k), target, steps))

    def values(self, ks: np.ndarray) -> np.ndarray:
        """The values at the steps `ks` (an integer array)."""
        out = np.full(len(ks), self.initial)
        for k, _, v0, v1, steps in self.segments:
            after = ks >= k
            if steps:
                fraction = np.minimum(1.0, (ks[after] - k) / steps)
                out[after] = v0 + (v1 - v0) * fraction
            else:
                out[after] = v1
        return out

    def changes(self, ks: np.ndarray) -> np.ndarray:
        """Whether the value is (re)set at each step of `ks`: a segment's first
        step and every step of its ramp, up to the next segment."""
        mask = np.zeros(len(ks), dtype=np.uint8)
        starts = [s[0] for s in self.segments] + [None]
        for (k, span, *_), following in zip(self.segments, starts[1:]):
            end = k + span if following is None else min(k + span, following - 1)
            mask[(ks >= k) & (ks <= end)] = 1
        return mask


def event_step(time: float, start: float, step: float) -> int:
    """The step k an event at `time` applies at (see the module's docstring).

    Parameters
    ----------
    time : the event's time, s
    start : t_0, s
    step : h, s
    """
    return max(0, math.ceil((time - start) / step - GRID_TOLERANCE))


def read_events(path: Path | str) -> Events:
    """The events of the TOML file `path` (format: the module's docstring).

    Raises
    ------
    CoSimulationError
        one line naming the file and every problem
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise CoSimulationError(f"{path}: cannot read the events file ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise CoSimulationError(f"{path}: not a valid TOML file ({exc})") from None
    return events_from(data, str(path))


def events_from(data: dict, source: str) -> Events:
    """The events of a parsed TOML table ({"event": [...]}).

    Parameters
    ----------
    data : the table
    source : its name in messages (a file name)

    Raises
    ------
    CoSimulationError
        one line naming `source` and every problem
    """
    problems = [f"unknown key '{k}' (an events file holds [[event]] tables only)"
                for k in data if k != "event"]
    tables = data.get("event", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        problems.append("'event' must be [[event]] tables")
        tables = []
    events = []
    for i, table in enumerate(tables, 1):
        event = _event(table, f"event {i}", problems)
        if event is not None:
            events.append(event)
    if not tables and not problems:
        problems.append("no [[event]] table")
    if problems:
        raise CoSimulationError(f"{source}: {'; '.join(problems)}")
    return Events(events, source)


def _event(table: dict, where: str, problems: list) -> Event | None:
    """The Event of one [[event]] table, or None (its problems noted).

    Parameters
    ----------
    table : the table
    where : "event i", starts each problem
    problems : where problems are noted
    """
    before = len(problems)
    problems += [f"{where}: unknown key '{k}' (keys: time, set, ramp)" for k in table
                 if k not in _KEYS]
    time, ramp = table.get("time"), table.get("ramp", 0.0)
    if time is None:
        problems.append(f"{where}: no time")
    elif not _number(time):
        problems.append(f"{where}: time must be a finite number of seconds, got {time!r}")
    if not _number(ramp) or ramp < 0:
        problems.append(f"{where}: ramp must be a non-negative number of seconds, got {ramp!r}")
    values = table.get("set")
    if not isinstance(values, dict) or not values:
        problems.append(f"{where}: set must be a table of \"instance.variable\" = value")
        values = {}
    for name, value in values.items():
        try:
            split_name(name)
        except NameProblem as exc:
            problems.append(f"{where}: {exc}")
        if not (_number(value) or isinstance(value, bool)):
            problems.append(f"{where}: {name} = {value!r} is not a number or a boolean")
        elif ramp and isinstance(value, bool):
            problems.append(f"{where}: {name} is a boolean, it cannot ramp")
    if len(problems) > before:
        return None
    return Event(float(time), dict(values), float(ramp))


def _number(value) -> bool:
    """Whether `value` is a finite real number (not a bool)."""
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))

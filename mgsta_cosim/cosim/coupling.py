"""The coupling of a loaded system: every get and set the master makes.

A `Coupling` lays out the master's row of values (one float64 per
variable it handles), turns the algorithm's batches into ctypes transfers
on that row, drives unconnected inputs from an input table, and knows
which slots hold the recorded columns. The algorithms (`algorithms`)
decide in which order its transfers run.
"""
from __future__ import annotations

import numpy as np

from . import schedule
from .exchange import Get, Set
from .instance import TYPES, value_type
from .names import split_name
from .values import parse_double

__all__ = ["Coupling", "WINDOW", "interpolated"]

WINDOW = 1000
"""Communication points whose table-driven input values are computed at a time."""


def interpolated(var) -> bool:
    """Whether a table-driven input is interpolated linearly between rows:
    a continuous Real. Every other (a discrete Real, an Integer, a Boolean)
    takes the last row at or before t.

    Parameters
    ----------
    var : the input's fmpy ScalarVariable
    """
    return var.type == "Real" and var.variability in (None, "continuous")


def _initial(names: list[str], instances: dict, components) -> dict:
    """The value of each variable an event sets before any event: its start
    value in the run, else its modelDescription's (0 if it has none).

    Parameters
    ----------
    names : the "instance.variable" names
    instances : name -> FmuInstance
    components : the Component list (their start values)
    """
    given = {f"{c.name}.{v}": value for c in components for v, value in c.start_values.items()}
    values = {}
    for name in names:
        if name in given:
            values[name] = float(given[name])
            continue
        instance, variable = split_name(name)
        var = instances[instance].variables[variable]
        start = (var.start or "0").strip()
        values[name] = {"true": 1.0, "false": 0.0}.get(start, None)
        if values[name] is None:
            values[name] = float(parse_double(start))
    return values


def _skipped(*args) -> int:
    """Stands for a set call that is not made; returns fmi2OK."""
    return 0


class _Layout:
    """Row slots: every batch gets a contiguous slice, in creation order."""

    def __init__(self):
        self.slot: dict[str, int] = {}

    def claim(self, instance: str, names: list[str]) -> int:
        """Give the variables of one batch consecutive slots of the row.

        Parameters
        ----------
        instance : the instance's name
        names : the batch's variable names

        Returns
        -------
        the first slot
        """
        start = len(self.slot)
        for name in names:
            self.slot[f"{instance}.{name}"] = len(self.slot)
        return start


class Coupling:
    """Instances, their transfers in the algorithm's order, the row."""

    def __init__(self, instances, components, connections, algorithm, inputs, record,
                 check_finite, clock, events=None):
        """Order the transfers and lay out the row.

        Parameters
        ----------
        instances : name -> FmuInstance, loaded and checked
        components : the Component list, in call order
        connections : the Connection list
        algorithm : an Algorithm; its `plan` orders the batches
        inputs : an InputTable, or None
        record : the recorded names; None: every input and output
        check_finite : check connected Real values for NaN/inf
        clock : the Clock of the communication points t_0 ... t_N
        events : the run's events.Events (checked), or None
        """
        self.instances, self.components = instances, components
        self.clock = clock
        self.sources = {c.target: c.source for c in connections}
        self.batches = algorithm.plan(instances, self.sources)
        driven = inputs.names if inputs is not None else []
        self.driven_batches = schedule.group([("set", *split_name(n)) for n in driven], instances)
        named = events.names if events is not None else []
        self.event_batches = schedule.group([("set", *split_name(n)) for n in named], instances)
        self.tracks = events.tracks(clock.start, clock.step, _initial(
            named, instances, components)) if named else {}
        handled = {f"{b.instance}.{v}" for b in self.batches + self.driven_batches
                   + self.event_batches for v in b.variables}
        self.columns = record if record is not None else [
            f"{i.name}.{v.name}" for i in instances.values()
            for v in i.of("input", "output") if value_type(v) in TYPES]
        rest = [split_name(c) for c in self.columns if c not in handled]
        fixed = [("get", i, v) for i, v in rest if instances[i].variables[v].causality == "input"]
        extra = [("get", i, v) for i, v in rest if instances[i].variables[v].causality != "input"]
        self.fixed_batches = schedule.group(fixed, instances)   # read once after init
        self.extra_batches = schedule.group(extra, instances)   # read at every record
        self.layout = _Layout()
        self.starts = [self.layout.claim(b.instance, b.variables)
                       for b in self.batches + self.driven_batches
                       + self.fixed_batches + self.extra_batches + self.event_batches]
        self.row = np.zeros(len(self.layout.slot))
        self.record_slots = np.array([self.layout.slot[c] for c in self.columns], dtype=np.intp)
        self.inputs, self.check_finite = inputs, check_finite
        self.rates = {c.name: c.rate for c in components if c.rate != 1}

    def make_transfers(self) -> None:
        """Build the ctypes transfers (after instantiation)."""
        starts = iter(self.starts)
        slot = self.layout.slot

        def transfer(b, **kw):
            inst = self.instances[b.instance]
            variables = [inst.variables[v] for v in b.variables]
            cls = Get if b.kind == "get" else Set
            return cls(inst, b.kind, b.type, variables, self.row, next(starts), **kw)

        ops = []
        for b in self.batches:
            if b.kind == "set":
                targets = [f"{b.instance}.{v}" for v in b.variables]
                ops.append(transfer(b, sources=[slot[self.sources[t]] for t in targets],
                                    labels=[(self.sources[t], t) for t in targets],
                                    check=self.check_finite))
            else:
                ops.append(transfer(b))
        self.all_ops = ops
        self.driven = [(transfer(b), b) for b in self.driven_batches]
        self.window, self.window_values, self.window_masks = range(0), [], []
        self.fixed = [transfer(b) for b in self.fixed_batches]
        self.all_extra = [transfer(b) for b in self.extra_batches]
        self.driven += [(transfer(b), b) for b in self.event_batches]
        self._views: dict = {}
        self.ops, self.gets, self.sets = ops, [op for op in ops if isinstance(op, Get)], [
            op for op in ops if isinstance(op, Set)]
        self.extra = self.all_extra   # every instance is at t_0 (k = 0 is a multiple of any rate)

    def at(self, k: int) -> None:
        """Make `ops`, `gets`, `sets` and `extra` the transfers of the
        instances at a point of theirs at t_k (all, unless a component steps
        every n-th point: `rates`, see `due`) (k: step index)."""
        if not self.rates:
            return  # every instance at every point: the views stay all of them
        due = frozenset(name for name, n in self.rates.items() if not self.due(name, k))
        if due not in self._views:
            ops = [op for op in self.all_ops if op.inst.name not in due]
            self._views[due] = (ops, [op for op in ops if isinstance(op, Get)],
                                [op for op in ops if isinstance(op, Set)],
                                [op for op in self.all_extra if op.inst.name not in due])
        self.ops, self.gets, self.sets, self.extra = self._views[due]

    def due(self, name: str, k: int) -> bool:
        """Whether instance `name` is at a point of its own at t_k: k a multiple
        of its rate, or the last point N.

        Parameters
        ----------
        name : the instance
        k : step index
        """
        n = self.rates.get(name, 1)
        return k % n == 0 or k == self.clock.n_steps

    def _sample(self, k: int) -> None:
        """The driven inputs' values at t_k ... t_k+WINDOW-1 (k: step index)."""
        times = self.clock.times(k, k + WINDOW)
        self.window = range(k, k + len(times))
        self.window_values = self.drive_values(k, times)
        self.window_masks = self.drive_masks(k, len(times))

    def drive_values(self, first: int, times: np.ndarray) -> list[np.ndarray]:
        """The driven variables' values at t_first, ... (`times`, s): per driven
        set (the table's, then the events'), a C-contiguous (len(times), n)
        float array.

        Parameters
        ----------
        first : the step index of times[0]
        times : the points, s
        """
        ks = np.arange(first, first + len(times))
        return [np.ascontiguousarray(np.column_stack([
            self.tracks[f"{b.instance}.{v}"].values(ks) if b in self.event_batches
            else self.inputs.sample(f"{b.instance}.{v}", times, interpolate=interpolated(
                self.instances[b.instance].variables[v])) for v in b.variables]))
            for _, b in self.driven]

    def drive_masks(self, first: int, n: int) -> list:
        """Per driven set, None (the table's: set at every point) or, for an
        event set, a uint8 array saying at which of the n points from step
        `first` it is set (an event or a ramp at that point).

        Parameters
        ----------
        first : step index
        n : the number of points
        """
        ks = np.arange(first, first + n)
        return [None if b not in self.event_batches else np.bitwise_or.reduce(
            [self.tracks[f"{b.instance}.{v}"].changes(ks) for v in b.variables])
            for _, b in self.driven]

    def drive(self, k: int) -> None:
        """Set the driven inputs to their values at t_k: the table's at every
        point, the events' where one applies (k: step index)."""
        if not self.driven:
            return
        if k not in self.window:
            self._sample(k)
        row = k - self.window.start
        for (op, _), values, mask in zip(self.driven, self.window_values, self.window_masks):
            op.region[:] = values[row]
            if mask is None or mask[row]:
                op()

    def mute(self, instance: str) -> None:
        """From now on, skip every set call to `instance` (an FMU that asked
        to stop: the standard allows no set after its doStep discarded)."""
        for op in self.all_ops + [op for op, _ in self.driven]:
            if isinstance(op, Set) and op.inst.name == instance:
                op.func = _skipped

    def resolve(self) -> None:
        """Every get and set in the planned order."""
        for op in self.ops:
            op()

    def sweep(self) -> None:
        """Read every output, then set every connected input from them."""
        for op in self.gets:
            op()
        for op in self.sets:
            op()

    def read_extra(self) -> None:
        """Read the recorded variables that no transfer reads already."""
        for op in self.extra:
            op()

    def each(self, method: str, *args) -> None:
        """Call the FmuInstance method `method` (e.g. "exit_initialization") with
        `args` on every instance, in component order."""
        for comp in self.components:
            getattr(self.instances[comp.name], method)(*args)

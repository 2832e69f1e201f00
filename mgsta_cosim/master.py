"""A fixed-step co-simulation master for FMI 2.0 co-simulation FMUs.

Give it components (FMU files with instance names and start values) and
connections `"a.y" -> "b.u"` (Real, Integer or Boolean); `simulate` then

- checks the whole system before anything runs and reports every problem
  on a line of its own (see `validate`);
- computes communication points as t_k = t0 + k*h (no drift, FMPy #887);
  `clock="summed"` gives t_k = t_k-1 + h instead, the grid of engines that
  add up the step (ecos), to reproduce their results bit for bit;
- exchanges values with the algorithm asked for (`schedule`):
  "gauss-seidel" resolves direct feedthrough exactly at every t_k;
  "jacobi" is ecos's fixed-step algorithm, call for call: at t_0 ecos's
  initialization (n Jacobi sweeps in initialization mode for n instances,
  then one after it), and per step: every FMU does its step, every output
  is read, every connected input is set from those values, every output is
  read again (those are the values recorded at t_k+1);
- drives unconnected inputs from an `InputTable`;
- checks every value on a connection for NaN/infinity (`check_finite`);
- checks every fmi2 status: fmi2Error/fmi2Fatal raise CoSimulationError
  naming instance, FMI function, time and the FMU's own log, with the rows
  completed so far in `.result`; fmi2Discard stops cleanly (every FMU
  terminated) and raises StoppedEarly, also with the rows completed; Ctrl-C
  stops after the current step (Interrupted, with the rows completed);
- streams the rows to `output_file` (CSV) as it goes, closing it with a
  `# stopped ...` line if the run stopped early.

It returns a NumPy structured array with a `time` field and one field per
recorded variable, `instance.variable`: by default every input and output.
"""
from __future__ import annotations

import itertools
import signal
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from . import schedule
from .errors import CoSimulationError, Interrupted, StoppedEarly
from .exchange import Get, NonFiniteValue, Set
from .inputs import InputTable
from .instance import (DISCARD, TYPES, FmuFailure, FmuInstance, release, shared_callbacks,
                       status_name, value_type)
from .results import CsvWriter
from .schedule import split_name
from .validate import check_system, communication_points

__all__ = ["Component", "Connection", "CoSimulationError", "Interrupted", "StoppedEarly",
           "simulate", "split_name", "ALGORITHMS", "communication_points"]

ALGORITHMS = ("gauss-seidel", "jacobi")
CLOCKS = ("exact", "summed")
CHUNK = 1000
"""Rows written to the output file at a time."""


@dataclass
class Component:
    """An FMU instance: `name` is how connections and records refer to it;
    `parameters` maps variable names to start values set before the run."""

    name: str
    fmu: Path | str
    parameters: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """`source` ("instance.output") feeds `target` ("instance.input")."""

    source: str
    target: str


class _Layout:
    """Row slots: every batch gets a contiguous slice, in creation order."""

    def __init__(self):
        self.slot: dict[str, int] = {}

    def claim(self, instance: str, names: list[str]) -> int:
        start = len(self.slot)
        for name in names:
            self.slot[f"{instance}.{name}"] = len(self.slot)
        return start


class _Run:
    """The state of one co-simulation: instances, transfers, the table."""

    def __init__(self, instances, components, connections, algorithm, inputs, record,
                 check_finite, times):
        self.instances, self.components = instances, components
        self.algorithm, self.times = algorithm, times
        self.sources = {c.target: c.source for c in connections}
        if algorithm == "jacobi":
            gets, sets = schedule.jacobi(instances, self.sources)
            self.batches = gets + sets
        else:
            self.batches = schedule.gauss_seidel(instances, self.sources)
        driven = inputs.names if inputs is not None else []
        self.driven_batches = schedule.group([("set", *split_name(n)) for n in driven], instances)
        handled = {f"{b.instance}.{v}" for b in self.batches + self.driven_batches
                   for v in b.variables}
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
                       + self.fixed_batches + self.extra_batches]
        self.row = np.zeros(len(self.layout.slot))
        self.record_slots = np.array([self.layout.slot[c] for c in self.columns], dtype=np.intp)
        self.inputs, self.check_finite = inputs, check_finite

    def make_transfers(self) -> None:
        """Build the ctypes transfers (after instantiation)."""
        starts = iter(self.starts)
        slot = self.layout.slot

        def transfer(b, **kw):
            inst = self.instances[b.instance]
            vrs = [inst.variables[v].valueReference for v in b.variables]
            cls = Get if b.kind == "get" else Set
            return cls(inst, b.kind, b.type, vrs, self.row, next(starts), **kw)

        ops = []
        for b in self.batches:
            if b.kind == "set":
                targets = [f"{b.instance}.{v}" for v in b.variables]
                ops.append(transfer(b, sources=[slot[self.sources[t]] for t in targets],
                                    labels=[(self.sources[t], t) for t in targets],
                                    check=self.check_finite))
            else:
                ops.append(transfer(b))
        self.ops = ops
        self.gets = [op for op in ops if isinstance(op, Get)]
        self.sets = [op for op in ops if isinstance(op, Set)]
        self.driven = []
        for b in self.driven_batches:
            op = transfer(b)
            values = np.column_stack([
                self.inputs.sample(f"{b.instance}.{v}", self.times, interpolate=b.type == "Real")
                for v in b.variables])
            self.driven.append((op, values))
        self.fixed = [transfer(b) for b in self.fixed_batches]
        self.extra = [transfer(b) for b in self.extra_batches]

    def drive(self, k: int) -> None:
        for op, values in self.driven:
            op.region[:] = values[k]
            op()

    def resolve(self) -> None:
        """Gauss-Seidel: all gets and sets in dependency order."""
        for op in self.ops:
            op()

    def sweep(self) -> None:
        """Jacobi: read every output, set every connected input from it."""
        for op in self.gets:
            op()
        for op in self.sets:
            op()

    def each(self, function: str, *args) -> None:
        for comp in self.components:
            self.instances[comp.name].call(function, *args)


def simulate(components: Sequence[Component], connections: Sequence[Connection],
             stop_time: float, step: float = 1e-3, start_time: float = 0.0, *,
             algorithm: str = "gauss-seidel", inputs: InputTable | None = None,
             record: Sequence[str] | None = None, output_file: Path | str | None = None,
             check_finite: bool = True, progress: Callable[[int], None] | None = None,
             clock: str = "exact", problems: Sequence[str] = ()) -> np.ndarray:
    """Co-simulate `components` coupled by `connections` with a fixed step.

    Records `record` (default: every input and output) at t_0 ... t_N.
    `progress(k)` is called now and then with the number of steps done.
    `problems` (found reading a system file) are reported with the checks.
    """
    if algorithm not in ALGORITHMS:
        raise CoSimulationError(f"unknown algorithm '{algorithm}' (choose from {', '.join(ALGORITHMS)})")
    if clock not in CLOCKS:
        raise CoSimulationError(f"unknown clock '{clock}' (choose from {', '.join(CLOCKS)})")
    n_steps = communication_points(start_time, stop_time, step)
    instances: dict[str, FmuInstance] = {}
    try:
        check_system(components, connections, instances, inputs, record, problems)
        if clock == "exact":
            times = start_time + np.arange(n_steps + 1) * step
        else:
            times = np.array(list(itertools.accumulate([float(start_time)] + [step] * n_steps)))
        run = _Run(instances, components, list(connections), algorithm, inputs,
                   list(record) if record is not None else None, check_finite, times)
        return _execute(run, components, start_time, stop_time, step, n_steps,
                        output_file, progress)
    finally:
        for inst in instances.values():
            inst.free()
        release(instances)


def _execute(run: _Run, components, start_time, stop_time, step, n_steps,
             output_file, progress) -> np.ndarray:
    columns = run.columns
    data = np.empty((n_steps + 1, len(columns) + 1))
    data[:, 0] = run.times
    writer = CsvWriter(output_file, ["time", *columns]) if output_file is not None else None
    state = {"done": 0, "written": 0, "now": start_time}

    def record(k: int) -> None:
        for op in run.extra:
            op()
        np.take(run.row, run.record_slots, out=data[k, 1:])
        state["done"] = k + 1
        if writer is not None and k + 1 - state["written"] >= CHUNK:
            writer.write(data[state["written"]:k + 1])
            state["written"] = k + 1

    def stop(note: str | None) -> np.ndarray:
        partial = _as_structured(data[:state["done"]], columns)
        if writer is not None:
            writer.write(data[state["written"]:state["done"]])
            if note is not None:
                last = data[state["done"] - 1, 0] if state["done"] else start_time
                writer.note(f"stopped after t = {last:.9g} s: {note}")
            writer.close()
        return partial

    interrupt = _Interrupt()
    callbacks = shared_callbacks(run.instances)
    try:
        with interrupt:
            for comp in components:
                inst = run.instances[comp.name]
                inst.instantiate(callbacks)
            run.make_transfers()
            run.each("fmi2SetupExperiment", 0, 0.0, start_time, 1, stop_time)
            for comp in components:
                for name, value in comp.parameters.items():
                    run.instances[comp.name].set_start(name, value)
            run.each("fmi2EnterInitializationMode")
            run.drive(0)
            _initialize(run)
            for op in run.fixed:
                op()
            record(0)
            do_step = [(inst, inst.raw("fmi2DoStep"), inst.fmu.component)
                       for inst in (run.instances[c.name] for c in components)]
            jacobi = run.algorithm == "jacobi"
            for k in range(1, n_steps + 1):
                now = run.times[k - 1]
                state["now"] = now
                for inst, func, component in do_step:
                    status = func(component, now, step, 1)
                    if status > 1:
                        raise FmuFailure(inst, "fmi2DoStep", status)
                state["now"] = run.times[k]
                if jacobi:
                    for op in run.gets:
                        op()
                    for op in run.sets:
                        op.transfer()
                    for op in run.sets:
                        op.send()
                    run.drive(k)
                    for op in run.gets:
                        op()
                else:
                    run.drive(k)
                    run.resolve()
                record(k)
                if interrupt.requested:
                    raise KeyboardInterrupt
                if progress is not None and k % 250 == 0:
                    progress(k)
            if progress is not None:
                progress(n_steps)
            run.each("fmi2Terminate")
    except FmuFailure as exc:
        inst, now = exc.instance, state["now"]
        message = (f"{inst.name}: {exc.function} at t = {now:.6g} s returned "
                   f"{status_name(exc.status)}. FMU log: {inst.messages()}")
        if exc.status == DISCARD:
            _terminate_quietly(run)
            raise StoppedEarly(f"stopped early: {message}", result=stop(message), time=now) from None
        if exc.status >= 4:
            inst.instantiated = False  # after fmi2Fatal the instance must not be freed
        raise CoSimulationError(message, result=stop(message), time=now) from None
    except NonFiniteValue as exc:
        message = f"{exc} at t = {state['now']:.6g} s"
        raise CoSimulationError(message, result=stop(message), time=state["now"]) from None
    except KeyboardInterrupt:
        message = f"interrupted at t = {state['now']:.6g} s"
        raise Interrupted(message, result=stop("interrupted"), time=state["now"]) from None
    except BaseException:
        stop("the master failed")
        raise
    return stop(None)


def _initialize(run: _Run) -> None:
    """Initialization mode and exit, resolving the connections around it."""
    if run.algorithm == "jacobi":  # ecos: n sweeps in initialization mode, one after
        for i in range(len(run.instances)):
            if i:
                for op in run.sets:
                    op.send()
            for op in run.gets:
                op()
            for op in run.sets:
                op.transfer()
        run.each("fmi2ExitInitializationMode")
        run.sweep()
        for op in run.gets:
            op()
    else:
        run.resolve()
        run.each("fmi2ExitInitializationMode")
        run.resolve()


def _terminate_quietly(run: _Run) -> None:
    """fmi2Terminate every instance after a discard, whatever it returns."""
    for inst in run.instances.values():
        if inst.instantiated:
            inst.raw("fmi2Terminate")(inst.fmu.component)


class _Interrupt:
    """While active (main thread only), Ctrl-C asks the run to stop after
    the current step instead of raising inside an FMU; a second Ctrl-C
    raises at once."""

    def __init__(self):
        self.requested = False
        self.previous = None

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


def _as_structured(data: np.ndarray, columns: list[str]) -> np.ndarray:
    dtype = np.dtype([("time", "f8")] + [(c, "f8") for c in columns])
    return np.ascontiguousarray(data).view(dtype).reshape(-1)

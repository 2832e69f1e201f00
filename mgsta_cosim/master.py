"""A fixed-step co-simulation master for FMI 2.0 co-simulation FMUs (fmpy).

It knows nothing about robots: give it components (FMU files with instance
names and parameter values) and connections `"a.y" -> "b.u"`, and it

- computes communication points as t_k = t0 + k*h (no drift, FMPy #887);
- at every t_k resolves all outputs and connected inputs in dependency
  order (Gauss-Seidel): an output declared as depending on inputs
  (ModelStructure/Outputs `dependencies`; absent = all inputs) is read only
  after those inputs were set, so direct feedthrough is exact within the
  step; an algebraic loop is reported with the variables on it;
- then steps every FMU from t_k to t_k + h;
- checks every fmi2 status: a failure raises CoSimulationError naming the
  instance, the FMI function, the time and the FMU's own log messages,
  with the rows completed so far attached.

`simulate` returns a NumPy structured array with a `time` field and one
field per recorded variable, named `instance.variable`.
"""
from __future__ import annotations

import ctypes
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2Real,
                       fmi2True, fmi2ValueReference)
from fmpy.fmi1 import calloc, free

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]


class CoSimulationError(RuntimeError):
    """A co-simulation could not be set up or stopped on an FMU failure.

    `result` holds the rows completed before the failure (or None), and
    `time` the communication point at which it happened.
    """

    def __init__(self, message: str, result=None, time: float | None = None):
        super().__init__(message)
        self.result = result
        self.time = time


@dataclass
class Component:
    """An FMU instance: `name` is how connections and records refer to it."""

    name: str
    fmu: Path | str
    parameters: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """`source` ("instance.output") feeds `target` ("instance.input")."""

    source: str
    target: str


def split_name(qualified: str) -> tuple[str, str]:
    """'robot.q[1]' -> ('robot', 'q[1]')."""
    instance, sep, variable = qualified.partition(".")
    if not sep or not variable:
        raise CoSimulationError(f"'{qualified}' is not of the form instance.variable")
    return instance, variable


class _Instance:
    """One loaded FMU: model description, fmpy wrapper and collected log."""

    def __init__(self, component: Component):
        self.name = component.name
        path = Path(component.fmu)
        if not path.is_file():
            raise CoSimulationError(f"{self.name}: FMU file not found: {path}")
        self.md = read_model_description(str(path))
        if self.md.coSimulation is None or self.md.fmiVersion != "2.0":
            raise CoSimulationError(f"{self.name}: {path.name} is not an FMI 2.0 co-simulation FMU")
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[str, str]] = []
        self.unzipdir = extract(str(path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=self.name)
        self.instantiated = False

    def variable(self, name: str, causalities: Iterable[str]):
        var = self.variables.get(name)
        if var is None:
            raise CoSimulationError(f"{self.name}: no variable '{name}' in {self.md.modelName}")
        if var.causality not in causalities:
            raise CoSimulationError(f"{self.name}.{name} has causality {var.causality}, "
                                    f"expected {' or '.join(causalities)}")
        return var

    def outputs(self):
        return [v for v in self.md.modelVariables if v.causality == "output"]

    def recorded(self):
        return [v for v in self.md.modelVariables if v.causality in ("input", "output")]

    def feedthrough(self, output) -> list:
        """Inputs the output depends on directly (all inputs if undeclared)."""
        for unknown in self.md.outputs:
            if unknown.variable is output:
                if unknown.dependencies is not None:
                    return [d for d in unknown.dependencies if d.causality == "input"]
                break
        return [v for v in self.md.modelVariables if v.causality == "input"]

    def messages(self) -> str:
        return "; ".join(f"[{s}] {m}" for s, m in self.log[-10:]) or "no log message"

    def set_start(self, name: str, value):
        var = self.variable(name, ("parameter", "input"))
        if var.type == "Real":
            self.fmu.setReal([var.valueReference], [float(value)])
        elif var.type in ("Integer", "Enumeration"):
            if float(value) != int(float(value)):
                raise CoSimulationError(f"{self.name}.{name} is an Integer, got {value!r}")
            self.fmu.setInteger([var.valueReference], [int(float(value))])
        elif var.type == "Boolean":
            self.fmu.setBoolean([var.valueReference], [bool(value)])
        else:
            raise CoSimulationError(f"{self.name}.{name}: type {var.type} is not supported")

    def free(self):
        try:
            if self.instantiated:
                self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.unzipdir, ignore_errors=True)


def _callbacks(instances: dict):
    """One set of FMI callbacks for all instances of a run: fmpy's native
    logger proxy (which formats the variadic message) keeps a single
    Python target, so messages are routed to instances by instance name."""
    def logger(env, instance_name, status, category, message):
        name = instance_name.decode("utf-8", "replace") if instance_name else ""
        text = message.decode("utf-8", "replace") if message else ""
        label = STATUS[status] if 0 <= status < len(STATUS) else str(status)
        if name in instances:
            instances[name].log.append((label, text))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(callbacks))
    except ImportError:  # pragma: no cover - fmpy without its logging extension
        pass
    return callbacks


class _Batch:
    """A get or set of several Real values of one instance, with ctypes
    buffers made once and NumPy views on them (no per-step allocation)."""

    def __init__(self, inst: _Instance, kind: str, vrs: Sequence[int], slots: Sequence[int],
                 targets: Sequence[int] = ()):
        self.inst, self.kind = inst, kind
        n = len(vrs)
        self.n = n
        self.vr = (fmi2ValueReference * n)(*vrs)
        self.values = (fmi2Real * n)()
        self.view = np.ctypeslib.as_array(self.values)
        self.slots = np.asarray(slots, dtype=np.intp)      # where values come from / go to
        self.targets = np.asarray(targets, dtype=np.intp)  # set: the inputs' own record slots


def _schedule(instances: dict, connections: Sequence[Connection], slot_of: dict):
    """Order gets of outputs and sets of connected inputs so that every
    direct-feedthrough output is read after its inputs were set."""
    sources = {}
    for c in connections:
        if c.target in sources:
            raise CoSimulationError(f"input {c.target} is fed twice "
                                    f"({sources[c.target]} and {c.source})")
        sources[c.target] = c.source
    nodes = {}  # key -> (kind, instance name, variable)
    deps: dict = {}
    for inst in instances.values():
        for out in inst.outputs():
            key = ("get", inst.name, out.name)
            nodes[key] = out
            deps[key] = {("set", inst.name, i.name) for i in inst.feedthrough(out)
                         if f"{inst.name}.{i.name}" in sources}
    for target, source in sources.items():
        key = ("set", *split_name(target))
        nodes[key] = instances[key[1]].variables[key[2]]
        deps[key] = {("get", *split_name(source))}
    order = []
    done: set = set()
    pending = dict(deps)
    while pending:
        ready = [k for k, d in pending.items() if d <= done]
        if not ready:
            loop = sorted(f"{i}.{v}" for _, i, v in pending)
            raise CoSimulationError("algebraic loop of direct feedthrough, cannot be ordered: "
                                    + ", ".join(loop))
        for kind in ("get", "set"):
            for inst_name in instances:
                keys = [k for k in ready if k[0] == kind and k[1] == inst_name]
                if not keys:
                    continue
                inst = instances[inst_name]
                vrs = [nodes[k].valueReference for k in keys]
                own = [slot_of[f"{inst_name}.{k[2]}"] for k in keys]
                if kind == "get":
                    order.append(_Batch(inst, kind, vrs, own))
                else:
                    slots = [slot_of[sources[f"{inst_name}.{k[2]}"]] for k in keys]
                    order.append(_Batch(inst, kind, vrs, slots, own))
        for k in ready:
            done.add(k)
            del pending[k]
    return order, sources


def _check_connections(instances: dict, connections: Sequence[Connection]):
    for c in connections:
        for qualified, causality in ((c.source, "output"), (c.target, "input")):
            inst_name, var_name = split_name(qualified)
            if inst_name not in instances:
                raise CoSimulationError(f"connection {c.source} -> {c.target}: "
                                        f"unknown instance '{inst_name}'")
            var = instances[inst_name].variable(var_name, (causality,))
            if var.type != "Real":
                raise CoSimulationError(f"connection {c.source} -> {c.target}: only Real "
                                        f"connections are supported, {qualified} is {var.type}")


def communication_points(start_time: float, stop_time: float, step: float) -> int:
    """Number of whole steps of `step` in [start_time, stop_time]."""
    if not (step > 0 and math.isfinite(step)):
        raise CoSimulationError(f"communication step must be a positive number, got {step!r}")
    span = stop_time - start_time
    if not (span > 0 and math.isfinite(span)):
        raise CoSimulationError(f"stop time {stop_time!r} must be after start time {start_time!r}")
    n = math.floor(span / step + 1e-9)
    if n < 1:
        raise CoSimulationError(f"step {step} is longer than the simulated span {span}")
    return n


def simulate(components: Sequence[Component], connections: Sequence[Connection],
             stop_time: float, step: float = 1e-3, start_time: float = 0.0,
             progress: Callable[[int], None] | None = None) -> np.ndarray:
    """Co-simulate `components` coupled by `connections` with a fixed step.

    Records every input and output of every component at t_0 ... t_N.
    `progress(k)` is called now and then with the number of steps done.
    Raises CoSimulationError (with `.result`, the rows done) on failure.
    """
    n_steps = communication_points(start_time, stop_time, step)
    names = [c.name for c in components]
    if len(set(names)) != len(names):
        raise CoSimulationError(f"instance names must be unique, got {names}")
    instances: dict[str, _Instance] = {}
    try:
        for comp in components:
            instances[comp.name] = _Instance(comp)
        _check_connections(instances, connections)
        for comp in components:
            for name in comp.parameters:
                instances[comp.name].variable(name, ("parameter", "input"))
        columns = [f"{i.name}.{v.name}" for i in instances.values() for v in i.recorded()]
        slot_of = {name: k for k, name in enumerate(columns)}
        schedule, sources = _schedule(instances, connections, slot_of)
        row = np.zeros(len(columns))
        data = np.full((n_steps + 1, len(columns) + 1), np.nan)
        rows_done = 0
        now, where = start_time, ("", "fmi2Instantiate")
        callbacks = _callbacks(instances)
        try:
            for comp in components:
                inst = instances[comp.name]
                where = (inst.name, "fmi2Instantiate")
                inst.fmu.instantiate(callbacks=callbacks)
                inst.instantiated = True
                where = (inst.name, "fmi2SetupExperiment")
                inst.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
                for name, value in comp.parameters.items():
                    where = (inst.name, f"set {name}")
                    inst.set_start(name, value)
                where = (inst.name, "fmi2EnterInitializationMode")
                inst.fmu.enterInitializationMode()
                where = (inst.name, "fmi2ExitInitializationMode")
                inst.fmu.exitInitializationMode()
            # unconnected inputs keep their (start or set) values: read once
            for inst in instances.values():
                fixed = [v for v in inst.recorded()
                         if v.causality == "input" and f"{inst.name}.{v.name}" not in sources]
                if fixed:
                    where = (inst.name, "fmi2GetReal")
                    row[[slot_of[f"{inst.name}.{v.name}"] for v in fixed]] = \
                        inst.fmu.getReal([v.valueReference for v in fixed])
            steppers = [(inst, inst.fmu) for inst in instances.values()]
            for k in range(n_steps + 1):
                now = start_time + k * step
                for batch in schedule:
                    fmu = batch.inst.fmu
                    if batch.kind == "get":
                        where = (batch.inst.name, "fmi2GetReal")
                        fmu.fmi2GetReal(fmu.component, batch.vr, batch.n, batch.values)
                        row[batch.slots] = batch.view
                    else:
                        where = (batch.inst.name, "fmi2SetReal")
                        batch.view[:] = row[batch.slots]
                        row[batch.targets] = batch.view
                        fmu.fmi2SetReal(fmu.component, batch.vr, batch.n, batch.values)
                data[k, 0] = now
                data[k, 1:] = row
                rows_done = k + 1
                if k == n_steps:
                    break
                for inst, fmu in steppers:
                    where = (inst.name, "fmi2DoStep")
                    fmu.fmi2DoStep(fmu.component, now, step, fmi2True)
                if progress is not None and k % 250 == 0:
                    progress(k)
            if progress is not None:
                progress(n_steps)
            for inst in instances.values():
                where = (inst.name, "fmi2Terminate")
                inst.fmu.terminate()
        except KeyboardInterrupt as exc:
            raise CoSimulationError(f"interrupted at t = {now:.6g} s",
                                    result=_as_structured(data[:rows_done], columns),
                                    time=now) from exc
        except Exception as exc:
            inst_name, function = where
            inst = instances.get(inst_name)
            status = f"{exc}" if not isinstance(exc, FMICallException) else \
                f"returned {STATUS[exc.status] if exc.status < len(STATUS) else exc.status}"
            log = f" FMU log: {inst.messages()}" if inst is not None else ""
            partial = _as_structured(data[:rows_done], columns)
            raise CoSimulationError(f"{inst_name}: {function} at t = {now:.6g} s {status}.{log}",
                                    result=partial, time=now) from exc
        return _as_structured(data, columns)
    finally:
        for inst in instances.values():
            inst.free()


def _as_structured(data: np.ndarray, columns: list[str]) -> np.ndarray:
    dtype = np.dtype([("time", "f8")] + [(c, "f8") for c in columns])
    return np.ascontiguousarray(data).view(dtype).reshape(-1)


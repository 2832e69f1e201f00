"""Drive one FMU instance call by call through fmpy (no master): the tests
of the native controller set inputs, read outputs, step and save states
with it, and see every call's fmi2 status and the FMU's log messages."""
from __future__ import annotations

import ctypes
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException, calloc, free
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]
INPUTS = [f"{v}[{i}]" for v in ("q", "dq", "qd", "dqd") for i in (1, 2, 3)]
OUTPUT_VECTORS = {"nu": 4, "u": 3, "s": 3, "v": 3}
OUTPUTS = [f"{v}[{i}]" for v, n in OUTPUT_VECTORS.items() for i in range(1, n + 1)]


_DRIVEN: dict[str, "Driven"] = {}
"""Open instances by instance name: where their log messages go."""


def _route(env, instance_name, status, category, message):
    driven = _DRIVEN.get(instance_name.decode("utf-8", "replace") if instance_name else "")
    if driven is not None:
        driven.log.append((STATUS[status], message.decode("utf-8", "replace") if message else ""))


# fmpy's logger proxy keeps one process-wide Python target: a module-level
# one that outlives every instance (a per-instance target would be freed
# with its instance while the proxy still points at it).
_LOGGER = fmi2CallbackLoggerTYPE(_route)


class Logged:
    """The calls' statuses and the log messages of a driven instance (its
    `log`: (status name, message) pairs)."""

    log: list[tuple[str, str]]

    def status_of(self, call, *args) -> str:
        """Run `call` (a bound FMU2Slave or FMU3Slave method) and return its status name."""
        try:
            call(*args)
        except FMICallException as exc:
            return STATUS[exc.status]
        return "ok"

    def errors(self) -> list[str]:
        """The messages logged with status error."""
        return [text for status, text in self.log if status == "error"]


class Driven(Logged):
    """An instantiated FMU; `initialize()` brings it to step mode."""

    def __init__(self, fmu, name: str = "controller"):
        self.name = name
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.unzipdir = extract(str(fmu))
        self.log: list[tuple[str, str]] = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _LOGGER
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(self.callbacks))
        _DRIVEN[name] = self
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(callbacks=self.callbacks)

    def initialize(self, **values) -> "Driven":
        """Set the start `values` (name -> value; an Integer variable, by its
        type in the modelDescription, through fmi2SetInteger) and go
        through initialization to step mode."""
        self.slave.setupExperiment(startTime=0.0)
        for name, value in values.items():
            if self.types[name] == "Integer":
                self.set_integer([name], [value])
            else:
                self.set([name], [value])
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        return self

    def set(self, names, values) -> None:
        self.slave.setReal([self.vr[n] for n in names], [float(x) for x in values])

    def get(self, names) -> np.ndarray:
        return np.array(self.slave.getReal([self.vr[n] for n in names]))

    def set_integer(self, names, values) -> None:
        self.slave.setInteger([self.vr[n] for n in names], [int(x) for x in values])

    def get_integer(self, names) -> list[int]:
        return list(self.slave.getInteger([self.vr[n] for n in names]))

    def step(self, k: int, h: float) -> None:
        """Step from t_k = k h (time as k h, never summed)."""
        self.slave.doStep(k * h, h)

    def close(self) -> None:
        self.slave.freeInstance()
        if _DRIVEN.get(self.name) is self:
            del _DRIVEN[self.name]
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def interface(md) -> list[tuple]:
    """Each variable of modelDescription `md` (fmpy's) as (name, value
    reference, type, causality, variability, initial, start, description),
    to compare two FMUs' interfaces."""
    return [(v.name, v.valueReference, v.type, v.causality, v.variability, v.initial,
             v.start, v.description) for v in md.modelVariables]


def structure(unknowns) -> list[tuple]:
    """ModelStructure `unknowns` (fmpy's outputs or initialUnknowns) as
    (name, names it depends on, None for "all")."""
    return [(u.variable.name, None if u.dependencies is None else [d.name for d in u.dependencies])
            for u in unknowns]


def drive(fmu, inputs: np.ndarray, h: float, parameters: dict | None = None,
          names: list[str] = OUTPUTS, strict: bool = False) -> np.ndarray:
    """Outputs `names` (default OUTPUTS) at t_0..t_N of `fmu` fed row k of
    `inputs` (INPUTS order) at t_k, stepped by h in between; `strict`:
    assert that no step logged an error."""
    fmu = Driven(fmu).initialize(**(parameters or {}))
    rows = []
    try:
        for k, row in enumerate(inputs):
            fmu.set(INPUTS, row)
            rows.append(fmu.get(names))
            if k < len(inputs) - 1:
                fmu.step(k, h)
                assert not (strict and fmu.errors()), fmu.log
    finally:
        fmu.close()
    return np.array(rows)


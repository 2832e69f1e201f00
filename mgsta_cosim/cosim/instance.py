"""One FMI 2.0 co-simulation FMU instance as the master uses it.

It holds the model description, the fmpy wrapper, the FMU's raw fmi2
functions (called without fmpy's per-call Python wrapper; the master checks
the returned status itself) and the FMU's own log messages.
"""
from __future__ import annotations

import ctypes
import shutil
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (FMU2Slave, printLogMessage, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       fmi2Integer, fmi2Real, fmi2String, fmi2ValueReference)

from .status import Status, failed, status_name

__all__ = ["FmuInstance", "FmuFailure", "TYPES", "SETTABLE", "value_type", "shared_callbacks",
           "release"]

TYPES = ("Real", "Integer", "Boolean")
"""Variable types the master connects and records."""
SETTABLE = ("parameter", "input")
"""Causalities whose value may be set before the run (start values)."""


def value_type(var) -> str:
    """The variable's type as connected and recorded (Enumeration = Integer).

    Parameters: var, an fmpy ScalarVariable.
    Returns: "Real", "Integer", "Boolean" or "String".
    """
    return "Integer" if var.type == "Enumeration" else var.type


CTYPES = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}
CONVERT = {"Real": float, "Integer": int, "Boolean": int}


class FmuFailure(Exception):
    """An fmi2 call (`function`) of `instance` returned `status`, worse
    than fmi2Warning."""

    def __init__(self, instance: "FmuInstance", function: str, status: int):
        super().__init__(f"{function} returned {status_name(status)}")
        self.instance, self.function, self.status = instance, function, status


_LOGGING: dict[str, "FmuInstance"] = {}
"""Instances whose log messages the master collects, by instance name."""


def _route(env, instance_name, status, category, message):
    name = instance_name.decode("utf-8", "replace") if instance_name else ""
    inst = _LOGGING.get(name)
    if inst is None:  # not one of ours: what fmpy does by default
        printLogMessage(env, instance_name, status, category, message)
        return
    text = message.decode("utf-8", "replace") if message else ""
    inst.log.append((status_name(status), text))


_ROUTE = fmi2CallbackLoggerTYPE(_route)  # module-level: it must outlive every FMU


def shared_callbacks(instances: dict) -> fmi2CallbackFunctions:
    """FMI callbacks for the instances of a run. fmpy's native logger proxy
    (which formats the variadic message) keeps a single, process-wide Python
    target, so that target is one module-level function that routes the
    messages to the instances by instance name (`release` ends that).

    Parameters: instances, instance name -> FmuInstance.
    Returns: the fmi2CallbackFunctions to pass to fmi2Instantiate.
    """
    _LOGGING.update(instances)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _ROUTE
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(callbacks))
    except ImportError:  # pragma: no cover - fmpy without its logging extension
        pass
    return callbacks


def release(instances: dict) -> None:
    """Stop collecting the log messages of these instances.

    Parameters: instances, instance name -> FmuInstance.
    """
    for name, inst in instances.items():
        if _LOGGING.get(name) is inst:
            del _LOGGING[name]


class FmuInstance:
    """A loaded (not yet instantiated) FMU from file `fmu`, named `name` in
    the system."""

    def __init__(self, name: str, fmu: Path | str):
        self.name = name
        self.path = Path(fmu)
        self.md = read_model_description(str(self.path))
        if self.md.coSimulation is None or self.md.fmiVersion != "2.0":
            raise ValueError(f"{name}: {self.path.name} is not an FMI 2.0 co-simulation FMU")
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[str, str]] = []
        self.unzipdir = extract(str(self.path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.instantiated = False

    def messages(self) -> str:
        """The FMU's last log messages, for error reports."""
        return "; ".join(f"[{s}] {m}" for s, m in self.log[-10:]) or "no log message"

    def raw(self, function: str):
        """The FMU's ctypes function `function` (argtypes set by fmpy)."""
        return getattr(self.fmu.dll, function)

    def call(self, function: str, *args) -> None:
        """Call fmi2 `function` on this instance with `args` after the
        component; raise FmuFailure on a bad status."""
        status = self.raw(function)(self.fmu.component, *args)
        if failed(status):
            raise FmuFailure(self, function, status)

    def of(self, *causalities: str) -> list:
        """The model variables whose causality is one of `causalities`."""
        return [v for v in self.md.modelVariables if v.causality in causalities]

    def feedthrough(self, output) -> list:
        """Inputs the output depends on directly (all inputs if undeclared)."""
        for unknown in self.md.outputs:
            if unknown.variable is output:
                if unknown.dependencies is not None:
                    return [d for d in unknown.dependencies if d.causality == "input"]
                break
        return self.of("input")

    def instantiate(self, callbacks) -> None:
        """fmi2Instantiate as co-simulation with `callbacks` (shared_callbacks)."""
        fmu = self.fmu
        fmu.callbacks = callbacks
        fmu.component = self.raw("fmi2Instantiate")(
            self.name.encode(), 1, self.md.guid.encode(),
            Path(self.unzipdir, "resources").as_uri().encode(),
            ctypes.byref(callbacks), 0, 0)
        if not fmu.component:
            raise FmuFailure(self, "fmi2Instantiate", Status.ERROR)
        self.instantiated = True

    def set_start(self, name: str, value) -> None:
        """Set the start value of variable `name` (a parameter or input) to
        `value`, converted to its type (checked against it beforehand)."""
        var = self.variables[name]
        vr = (fmi2ValueReference * 1)(var.valueReference)
        kind = value_type(var)
        if kind == "String":
            buf = (fmi2String * 1)(str(value).encode())
        else:
            buf = (CTYPES[kind] * 1)(CONVERT[kind](value))
        status = self.raw(f"fmi2Set{kind}")(self.fmu.component, vr, 1, buf)
        if failed(status):
            raise FmuFailure(self, f"set {name}", status)

    def free(self) -> None:
        """fmi2FreeInstance (if instantiated) and remove the unpacked folder."""
        try:
            if self.instantiated:
                self.instantiated = False
                self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.unzipdir, ignore_errors=True)

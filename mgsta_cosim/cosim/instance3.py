"""What is FMI 3.0 about a co-simulation FMU instance (the rest is `instance`).

The master handles the element variables of an FMI 3.0 FMU: a scalar is
itself, an array variable `q` of shape (3,) is `q[1]`, `q[2]`, `q[3]`
(1-based; a 2-D array `A` of shape (m, n) is `A[1,1]` ... `A[m,n]`,
row-major), each an `Element` with the array's value reference, its
position in the array and the master's type: Float64 -> "Real", Int32 ->
"Integer", Boolean -> "Boolean". Another FMI 3 type (Float32, Int8 ...
UInt64, String, Binary, Clock; an Enumeration is an "Int64") keeps its
FMI 3 name, so the master's checks refuse it in one line where it is
connected, recorded, driven or set; unused, it is ignored.

`Fmi3Methods` are the FMI 3.0 instance's calls (instantiation with
fmi3InstantiateCoSimulation, eventModeUsed and earlyReturnAllowed false;
initialization; fmi3DoStep with its terminateSimulation and earlyReturn;
start values of array elements): FMI 3 has no partial set of an array, so
the instance holds the current values of its settable arrays (`Held`),
and setting an element sets the whole array with the others as held.
"""
from __future__ import annotations

import ctypes
import weakref
from dataclasses import dataclass
from itertools import product
from pathlib import Path

import numpy as np
from fmpy.fmi3 import (fmi3Boolean, fmi3Float64, fmi3Int32, fmi3IntermediateUpdateCallback,
                       fmi3LogMessageCallback, fmi3ValueReference)

from .status import FmuFailure, Status, status_name

__all__ = ["Element", "MASTER_TYPES", "C_TYPES", "flatten", "flat_variables", "Held",
           "Fmi3Methods", "element_name"]

MASTER_TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean",
                "Enumeration": "Int64"}
"""FMI 3 type -> the master's type name (any other FMI 3 type keeps its own)."""
C_TYPES = {"Real": fmi3Float64, "Integer": fmi3Int32, "Boolean": fmi3Boolean}
"""The master's type -> the FMI 3 C type of its values (fmi3Boolean: a 1-byte C bool)."""
FMI3_NAMES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
"""The master's type -> the FMI 3 type in the function names (fmi3GetFloat64)."""


@dataclass(eq=False)
class Element:
    """One element of an FMI 3.0 variable as the master handles it.

    Attributes
    ----------
    name : the flat name (see `element_name`)
    type : the master's type (see MASTER_TYPES)
    array : the fmpy ModelVariable it belongs to
    index : its position in the array, row-major, 0-based (0 for a scalar)
    size : the number of elements of the array (1 for a scalar)
    start : its start value as text, or None
    """

    name: str
    type: str
    array: object
    index: int
    size: int
    start: str | None

    @property
    def valueReference(self) -> int:  # noqa: N802 - fmpy's spelling, read alike
        """The array variable's value reference."""
        return self.array.valueReference

    def __getattr__(self, attribute):
        """causality, variability, initial, description, unit, declaredType: the array's."""
        if attribute in ("causality", "variability", "initial", "description", "unit",
                         "declaredType", "shape"):
            return getattr(self.array, attribute)
        raise AttributeError(attribute)


def element_name(name: str, shape: tuple, position: tuple) -> str:
    """The flat name of the element at `position` (0-based) of variable `name` of `shape`.

    Parameters
    ----------
    name : the variable's name
    shape : its shape, () for a scalar
    position : the element's 0-based indices

    Returns
    -------
    `name` for a scalar, else name[i] or name[i,j] (1-based)
    """
    if not shape:
        return name
    return f"{name}[{','.join(str(i + 1) for i in position)}]"


def _starts(var, size: int) -> list:
    """The start values of the `size` elements of `var` as text (None each if it has none).

    Parameters
    ----------
    var : the fmpy ModelVariable
    size : its number of elements
    """
    if var.start is None:
        return [None] * size
    words = str(var.start).split()
    if len(words) == 1:
        return words * size
    return words if len(words) == size else [None] * size


def flatten(md) -> list[Element]:
    """The element variables of the FMI 3.0 model description `md`, in its order.

    Parameters
    ----------
    md : fmpy's ModelDescription of an FMI 3.0 FMU

    Returns
    -------
    the Element list
    """
    elements = []
    for var in md.modelVariables:
        shape = tuple(var.shape or ())
        size = int(np.prod(shape)) if shape else 1
        kind = MASTER_TYPES.get(var.type, var.type)
        starts = _starts(var, size)
        for index, position in enumerate(product(*(range(n) for n in shape))):
            elements.append(Element(element_name(var.name, shape, position), kind, var, index,
                                    size, starts[index]))
    return elements


_FLAT: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
"""FMI 3.0 ModelDescription -> its flatten()."""


def flat_variables(md) -> list:
    """The variables the master handles of model description `md`, by their flat names.

    Parameters
    ----------
    md : fmpy's ModelDescription (FMI 2.0: its ScalarVariables as they are)

    Returns
    -------
    the ScalarVariable or Element list
    """
    if md.fmiVersion == "2.0":
        return md.modelVariables
    if md not in _FLAT:
        _FLAT[md] = flatten(md)
    return _FLAT[md]


class Held:
    """The current values of an FMI 3.0 instance's settable (parameter and
    input) variables of one master type, each array contiguous in one C
    buffer: a set of any element sets its whole array from here.

    Parameters
    ----------
    elements : the instance's Element list
    type_ : the master's type ("Real", "Integer" or "Boolean")
    settable : the causalities held
    """

    def __init__(self, elements: list, type_: str, settable: tuple):
        arrays: dict = {}
        for e in elements:
            if e.type == type_ and e.causality in settable:
                arrays.setdefault(e.valueReference, []).append(e)
        self.offset, at = {}, 0
        for vr, members in arrays.items():
            self.offset[vr] = at
            at += members[0].size
        self.buffer = (C_TYPES[type_] * max(at, 1))()
        self.values = np.ctypeslib.as_array(self.buffer)
        for members in arrays.values():
            for e in members:
                if e.start is not None:
                    self.values[self.offset[e.valueReference] + e.index] = _value(type_, e.start)

    def address(self, vr: int) -> int:
        """The address of the first value of the array of value reference `vr`."""
        return ctypes.addressof(self.buffer) + self.offset[vr] * ctypes.sizeof(self.buffer._type_)


def _value(type_: str, text: str):
    """A start value written in a modelDescription as a number of the master's type `type_`.

    Parameters
    ----------
    type_ : "Real", "Integer" or "Boolean"
    text : the value as written
    """
    if type_ == "Boolean":
        return text.strip().lower() in ("true", "1")
    return int(text) if type_ == "Integer" else float(text)


class Fmi3Methods:
    """The FMI 3.0 calls of an FMU instance (mixed into instance.Fmu3Instance,
    which provides name, md, variables, unzipdir, fmu, log and raw)."""

    prefix = "fmi3"
    """The FMI functions' prefix."""
    set_types = ("Real", "Integer", "Boolean")
    """The types of the variables whose start values `set_start` sets (Float64, Int32, Boolean)."""

    def held(self, type_: str) -> Held:
        """The held values of the settable variables of the master's type `type_`."""
        if type_ not in self._held:
            self._held[type_] = Held(list(self.variables.values()), type_,
                                     ("parameter", "input"))
        return self._held[type_]

    def instantiate(self, callbacks) -> None:
        """fmi3InstantiateCoSimulation (not visible, no logging asked, no event mode,
        no early return) with a logger that keeps the messages in `log`.

        Parameters
        ----------
        callbacks : unused (FMI 2.0's callbacks; FMI 3 passes the logger itself)
        """
        self._held, self.stop_at = {}, None

        def logged(env, status, category, message):
            """The FMI 3 logger: keep the message in `log`.

            Parameters
            ----------
            env : the instance environment (unused)
            status : the message's fmi3Status
            category : its category (unused)
            message : its text, bytes
            """
            text = message.decode("utf-8", "replace") if message else ""
            self.log.append((status_name(status), text))

        self._logger = fmi3LogMessageCallback(logged)  # kept alive while instantiated
        self.fmu.component = self.raw("fmi3InstantiateCoSimulation")(
            self.name.encode(), self.md.guid.encode(),
            (str(Path(self.unzipdir, "resources")) + "/").encode(), False, False, False, False,
            None, 0, None, self._logger, fmi3IntermediateUpdateCallback())
        if not self.fmu.component:
            raise FmuFailure(self, "fmi3InstantiateCoSimulation", Status.ERROR)
        self._instantiated = self.used = True

    def setup_experiment(self, start: float, stop: float) -> None:
        """Keep the experiment's start and stop times (s) for `enter_initialization`.

        Parameters
        ----------
        start : t_0, s
        stop : the stop time, s
        """
        self._experiment = (start, stop)

    def enter_initialization(self) -> None:
        """fmi3EnterInitializationMode: no tolerance, the start and stop times."""
        start, stop = self._experiment
        self.call("fmi3EnterInitializationMode", False, 0.0, start, True, stop)

    def set_start(self, name: str, value) -> None:
        """Set the start value of element `name` (checked against its type beforehand):
        its whole array, the other elements as held.

        Parameters
        ----------
        name : an element of a parameter or input
        value : its start value
        """
        var = self.variables[name]
        held = self.held(var.type)
        held.values[held.offset[var.valueReference] + var.index] = (
            bool(value) if var.type == "Boolean" else value)
        vr = (fmi3ValueReference * 1)(var.valueReference)
        status = self.raw(f"fmi3Set{FMI3_NAMES[var.type]}")(
            self.fmu.component, vr, 1, ctypes.cast(held.address(var.valueReference),
                                                  ctypes.POINTER(C_TYPES[var.type])), var.size)
        if status > Status.WARNING:
            raise FmuFailure(self, f"set {name}", status)

    def stepper(self):
        """A doStep with FMI 2.0's arguments (component, t, h, noSetFMUStatePriorToCurrentPoint)
        returning its status as `step_result` says."""
        func = self.raw("fmi3DoStep")
        event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
        last = fmi3Float64()
        refs = [ctypes.byref(x) for x in (event, terminate, early, last)]

        def do_step(component, t, h, no_prior):
            """fmi3DoStep from t over h (s); returns `step_result`'s status.

            Parameters
            ----------
            component : the fmi3Instance
            t : the current communication point, s
            h : the step, s
            no_prior : noSetFMUStatePriorToCurrentPoint
            """
            last.value = t + h
            status = func(component, t, h, bool(no_prior), *refs)
            return self.step_result(status, terminate.value, early.value, last.value)

        return do_step

    def step_result(self, status: int, terminate: bool, early: bool, reached: float) -> int:
        """What a doStep returned, as the master reads an fmi2DoStep's status.

        terminateSimulation true: it asked to stop at `reached` (then fmi3Discard,
        `asked_to_stop` says where); an early return (not allowed) raises.

        Parameters
        ----------
        status : the fmi3Status
        terminate : its terminateSimulation
        early : its earlyReturn
        reached : its lastSuccessfulTime, s

        Returns
        -------
        the status (fmi3Discard if it asked to stop)

        Raises
        ------
        FmuFailure
            for an early return that was not allowed
        """
        if early and status <= Status.DISCARD:
            raise FmuFailure(self, "fmi3DoStep", status,
                             detail=f"returned early at t = {reached:.9g} s, which the master "
                                    f"does not allow (earlyReturnAllowed = false)")
        self.stop_at = reached if terminate and status <= Status.DISCARD else None
        return Status.DISCARD if self.stop_at is not None else status

    def asked_to_stop(self, t: float) -> float | None:
        """After a discarded doStep: the time it reached if it asked to stop
        (terminateSimulation, its lastSuccessfulTime), else None.

        Parameters
        ----------
        t : the discarded step's start, s (unused: the doStep said where it is)
        """
        return self.stop_at

"""Drive one FMI 3.0 FMU instance call by call through fmpy's FMU3Slave (no
master), by the element names of its FMI 2.0 twin (`q[2]`: element 2 of
the array q, contract item 3): the tests of the FMI 3.0 twins set inputs,
read outputs, step and save states with it, and see every call's status
and the FMU's log messages."""
from __future__ import annotations

import re
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from hosts.fmu_driver import STATUS, Logged

ELEMENT = re.compile(r"^([^\[]+)(?:\[(\d+)\])?$")


class Driven3(Logged):
    """An instantiated FMI 3.0 co-simulation FMU; `initialize()` brings it
    to Step Mode.

    Parameters
    ----------
    fmu : the FMU file
    name : the instance name
    instantiate : keyword arguments of FMU3Slave.instantiate (e.g.
        eventModeUsed); None: do not instantiate (call `instantiate`)
    """

    def __init__(self, fmu, name: str = "fmi3", instantiate: dict | None = None):
        self.md = read_model_description(str(fmu))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.unzipdir = extract(str(fmu))
        self.log: list[tuple[str, str]] = []
        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        if instantiate is not None:
            self.instantiate(**instantiate)

    def instantiate(self, **options) -> None:
        """fmi3InstantiateCoSimulation with this driver's logger.

        Parameters
        ----------
        options : FMU3Slave.instantiate's keyword arguments
        """
        self.slave.instantiate(logMessage=self._logged, **options)

    def _logged(self, environment, status, category, message) -> None:
        """The FMU's logMessage callback: keep (status name, message) in `log`."""
        self.log.append((STATUS[status], message.decode("utf-8", "replace") if message else ""))

    def size(self, name: str) -> int:
        """The number of values of FMI 3.0 variable `name` (1 for a scalar)."""
        return int(np.prod([int(d.start) for d in self.variables[name].dimensions] or [1]))

    def get(self, name: str) -> list:
        """The values of FMI 3.0 variable `name` (Float64 or Int32)."""
        var = self.variables[name]
        getter = self.slave.getInt32 if var.type == "Int32" else self.slave.getFloat64
        return getter([var.valueReference], self.size(name))

    def set(self, name: str, values) -> None:
        """Set FMI 3.0 variable `name` to `values` (all its elements).

        Parameters
        ----------
        name : the variable
        values : its values, as many as it holds
        """
        var = self.variables[name]
        if var.type == "Int32":
            self.slave.setInt32([var.valueReference], [int(x) for x in values])
        else:
            self.slave.setFloat64([var.valueReference], [float(x) for x in values])

    def set_elements(self, values: dict) -> None:
        """Set elements by their FMI 2.0 names (`q[2]`, `k1`): each array
        touched is set whole, its other elements at their present values.

        Parameters
        ----------
        values : element name -> value
        """
        arrays: dict[str, list] = {}
        for element, value in values.items():
            name, index = ELEMENT.match(element).groups()
            current = arrays.setdefault(name, list(self.get(name)))
            current[int(index) - 1 if index else 0] = value
        for name, current in arrays.items():
            self.set(name, current)

    def get_elements(self, elements: list[str]) -> np.ndarray:
        """The values of elements by their FMI 2.0 names, as floats."""
        arrays: dict[str, list] = {}
        out = []
        for element in elements:
            name, index = ELEMENT.match(element).groups()
            if name not in arrays:
                arrays[name] = self.get(name)
            out.append(float(arrays[name][int(index) - 1 if index else 0]))
        return np.array(out)

    def initialize(self, **values) -> "Driven3":
        """Enter initialization at t = 0, set `values` (element name ->
        value, set_elements) and exit to Step Mode."""
        self.slave.enterInitializationMode(startTime=0.0)
        self.set_elements(values)
        self.slave.exitInitializationMode()
        return self

    def step(self, k: int, h: float) -> tuple:
        """fmi3DoStep from t_k = k h (time as k h, never summed); its
        (eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        return self.slave.doStep(k * h, h)

    def close(self) -> None:
        """Free the instance (if any), the library and its extracted folder."""
        if getattr(self.slave, "component", None):
            self.slave.freeInstance()
        else:
            self.slave.freeLibrary()
        shutil.rmtree(self.unzipdir, ignore_errors=True)

"""FMI glue shared by the project's pythonfmu slaves (no equations here).

Variables are NumPy vectors exposed as structured scalars `name[1..n]`
(1-based, variableNamingConvention="structured"). Setters validate and
refuse bad values: the old value is kept and the reason is logged with
status fmi2Error, which the FMU's status shim (status_shim.c) turns into
the call's fmi2Error. (Raising instead would make pythonfmu return
fmi2Fatal and destroy the instance.) Outputs are computed on demand from the
current inputs and state (cached until something is set or stepped), so
they are right even when read straight after initialization; a model
advances its state in `advance` (fmi2DoStep is here). Nothing non-finite
is handed out or kept, as in the native core (fmi2_core.c): reading an
output that is not finite is fmi2Error, and so is a step whose state or
outputs are not finite, which is undone (the instance stays at t); an
ArithmeticError of Python's floats (1/0, where C gives inf) is the same
fmi2Error, never an exception (pythonfmu's fmi2Fatal).

Each output declares the inputs it depends on directly (`depends_on`), and
`to_xml` writes them into ModelStructure/Outputs with the InitialUnknowns:
pythonfmu 0.7 writes neither (pythonfmu #131), which fails `fmpy
validate` and hides direct feedthrough from masters.

Every Real declares its unit (`unit`: one name of si_units.UNITS for the
vector, or one per element where they differ, e.g. q = (m, m, rad));
`to_xml` writes them with their UnitDefinitions, which pythonfmu 0.7
cannot. Every FMU has the paper's DefaultExperiment (0 to 10 s, 1 ms).
"""
from __future__ import annotations

import math
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

from si_units import unit_definitions


FMU_STATE = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True}
"""The CoSimulation flags every VectorSlave declares: its FMU state is whole."""


class VectorSlave(Fmi2Slave):
    """Base slave: register vectors, validate on set, lazy cached outputs."""

    default_experiment = DefaultExperiment(start_time=0, stop_time=10, step_size=0.001)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.data: dict[str, np.ndarray] = {}
        self._cache: dict[str, np.ndarray] | None = None
        self.initialized = False
        self.depends_on: dict[str, tuple] = {}  # output vector -> input vectors (feedthrough)
        self.units: dict[str, str] = {}  # Real variable name -> its unit
        self.output_elements: dict[str, tuple[str, int]] = {}  # label -> (vector, index)

    # --- registration -------------------------------------------------
    def _add(self, name, start, causality, variability, check, description, kind=Real, unit=None):
        """Register vector `name` as structured scalars name[1..n] (a scalar
        start: one variable `name`).

        Parameters
        ----------
        name : the vector's name
        start : its start value(s); its size sets n
        causality : the Fmi2Causality
        variability : the Fmi2Variability
        check : check(label, value) -> None or a reason, run by the setter; None: no check
        description : every element's description
        kind : Real or Integer, default Real
        unit : one unit name for every element, or one per element (Reals)
        """
        value = np.atleast_1d(np.asarray(start, float if kind is Real else int)).copy()
        vector = np.ndim(start) > 0
        self.data[name] = value
        for i in range(value.size):
            label = f"{name}[{i + 1}]" if vector else name
            self._unit(label, unit, i)
            self.register_variable(kind(
                label, causality=causality, variability=variability,
                description=description,
                getter=self._getter(name, i),
                setter=self._setter(name, i, label, check)))

    def _unit(self, label, unit, i):
        """Record the unit of Real `label`, element `i` of its vector.

        Parameters
        ----------
        label : the Real's name, e.g. "q[3]"
        unit : one name for every element, or a sequence of one per element; None: no unit
        i : the element's index in its vector, 0-based
        """
        if unit is not None:
            self.units[label] = unit if isinstance(unit, str) else unit[i]

    def parameter(self, name, start, check, description, kind=Real, unit=None):
        """Register the fixed parameter vector `name`, validated by `check` on set.

        Parameters
        ----------
        name, start, check, description, kind, unit : as in `_add`
        """
        self._add(name, start, Fmi2Causality.parameter, Fmi2Variability.fixed,
                  check, description, kind, unit)

    def input(self, name, start, description, unit):
        """Register the continuous input vector `name`; a non-finite value is refused.

        Parameters
        ----------
        name, start, description, unit : as in `_add`
        """
        self._add(name, start, Fmi2Causality.input, Fmi2Variability.continuous,
                  _finite_input, description, unit=unit)

    def output(self, name, size, description, unit, depends_on=()):
        """Register output vector `name`[1..size].

        Parameters
        ----------
        name : the vector's name
        size : its number of elements
        description : every element's description
        unit : one unit name, or one per element
        depends_on : the input vectors it depends on directly (direct feedthrough)
        """
        self.depends_on[name] = tuple(depends_on)
        for i in range(size):
            label = f"{name}[{i + 1}]"
            self._unit(label, unit, i)
            self.output_elements[label] = (name, i)
            self.register_variable(Real(
                label, causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous, description=description,
                getter=self._output_getter(name, i, label)))

    def to_xml(self, model_options=None):
        """pythonfmu's modelDescription with the units (see `add_units`) and
        ModelStructure rewritten from the declared feedthrough: Outputs with
        `dependencies` (1-based indices of the inputs) and InitialUnknowns.
        Every VectorSlave declares canGetAndSetFMUstate and
        canSerializeFMUstate (`FMU_STATE`): `_get_fmu_state` saves all of
        it, the variables and the model's `internal_state`.

        Parameters
        ----------
        model_options : pythonfmu's CoSimulation options (the build's)
        """
        root = super().to_xml({**(model_options or {}), **FMU_STATE})
        self.add_units(root)
        indices: dict[str, list[int]] = {}
        outputs = []
        for index, var in enumerate(root.find("ModelVariables"), start=1):
            vector = var.get("name").split("[", 1)[0]
            if var.get("causality") == "input":
                indices.setdefault(vector, []).append(index)
            elif var.get("causality") == "output":
                outputs.append((index, vector))
        old = root.find("ModelStructure")
        position = list(root).index(old)
        root.remove(old)
        structure = Element("ModelStructure")
        root.insert(position, structure)
        out_node = SubElement(structure, "Outputs")
        init_node = SubElement(structure, "InitialUnknowns")
        for index, vector in outputs:
            deps = sorted(i for name in self.depends_on[vector] for i in indices[name])
            SubElement(out_node, "Unknown", index=str(index), dependencies=" ".join(map(str, deps)))
            SubElement(init_node, "Unknown", index=str(index))
        return root

    def add_units(self, root):
        """Give every Real of the modelDescription `root` its unit attribute
        and insert the UnitDefinitions of the units used after CoSimulation;
        a Real without a unit is a build error (ValueError)."""
        used = {}
        for var in root.find("ModelVariables"):
            real = var.find("Real")
            if real is None:
                continue
            if var.get("name") not in self.units:
                raise ValueError(f"{self.modelName}: Real {var.get('name')} declares no unit")
            real.set("unit", self.units[var.get("name")])
            used.setdefault(real.get("unit"))
        position = list(root).index(root.find("CoSimulation")) + 1
        root.insert(position, unit_definitions(used))

    # --- access ---------------------------------------------------------
    def _getter(self, name, i):
        """The getter of element `i` of vector `name`.

        Parameters
        ----------
        name : the vector's name
        i : the element's index, 0-based
        """
        return lambda: self.data[name][i]

    def _setter(self, name, i, label, check):
        """The setter of element `i` of vector `name`: refuses (`fail`) a value `check` rejects.

        Parameters
        ----------
        name : the vector's name
        i : the element's index, 0-based
        label : the variable's name, for the reason
        check : check(label, value) -> None or a reason; None: no check
        """
        def set_value(value):
            reason = check(label, value) if check is not None else None
            if reason is not None:
                self.fail(reason)
                return
            self.data[name][i] = value
            self.changed(name)
        return set_value

    def _output_getter(self, name, i, label):
        """The getter of output element `i` of vector `name`, from the cached outputs.

        An ArithmeticError or a value that is not finite fails the call (`fail`,
        fmi2Error); an ArithmeticError reads as NaN.

        Parameters
        ----------
        name : the vector's name
        i : the element's index, 0-based
        label : the variable's name, for the reason
        """
        def get_value():
            try:
                value = self.current()[name][i]
            except ArithmeticError as exc:
                self.fail(f"fmi2GetReal: output {label} cannot be computed for the present "
                          f"inputs and state ({exc})")
                return math.nan
            if not math.isfinite(value):
                self.fail(f"fmi2GetReal: output {label} = {value:g} is not finite for the "
                          "present inputs and state")
            return value
        return get_value

    def current(self) -> dict[str, np.ndarray]:
        """The outputs for the present inputs and state (cached)."""
        if self._cache is None:
            self._cache = self.outputs()
        return self._cache

    def not_finite(self) -> str | None:
        """The first output (in the order of the value references), then
        internal state value, that is not finite, as "name = value"; None
        if all are finite."""
        out = self.current()
        for label, (name, i) in self.output_elements.items():
            if not math.isfinite(out[name][i]):
                return f"{label} = {out[name][i]:g}"
        for key, values in self.internal_state().items():
            if values is None:
                continue
            for value in np.ravel(np.asarray(values, float)):
                if not math.isfinite(value):
                    return f"{key} = {value:g}"
        return None

    def changed(self, name: str):
        """Called after `name` was set; invalidates the output cache."""
        self._cache = None

    def fail(self, reason: str):
        """Log `reason` with status fmi2Error: the current FMI call fails."""
        self.log(reason, Fmi2Status.error)

    def value(self, name: str) -> float:
        return float(self.data[name][0])

    # --- to be provided by each model ---------------------------------
    def outputs(self) -> dict[str, np.ndarray]:
        """Every output vector, computed from the current inputs and state."""
        raise NotImplementedError

    def advance(self, t: float, h: float) -> bool:
        """Advance the model's state from t over h; False (after `fail`) if it cannot.

        Parameters
        ----------
        t : the step's start time, s
        h : the step, s
        """
        raise NotImplementedError

    def do_step(self, current_time, step_size):
        """fmi2DoStep: `advance`; the outputs are those of the new state.

        A step that fails, raises an ArithmeticError or gives a state or outputs
        that are not finite is refused (the reason logged) and undone: `advance`
        assigns new state objects, never changes them in place, so restoring the
        attributes keeps the state at t.

        Parameters
        ----------
        current_time : the step's start time t, s
        step_size : the step h, s
        """
        kept = dict(vars(self))
        try:
            advanced = self.advance(current_time, step_size)
            self._cache = None
            bad = self.not_finite() if advanced else None
            if bad is not None:
                bad += ", not finite"
        except ArithmeticError as exc:
            advanced, bad = False, f"an ArithmeticError ({exc})"
        if advanced and bad is None:
            return True
        if bad is not None:
            self.fail(f"fmi2DoStep: the step from t = {current_time:g} over h = {step_size:g} "
                      f"gives {bad}: refused, the state at t = {current_time:g} is kept")
        vars(self).clear()
        vars(self).update(kept)
        return False

    def internal_state(self) -> dict:
        """Model state that is no registered variable (e.g. an integrator),
        as JSON-able values; saved with the FMU state."""
        return {}

    def set_internal_state(self, state: dict):
        """Restore what `internal_state` returned."""

    # --- FMI life cycle -------------------------------------------------
    def exit_initialization_mode(self):
        self.initialized = True
        self._cache = None

    # --- FMU state (canGetAndSetFMUstate, canSerializeFMUstate) ---------
    # pythonfmu alone saves the registered variables through their getters
    # and restores them through the checking setters: no internal state.
    # These save every vector and the model's internal_state (a model whose
    # state lives in attributes must return it there, or its FMU state is
    # not whole: FMU_STATE declares it is).
    def _get_fmu_state(self):
        return {"data": {name: value.tolist() for name, value in self.data.items()},
                "initialized": self.initialized, "internal": self.internal_state()}

    def _set_fmu_state(self, state):
        self.initialized = state["initialized"]
        for name, values in state["data"].items():
            self.data[name][:] = values
            self.changed(name)
        self.set_internal_state(state["internal"])
        self._cache = None


def _finite_input(label, value):
    """None if the input's value is finite, else the reason.

    Parameters
    ----------
    label : the variable's name, for the reason
    value : the value set
    """
    return None if math.isfinite(value) else f"input {label} = {value!r} is not finite"


__all__ = ["VectorSlave", "Integer", "Real"]

"""What an FMI 2.0 or 3.0 FMU or an SSP 1.0 system holds, as plain data
(`mgsta-cosim info`; `describe_text` turns it into text).

Any FMI 2.0 or 3.0 FMU, co-simulation or Model Exchange, for any platform:
its identity (FMI version, model name, GUID or instantiationToken,
generation tool, description), the capabilities of each interface it has
(FMI 3.0's own flags for a 3.0 FMU), the platforms it has binaries for, its
DefaultExperiment, its units and each variable with causality,
variability, type (FMI 3.0: its FMI 3 type, Float64 ...), shape ([] for a
scalar; an FMI 3.0 array's element q[i] is what the master connects),
unit, start (of an array: one text per element) and description. An SSP: its components and
their FMU files, its connections, each parameter set with its values, its
DefaultExperiment, the problems the master would report, each
component's rate (1 unless its SSP annotation gives one), and optionally
each component's FMU described as above.

The files are read with the engine's checks (instance.read_archive,
ssp.open_ssp): a file that is not what it claims gives one line
(CoSimulationError), and an SSP's temporary folder is removed before
returning. Nothing is loaded or run.
"""
from __future__ import annotations

import warnings
from pathlib import Path

from .errors import CoSimulationError
from .instance import VERSIONS, read_archive, value_type
from .options import MAX_UNPACKED_SIZE
from .ssp import open_ssp

__all__ = ["describe_fmu", "describe_ssp", "describe", "CO_SIMULATION", "MODEL_EXCHANGE",
           "VARIABLE_FIELDS"]

COMMON = ("needsExecutionTool", "canBeInstantiatedOnlyOncePerProcess",
          "canNotUseMemoryManagementFunctions", "canGetAndSetFMUstate", "canSerializeFMUstate",
          "providesDirectionalDerivative")
CO_SIMULATION = ("canHandleVariableCommunicationStepSize", "canInterpolateInputs",
                 "maxOutputDerivativeOrder", "canRunAsynchronuously") + COMMON
"""The FMI 2.0 capability flags of a CoSimulation element."""
MODEL_EXCHANGE = ("completedIntegratorStepNotNeeded",) + COMMON
"""The FMI 2.0 capability flags of a ModelExchange element."""
COMMON3 = ("needsExecutionTool", "canBeInstantiatedOnlyOncePerProcess", "canGetAndSetFMUstate",
           "canSerializeFMUstate", "providesDirectionalDerivative", "providesAdjointDerivatives",
           "providesPerElementDependencies")
CO_SIMULATION3 = ("canHandleVariableCommunicationStepSize", "fixedInternalStepSize",
                  "maxOutputDerivativeOrder", "recommendedIntermediateInputSmoothness",
                  "providesIntermediateUpdate", "mightReturnEarlyFromDoStep",
                  "canReturnEarlyAfterIntermediateUpdate", "hasEventMode",
                  "providesEvaluateDiscreteStates") + COMMON3
"""The FMI 3.0 capability flags of a CoSimulation element."""
MODEL_EXCHANGE3 = COMMON3
"""The FMI 3.0 capability flags of a ModelExchange element (as fmpy reads them)."""
IDENTITY = ("fmiVersion", "modelName", "guid", "description", "generationTool",
            "generationDateAndTime", "author", "version", "copyright", "license",
            "variableNamingConvention")
EXPERIMENT = ("startTime", "stopTime", "stepSize", "tolerance")
BASE_UNITS = ("rad", "kg", "m", "s", "A", "K", "mol", "cd")
VARIABLE_FIELDS = ("name", "valueReference", "causality", "variability", "initial", "type",
                   "shape", "unit", "start", "description")
"""The keys of each variable of describe_fmu's "variables"."""


def _interface(element, flags) -> dict | None:
    """modelIdentifier and the capability `flags` of an fmpy interface (None if the FMU lacks it).

    Parameters
    ----------
    element : the fmpy interface element, or None
    flags : the capability flags' names
    """
    if element is None:
        return None
    return {"modelIdentifier": element.modelIdentifier,
            **{flag: _flag(element, flag) for flag in flags}}


def _flag(element, flag: str):
    """The capability `flag` of an fmpy interface `element`.

    fmpy keeps completedIntegratorStepNotNeeded as its negation.

    Parameters
    ----------
    element : the fmpy interface element
    flag : the capability's name
    """
    if flag == "completedIntegratorStepNotNeeded":
        return not element.needsCompletedIntegratorStep
    return getattr(element, flag)


def _platforms(names: list[str]) -> list[str]:
    """The platforms of the archive entry names `names`: binaries/<platform>/<file>."""
    found = {n.split("/")[1] for n in names
             if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[1]
             and not n.endswith("/")}
    return sorted(found)


def _experiment(md) -> dict | None:
    """The DefaultExperiment of the fmpy model description `md` (s; None
    for an attribute it lacks), or None if it has none."""
    experiment = md.defaultExperiment
    if experiment is None:
        return None
    return {key: None if getattr(experiment, key) is None else float(getattr(experiment, key))
            for key in EXPERIMENT}


def _unit(unit) -> dict:
    """The base-unit exponents (and factor/offset if not 1/0) of an fmpy Unit."""
    base = unit.baseUnit
    if base is None:
        return {}
    powers = {b: getattr(base, b) for b in BASE_UNITS if getattr(base, b)}
    if base.factor != 1:
        powers["factor"] = base.factor
    if base.offset != 0:
        powers["offset"] = base.offset
    return powers


def _variable(v, fmi3: bool) -> dict:
    """One fmpy variable as a dict of VARIABLE_FIELDS (start as written in
    the modelDescription, of an FMI 3.0 array one text per element; unit
    from its declared type if unset).

    Parameters
    ----------
    v : the fmpy ScalarVariable or ModelVariable
    fmi3 : whether it is an FMI 3.0 variable (its type: the FMI 3 type)
    """
    unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
    shape = list(v.shape or ()) if fmi3 else []
    start = str(v.start).split() if shape and v.start is not None else v.start
    return {"name": v.name, "valueReference": v.valueReference, "causality": v.causality,
            "variability": v.variability, "initial": v.initial,
            "type": v.type if fmi3 else value_type(v), "shape": shape, "unit": unit,
            "start": start, "description": v.description}


def describe_fmu(fmu: Path | str, limit: int = MAX_UNPACKED_SIZE) -> dict:
    """What the FMI 2.0 or 3.0 FMU file `fmu` declares (see the module's docstring).

    Parameters
    ----------
    fmu : the FMU's path
    limit : the largest declared uncompressed size of its archive, bytes

    Returns
    -------
    a JSON-able dict with "file", the IDENTITY fields, "coSimulation" and
    "modelExchange" (modelIdentifier and capability flags, or None),
    "platforms", "sources" (whether it ships sources/), "defaultExperiment"
    (or None), "units" (name -> base-unit exponents) and "variables" (dicts of
    VARIABLE_FIELDS)

    Raises
    ------
    CoSimulationError
        (one line naming the file) for a file that is no readable FMI 2.0 or 3.0 FMU
    """
    path = Path(fmu)
    if not path.is_file():
        raise CoSimulationError(f"{path}: file not found")
    try:
        md, names = read_archive(path, limit)
    except CoSimulationError as exc:
        raise CoSimulationError(f"{path}: {exc}") from None
    if md.fmiVersion not in VERSIONS:
        raise CoSimulationError(f"{path}: it is an FMI {md.fmiVersion} FMU, only FMI "
                                f"{' and '.join(VERSIONS)} are described")
    fmi3 = md.fmiVersion != "2.0"
    return {"file": str(path), **{key: getattr(md, key) for key in IDENTITY},
            "coSimulation": _interface(md.coSimulation, CO_SIMULATION3 if fmi3 else CO_SIMULATION),
            "modelExchange": _interface(md.modelExchange,
                                        MODEL_EXCHANGE3 if fmi3 else MODEL_EXCHANGE),
            "platforms": _platforms(names),
            "sources": any(n.startswith("sources/") and not n.endswith("/") for n in names),
            "defaultExperiment": _experiment(md),
            "units": {unit.name: _unit(unit) for unit in md.unitDefinitions},
            "variables": [_variable(v, fmi3) for v in md.modelVariables]}


def _component(component, folder: Path | None, details: bool, limit: int) -> dict:
    """A Component of an open SSP as a dict.

    Name, rate (it steps every rate-th communication point), its FMU's path
    inside the SSP, model name and GUID, and with `details` the FMU's
    describe_fmu dict ("fmu").

    Parameters
    ----------
    component : the Component
    folder : where the SSP was unpacked or lies; None: the FMU's file name is its path
    details : add the FMU's describe_fmu dict
    limit : the largest declared uncompressed size of the FMU, bytes
    """
    if component.fmu is None:
        return {"name": component.name, "rate": component.rate, "source": None,
                "modelName": None, "guid": None}
    fmu = Path(component.fmu)
    described = describe_fmu(fmu, limit)
    source = fmu.resolve().relative_to(folder.resolve()).as_posix() if folder else fmu.name
    entry = {"name": component.name, "rate": component.rate, "source": source, "modelName": described["modelName"],
             "guid": described["guid"]}
    if details:
        described["file"] = source
        entry["fmu"] = described
    return entry


def describe_ssp(ssp: Path | str, limit: int = MAX_UNPACKED_SIZE,
                 components: bool = False) -> dict:
    """What the SSP archive or unpacked folder `ssp` holds (see the module's docstring).

    Parameters
    ----------
    ssp : its path
    limit : the largest declared uncompressed size of the archive and of each FMU, bytes
    components : whether to describe each component's FMU in full (its variables)

    Returns
    -------
    a JSON-able dict with "file", "name", "components" (name, rate, source,
    modelName, guid; "fmu" with `components`), "connections" (from, to),
    "parameterSets" (set -> "instance.variable" -> value), "defaultExperiment"
    (startTime, stopTime in s; stopTime None if absent), "problems" (what the
    master would refuse) and "notes" (what it would warn about)

    Raises
    ------
    CoSimulationError
        (one line) for a file the engine refuses; its temporary folder is
        removed either way
    """
    path = Path(ssp)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with open_ssp(path, limit) as system:
            folder = Path(system.unpacked.name) if system.unpacked is not None else path
            entries = [_component(c, folder, components, limit) for c in system.components]
            described = {
                "file": str(path), "name": system.name, "components": entries,
                "connections": [{"from": c.source, "to": c.target} for c in system.connections],
                "parameterSets": system.parameter_sets,
                "defaultExperiment": {"startTime": system.start_time,
                                      "stopTime": system.stop_time},
                "problems": list(system.problems)}
    described["notes"] = [str(w.message) for w in caught]
    return described


def describe(path: Path | str, limit: int = MAX_UNPACKED_SIZE, components: bool = False) -> dict:
    """describe_ssp for an SSP (a folder or a file named *.ssp), else describe_fmu.

    The dict's "kind" says which ("SSP" or "FMU").

    Parameters
    ----------
    path : the file or folder
    limit : in bytes
    components : passed on to describe_ssp
    """
    path = Path(path)
    if path.is_dir() or path.suffix.lower() == ".ssp":
        return {"kind": "SSP", **describe_ssp(path, limit, components)}
    return {"kind": "FMU", **describe_fmu(path, limit)}

"""The project's FMUs by name: one place for the names every module uses.

Each pythonfmu FMU is a slave script in fmu_sources/ (one distinct file
name per FMU, pythonfmu #228); its variables and each output's direct
feedthrough are declared in the slave itself. A native twin is a C model
in fmu_sources/native/ with exactly its Python twin's interface (FMI 2.0),
or that interface in FMI 3.0 form: the vectors as arrays (FMI3_FMUS).
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["FmuSpec", "NativeSpec", "ROBOT", "CONTROLLER", "REFERENCE", "CONTROLLER_NATIVE",
           "ROBOT_NATIVE", "REFERENCE_NATIVE", "CONTROLLER_FMI3", "ROBOT_FMI3", "REFERENCE_FMI3",
           "PYTHON_FMUS", "NATIVE_FMUS", "FMI3_FMUS"]

ROBOT = "OmniRobot"
CONTROLLER = "MGSTAController"
REFERENCE = "Reference"
CONTROLLER_NATIVE = "MGSTAControllerNative"
ROBOT_NATIVE = "OmniRobotNative"
REFERENCE_NATIVE = "ReferenceNative"
CONTROLLER_FMI3 = "MGSTAControllerFMI3"
ROBOT_FMI3 = "OmniRobotFMI3"
REFERENCE_FMI3 = "ReferenceFMI3"


@dataclass(frozen=True)
class FmuSpec:
    """A pythonfmu FMU.

    Parameters
    ----------
    name : model identifier, file stem
    script : its slave script in fmu_sources/
    options : pythonfmu's CoSimulation options
    """

    name: str
    script: str
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class NativeSpec:
    """A native C FMU.

    Parameters
    ----------
    name : model identifier, file stem
    twin : the pythonfmu FMU whose interface it takes
    folder : its model folder in fmu_sources/native/: its equations and the
        hooks of the generic FMI core, native/core/
    fmi : its FMI version, "2.0" (default) or "3.0": the glue of the core
        it is compiled with (core/fmi2_core.c, core/fmi3_core.c)
    """

    name: str
    twin: str
    folder: str
    fmi: str = "2.0"


PYTHON_FMUS = (
    FmuSpec(ROBOT, "omnirobot_slave.py"),
    FmuSpec(CONTROLLER, "mgsta_controller_slave.py",
            {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True}),
    FmuSpec(REFERENCE, "reference_slave.py"),
)
NATIVE_FMUS = (
    NativeSpec(CONTROLLER_NATIVE, CONTROLLER, "mgsta"),
    NativeSpec(ROBOT_NATIVE, ROBOT, "omnirobot"),
    NativeSpec(REFERENCE_NATIVE, REFERENCE, "reference"),
)
FMI3_FMUS = (
    NativeSpec(CONTROLLER_FMI3, CONTROLLER, "mgsta", "3.0"),
    NativeSpec(ROBOT_FMI3, ROBOT, "omnirobot", "3.0"),
    NativeSpec(REFERENCE_FMI3, REFERENCE, "reference", "3.0"),
)
"""The FMI 3.0 twins of the native FMUs: the same C models on the core's
FMI 3.0 glue, every vector of the twin one array variable (issue 25)."""

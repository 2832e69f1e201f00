"""The project's FMUs by name: one place for the names every module uses.

Each pythonfmu FMU is a slave script in fmu_sources/ (one distinct file
name per FMU, pythonfmu #228); its variables and each output's direct
feedthrough are declared in the slave itself. A native twin is a C model
in fmu_sources/native/ with exactly its Python twin's interface.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["FmuSpec", "NativeSpec", "ROBOT", "CONTROLLER", "REFERENCE", "CONTROLLER_NATIVE",
           "ROBOT_NATIVE", "REFERENCE_NATIVE", "PYTHON_FMUS", "NATIVE_FMUS"]

ROBOT = "OmniRobot"
CONTROLLER = "MGSTAController"
REFERENCE = "Reference"
CONTROLLER_NATIVE = "MGSTAControllerNative"
ROBOT_NATIVE = "OmniRobotNative"
REFERENCE_NATIVE = "ReferenceNative"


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
    """

    name: str
    twin: str
    folder: str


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

"""The units the project's FMUs declare (FMI 2.0 UnitDefinitions).

Each unit is named in Modelica's unit syntax ("N.m", "m/s2", "kg.m2",
"Ohm", "1" for dimensionless), which FMI 2.0 tools read, and defined by
its exponents of the SI base units (and rad) in its <BaseUnit>. FMI 2.0
Integers have no unit attribute; only Reals carry one.
"""
from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

UNITS = {
    "1": {},
    "s": {"s": 1},
    "1/s": {"s": -1},
    "1/s2": {"s": -2},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "kg/s": {"kg": 1, "s": -1},
    "kg.m2/s": {"kg": 1, "m": 2, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/A": {"kg": 1, "m": 2, "s": -2, "A": -1},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "V/m": {"kg": 1, "m": 1, "s": -3, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},
}
"""Unit name -> exponents of the base units (kg, m, s, A, rad) in it."""

CONFIGURATION = ("m", "m", "rad")
"""Units of a planar configuration [x, y, theta]."""
VELOCITY = ("m/s", "m/s", "rad/s")
"""Units of its time derivative (and of the sliding variable s)."""
ACCELERATION = ("m/s2", "m/s2", "rad/s2")
"""Units of its second derivative (and of the MGSTA state v)."""
FORCE = ("N", "N", "N.m")
"""Units of a generalized force on [x, y, theta]."""
INERTIA = ("kg", "kg", "kg.m2")
"""Units of the diagonal of an inertia matrix on [x, y, theta]."""


def unit_definitions(names) -> Element:
    """The <UnitDefinitions> element defining the units `names` (each a key
    of UNITS), in the order given.

    Raises
    ------
    KeyError
        for another name
    """
    definitions = Element("UnitDefinitions")
    for name in names:
        exponents = UNITS[name]
        unit = SubElement(definitions, "Unit", name=name)
        SubElement(unit, "BaseUnit", {base: str(power) for base, power in exponents.items()})
    return definitions


__all__ = ["UNITS", "CONFIGURATION", "VELOCITY", "ACCELERATION", "FORCE", "INERTIA",
           "unit_definitions"]

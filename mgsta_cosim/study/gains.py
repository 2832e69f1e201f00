"""The gains of a robot design (`mgsta-cosim design robot --json`) as
controller start values.

The design's JSON holds `"model": "robot"` and, under `"algorithm1"`, the
outcome of Algorithm 1: `feasible`, `message` and the gains `k1`, `k2` of
(eq:GSTA)/(eq:ST2) (u = -k1 phi1(s) + b G0^-1 v, v' = -k2 phi2(s)), which
are the controller FMU's parameters `k1` and `k2`. A design that found no
gains, a design of another example (`design academic`) and a JSON that is
no design are refused with one line (GainsError).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from ..cosim import CoSimulationError

__all__ = ["GAINS", "GainsError", "load_gains", "design_gains"]

GAINS = {"k1": "controller.k1", "k2": "controller.k2"}
"""Gain of the design -> the controller variable it sets."""


class GainsError(CoSimulationError):
    """A gains file that cannot be used: one line saying why."""


def load_gains(path: Path | str) -> dict[str, float]:
    """The controller start values ("controller.k1" -> k1, ...) of the design
    JSON file `path`. Raises GainsError (one line naming the file) for a
    file that cannot be read, is no JSON or no usable robot design."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise GainsError(f"{path}: cannot read the gains file ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise GainsError(f"{path}: not a JSON file (not UTF-8 text)") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GainsError(f"{path}: not a JSON file ({exc})") from None
    return design_gains(data, str(path))


def design_gains(data, source: str = "design") -> dict[str, float]:
    """The controller start values of the decoded design JSON `data` (read
    from `source`, the name the error starts with): {"controller.k1": k1,
    "controller.k2": k2}. Raises GainsError (one line) if `data` is no
    design, a design of another example than the robot, or one without
    gains (infeasible, or gains that are not positive finite numbers)."""
    usage = "the JSON of `mgsta-cosim design robot --json`"
    design = data.get("algorithm1") if isinstance(data, dict) else None
    if not isinstance(design, dict) or "feasible" not in design or "model" not in data:
        raise GainsError(f"{source}: not a gain design ({usage})")
    if data["model"] != "robot":
        raise GainsError(f"{source}: a design of the {str(data['model'])!r} example, not of "
                         f"the robot ({usage})")
    if design["feasible"] is not True:
        raise GainsError(f"{source}: the design found no gains: {design.get('message', 'infeasible')}")
    gains = {}
    for key, variable in GAINS.items():
        value = design.get(key)
        if not _positive(value):
            raise GainsError(f"{source}: the design's {key} is {value!r}, not a positive number")
        gains[variable] = value
    return gains


def _positive(value) -> bool:
    """Whether `value` (decoded JSON) is a positive finite number."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value > 0)

"""The settings of a run, checked once for a run file, a campaign spec
and the command line: what each setting may be, its default, its message.

A run file (`run --config`) and a campaign spec share these keys:

    scenario = "paper"          # a key of study.SCENARIOS
    stop_time = 10.0            # s
    step = 1e-3                 # communication step, s
    fmus = "native"             # all three FMUs: "native" or "python"
    controller = "python"       # overrides fmus for the controller
    plant = "python"            #   and for the robot
    fmi = 3                     # the FMI version of the FMUs: 2 (default) or 3 (native only)
    name = "paper_k1_40"        # base name of the output files (run) or folder (campaign)
    gains = "design.json"       # `design robot --json` output, relative to the file

    [set]                       # start values, as --set: "instance.variable" = number
    "controller.k1" = 40

A campaign over any SSP system (`system` instead of `scenario`) gives
SYSTEM_SETTINGS instead of the closed loop's scenario, fmus, controller,
plant and gains:

    system = "Plant.ssp"        # the SSP archive or folder, relative to the file
    variant = "heavy"           # its variant (NAME.ssd; default: SystemStructure.ssd)
    algorithm = "jacobi"        # the master algorithm (default: gauss-seidel)

A problem is a short text (`problem`, `start_value_problem`); a file
joins its problems into one line, "FILE: problem; problem" (`one_line`).
Light to import (no NumPy, no fmpy): the command line's option types use it.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..cosim import names
from ..cosim.errors import CoSimulationError, shown
from ..cosim.options import ALGORITHM_NAMES
from .outputs import OutputError, check_base_name
from .options import FMI_VERSIONS, IMPLEMENTATIONS, INSTANCES, PAPER_STEP, SCENARIO_NAMES

__all__ = ["SETTINGS", "DEFAULTS", "SYSTEM_SETTINGS", "SettingsError", "problem", "check_settings",
           "check_system_settings", "finite_number", "split_name", "start_value_problem", "check_start_values", "one_line",
           "brief"]

SETTINGS = ("scenario", "stop_time", "step", "fmus", "controller", "plant", "fmi", "name", "gains")
"""The settings a run file, a campaign spec and the command line all give
(the option --stop-time is stop_time)."""
DEFAULTS = {"scenario": "paper", "stop_time": 10.0, "step": PAPER_STEP, "fmus": None,
            "controller": None, "plant": None, "fmi": 2, "name": None, "gains": None}
"""Setting -> its default. fmus None: native when the three native FMUs are
built, else python (closed_loop.default_fmus); controller, plant None: as fmus;
fmi 2: the FMI 2.0 FMUs (3: the native twins' FMI 3.0 builds);
name None: the scenario (a run) or the spec's file name (a campaign);
gains None: the scenario's gains."""
SYSTEM_SETTINGS = ("system", "variant", "algorithm")
"""The settings of a campaign over any SSP system, instead of the closed
loop's scenario, fmus, controller, plant and gains."""


class SettingsError(CoSimulationError):
    """A run file or campaign spec that cannot be used: one line naming it
    and each problem."""


def problem(key: str, value) -> str | None:
    """The problem of a setting's value, as text; None when it is fine.

    Parameters
    ----------
    key : the setting (of SETTINGS)
    value : its value
    """
    return _CHECKS[key](value)


def check_settings(data: dict, folder: Path) -> tuple[dict, list[str]]:
    """The settings of SETTINGS that the table `data` gives, checked.

    Parameters
    ----------
    data : a file's TOML table (keys other than SETTINGS are ignored here)
    folder : the file's folder, which a relative gains path is taken from

    Returns
    -------
    (settings, problems): setting -> value (stop_time and step as floats,
    gains as a Path) of the good ones, and "key: problem" for the others
    """
    settings, problems = {}, []
    for key in SETTINGS:
        if key in data:
            found = problem(key, data[key])
            if found:
                problems.append(f"{key}: {found}")
            else:
                settings[key] = data[key]
    python = [key for key in ("fmus", "controller", "plant") if settings.get(key) == "python"]
    if settings.get("fmi") == 3 and python:
        problems.append(f"fmi: 3 is for the native FMUs' FMI 3.0 builds, not with "
                        f"{' and '.join(f'{key} = python' for key in python)} (FMI 2.0 only)")
    for key in ("stop_time", "step"):
        if key in settings:
            settings[key] = float(settings[key])   # as the command line's
    if "gains" in settings:
        settings["gains"] = Path(folder) / settings["gains"]
    return settings, problems


def check_system_settings(data: dict, folder: Path) -> tuple[dict, list[str]]:
    """The settings of SYSTEM_SETTINGS that the table `data` gives, checked.

    Parameters
    ----------
    data : a campaign spec's TOML table (other keys are ignored here)
    folder : the spec's folder, which a relative system path is taken from

    Returns
    -------
    (settings, problems): setting -> value (system as a Path) of the good
    ones, and "key: problem" for the others
    """
    settings, problems = {}, []
    for key in SYSTEM_SETTINGS:
        if key in data:
            found = _SYSTEM_CHECKS[key](data[key])
            if found:
                problems.append(f"{key}: {found}")
            else:
                settings[key] = data[key]
    if "system" in settings:
        settings["system"] = Path(folder) / settings["system"]
    return settings, problems


def split_name(name: str) -> tuple[str, str]:
    """`name` "instance.variable" (e.g. "robot.q0[1]") as (instance, variable),
    by the engine's rule (cosim.names), the instance one of the closed loop's
    (INSTANCES).

    Raises
    ------
    NameProblem
        (a ValueError) otherwise
    """
    instance, variable = names.split_name(name)
    if instance not in INSTANCES:
        raise names.NameProblem(f"'{name}': instance must be one of {', '.join(INSTANCES)}")
    return instance, variable


def start_value_problem(name: str, value, any_instance: bool = False) -> str | None:
    """The problem of a start value, None if it is fine: a known instance, and
    a number (whether it fits the variable, a range, an Integer, a finite
    Real, is the engine's and the FMU's check, which know the variable).

    Parameters
    ----------
    name : "instance.variable"
    value : the start value
    any_instance : True: any instance name (a system campaign's, checked
        against its system later); False: one of the closed loop's
    """
    try:
        (names.split_name if any_instance else split_name)(name)
    except ValueError as exc:
        return str(exc)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"'{name}': value {brief(value)} is not a number"
    return None


def check_start_values(table, any_instance: bool = False) -> tuple[dict, list[str]]:
    """The [set] table `table` checked: ("instance.variable" -> number of
    the good entries, "set: problem" for the others).

    Parameters
    ----------
    table : the [set] table
    any_instance : as in start_value_problem
    """
    if not isinstance(table, dict):
        return {}, ['set: must be a table of "instance.variable" = number']
    good, problems = {}, []
    for name, value in table.items():
        found = start_value_problem(name, value, any_instance)
        if found:
            problems.append(f"set: {found}")
        else:
            good[name] = value
    return good, problems


def one_line(source, problems: list[str]) -> str:
    """The message of a file with problems: "source: p1; p2", one line whatever
    they hold (control characters escaped, cosim.errors.shown).

    Parameters
    ----------
    source : the file
    problems : the problems
    """
    return shown(f"{source}: {'; '.join(problems)}")


def brief(value, width: int = 40) -> str:
    """`value` as a message quotes it: its repr, on one line (control characters
    escaped; a long integer by its digits).

    Parameters
    ----------
    value : the value
    width : at most this many characters, default 40
    """
    if isinstance(value, int) and abs(value) > 10 ** width:
        return f"an integer of {len(str(abs(value)))} digits"
    try:
        text = repr(value)
    except RecursionError:  # a deeply nested list
        return "a value nested too deeply to show"
    return shown(text if len(text) <= width else text[:width - 3] + "...")


def finite_number(value) -> bool:
    """Whether `value` is a finite number a double holds (not a bool, not a huge int).

    Parameters
    ----------
    value : a decoded TOML or JSON value
    """
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and abs(value) <= 1e308 and math.isfinite(value)


def _scenario(value) -> str | None:
    if isinstance(value, str) and value in SCENARIO_NAMES:
        return None
    return f"unknown scenario {brief(value)} (choose from {', '.join(SCENARIO_NAMES)})"


def _seconds(value) -> str | None:
    if finite_number(value) and value > 0:
        return None
    return f"must be a positive number of seconds, not {brief(value)}"


def _implementation(value) -> str | None:
    if isinstance(value, str) and value in IMPLEMENTATIONS:
        return None
    return f"unknown implementation {brief(value)} (choose from {', '.join(IMPLEMENTATIONS)})"


def _fmi(value) -> str | None:
    if isinstance(value, int) and not isinstance(value, bool) and value in FMI_VERSIONS:
        return None
    return f"unknown FMI version {brief(value)} (choose from {', '.join(map(str, FMI_VERSIONS))})"


def _name(value) -> str | None:
    if not isinstance(value, str):
        return f"must be a string, not {brief(value)}"
    try:
        check_base_name(value)
    except OutputError as exc:
        return str(exc)
    return None


def _file(value) -> str | None:
    if isinstance(value, str) and value:
        return None
    return f"must be the path of a design JSON file, not {brief(value)}"


def _system(value) -> str | None:
    if isinstance(value, str) and value:
        return None
    return f"must be the path of an SSP archive or folder, not {brief(value)}"


def _variant(value) -> str | None:
    if isinstance(value, str) and value:
        return None
    return f"must be the name of a variant of the system, not {brief(value)}"


def _algorithm(value) -> str | None:
    if isinstance(value, str) and value in ALGORITHM_NAMES:
        return None
    return f"unknown algorithm {brief(value)} (choose from {', '.join(ALGORITHM_NAMES)})"


_SYSTEM_CHECKS = {"system": _system, "variant": _variant, "algorithm": _algorithm}
"""Setting of SYSTEM_SETTINGS -> its check."""
_CHECKS = {"scenario": _scenario, "stop_time": _seconds, "step": _seconds,
           "fmus": _implementation, "controller": _implementation, "plant": _implementation,
           "fmi": _fmi, "name": _name, "gains": _file}
"""Setting -> its check: the problem of a value as text, None if it is fine."""

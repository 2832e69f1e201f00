"""The gains of a robot design (`mgsta-cosim design robot --json`) as
controller start values.

The design's JSON holds `"model": "robot"` and, under `"algorithm1"`, the
outcome of Algorithm 1: `feasible`, `message` and the gains `k1`, `k2` of
(eq:GSTA)/(eq:ST2) (u = -k1 phi1(s) + b G0^-1 v, v' = -k2 phi2(s)), which
are the controller FMU's parameters `k1` and `k2`. A design may add
`"values"`, further controller start values ("controller.NAME" -> number,
e.g. `p`, `Theta[1]`, `discretization` of a tuned design, `mgsta-cosim
tune`), set with the gains. A design that found no
gains, a design of another example (`design academic`) and a JSON that is
no design are refused with one line (GainsError). `"nominal"` names the
controller's nominal model the gains were designed for (`design robot
--nominal`); `nominal_warning` says when a scenario runs another one.
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

from ..cosim.errors import CoSimulationError, shown
from .settings import brief, finite_number, start_value_problem
from .textfiles import read_text

__all__ = ["GAINS", "SCENARIO_NOMINALS", "GainsError", "load_gains", "design_gains",
           "design_nominal", "gain_values", "load_design", "nominal_warning"]

GAINS = {"k1": "controller.k1", "k2": "controller.k2"}
"""Gain of the design -> the controller variable it sets."""

SCENARIO_NOMINALS = {"paper": "paper", "disturbed": "paper", "matched": "matched",
                     "matched-disturbed": "matched"}
"""Scenario -> the design nominal (`design robot --nominal`) its controller
runs: the paper's M_n = 7.7341 I, r_en = 57, or the true plant's (matched)."""


class GainsError(CoSimulationError):
    """A gains file that cannot be used: one line saying why."""


def load_design(path: Path | str) -> tuple[dict[str, float], str | None]:
    """The controller start values and the nominal model of the design JSON
    file `path`.

    Returns
    -------
    gains : the controller start values, "controller.k1" -> k1, ...
    nominal : the nominal model it was made for ("paper", "table", "matched");
        None for a design that does not say, written before designs recorded it

    Raises
    ------
    GainsError
        (one line naming the file) for a file that cannot be read, is no JSON or
        no usable robot design
    """
    path = Path(path)
    text = read_text(path, "the gains file", "JSON", GainsError)
    try:
        data = json.loads(text)
    except RecursionError:
        raise GainsError(f"{path}: not a gain design (its JSON is nested too deeply)") from None
    except ValueError as exc:  # JSONDecodeError, or an integer of over 4300 digits
        raise GainsError(f"{path}: not a JSON file ({shown(exc)})") from None
    gains, nominal = design_gains(data, str(path)), data.get("nominal")
    return gains, nominal if isinstance(nominal, str) else None


def gain_values(path: Path | str, scenario: str) -> dict[str, float]:
    """The controller start values of a design JSON file for a run of a scenario.

    Warns once (UserWarning) when the design was made for another nominal model
    than the scenario's controller runs.

    Parameters
    ----------
    path : the design JSON file
    scenario : the scenario run
    """
    gains, nominal = load_design(path)
    mismatch = nominal_warning(nominal, scenario, str(path))
    if mismatch:
        warnings.warn(mismatch, stacklevel=3)
    return gains


def load_gains(path: Path | str) -> dict[str, float]:
    """The controller start values of the design JSON file `path` (see
    load_design)."""
    return load_design(path)[0]


def design_gains(data, source: str = "design") -> dict[str, float]:
    """The controller start values of the decoded design JSON `data`.

    Parameters
    ----------
    data : the decoded design JSON
    source : where it was read from, the name the error starts with; default "design"

    Returns
    -------
    {"controller.k1": k1, "controller.k2": k2} and the design's "values"

    Raises
    ------
    GainsError
        (one line) if `data` is no design, a design of another example than the
        robot, or one without gains (infeasible, or gains that are not positive
        finite numbers), or with "values" that are not controller start values
        (a "controller.NAME" -> number table, k1 and k2 given as gains only)
    """
    usage = "the JSON of `mgsta-cosim design robot --json`"
    design = data.get("algorithm1") if isinstance(data, dict) else None
    if not isinstance(design, dict) or "feasible" not in design or "model" not in data:
        raise GainsError(f"{source}: not a gain design ({usage})")
    if data["model"] != "robot":
        raise GainsError(f"{source}: a design of the {str(data['model'])!r} example, not of "
                         f"the robot ({usage})")
    if design["feasible"] is not True:
        raise GainsError(f"{source}: the design found no gains: "
                         f"{shown(design.get('message', 'infeasible'))}")
    gains = {}
    for key, variable in GAINS.items():
        value = design.get(key)
        if not _positive(value):
            raise GainsError(f"{source}: the design's {key} is {brief(value, 60)}, not a positive number")
        gains[variable] = value
    return {**gains, **_values(data.get("values", {}), source)}


def _values(table, source: str) -> dict:
    """The checked "values" table of a design: controller start values.

    Parameters
    ----------
    table : the decoded "values"
    source : the design's name, for the error

    Raises
    ------
    GainsError
        (one line) naming every entry that is not a controller start value
    """
    if not isinstance(table, dict):
        raise GainsError(f"{source}: the design's values are {brief(table, 60)}, not a table "
                         f'of "controller.NAME": number')
    problems = []
    for name, value in table.items():
        found = start_value_problem(name, value)
        if found is None and not name.startswith("controller."):
            found = f"'{name}' is not a controller variable (a design sets the controller only)"
        if found is None and name in GAINS.values():
            found = f"'{name}' belongs in algorithm1 (the design's gains)"
        if found is None and not finite_number(value):
            found = f"'{name}': value {brief(value)} is not finite"
        if found:
            problems.append(found)
    if problems:
        raise GainsError(f"{source}: values: {'; '.join(problems)}")
    return dict(table)


def _positive(value) -> bool:
    """Whether `value` (decoded JSON) is a positive number finite as a float."""
    return finite_number(value) and value > 0


def design_nominal(path: Path | str) -> str | None:
    """The nominal model the design JSON file `path` was made for (see
    load_design)."""
    return load_design(path)[1]


def nominal_warning(nominal: str | None, scenario: str, source: str) -> str | None:
    """A line saying that the gains of `source`, designed for `nominal`, run
    in `scenario` with another nominal model (the design's certificate is
    for its nominal only).

    Parameters
    ----------
    nominal : the design's nominal model, or None
    scenario : the scenario run
    source : where the gains come from

    Returns
    -------
    the line; None if they agree or `nominal` is unknown
    """
    runs = SCENARIO_NOMINALS.get(scenario)
    if nominal is None or runs is None or nominal == runs:
        return None
    fits = [name for name, used in SCENARIO_NOMINALS.items() if used == nominal]
    hint = f"; scenarios with that nominal: {', '.join(fits)}" if fits else ""
    return (f"the gains of {source} were designed for the '{nominal}' nominal model, but "
            f"scenario '{scenario}' runs the controller with the '{runs}' one{hint}")

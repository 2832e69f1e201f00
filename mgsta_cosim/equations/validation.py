"""Admissibility checks on FMU parameters and inputs.

Each check returns None when the value is admissible, otherwise a one-line
reason; the FMUs turn a reason into fmi2Error with a logged message.
"""
from __future__ import annotations

import math

__all__ = ["exponent", "finite", "fraction", "integer_range", "nonnegative", "one_of", "positive"]


def finite(name: str, value: float):
    """None if value is finite, else the reason.

    Parameters
    ----------
    name : the parameter's name, for the reason
    value : the value checked
    """
    if not math.isfinite(value):
        return f"{name} = {value!r} is not finite"
    return None


def positive(name: str, value: float):
    """None if value is finite and > 0, else the reason.

    Parameters
    ----------
    name : the parameter's name, for the reason
    value : the value checked
    """
    return finite(name, value) or (None if value > 0 else f"{name} = {value!r} must be > 0")


def nonnegative(name: str, value: float):
    """None if value is finite and >= 0, else the reason.

    Parameters
    ----------
    name : the parameter's name, for the reason
    value : the value checked
    """
    return finite(name, value) or (None if value >= 0 else f"{name} = {value!r} must be >= 0")


def fraction(name: str, value: float):
    """None if value is finite and 0 <= value <= 1 (e.g. an actuator's
    effectiveness), else the reason.

    Parameters
    ----------
    name : the parameter's name, for the reason
    value : the value checked
    """
    return finite(name, value) or (
        None if 0.0 <= value <= 1.0 else f"{name} = {value!r} must lie in [0, 1]")


def exponent(name: str, value: float):
    """The MGSTA power p must lie in (0, 1/2] (Problem Statement).

    Parameters
    ----------
    name : the parameter's name, for the reason
    value : the value checked

    Returns
    -------
    None if value does, else the reason
    """
    return finite(name, value) or (
        None if 0.0 < value <= 0.5 else f"{name} = {value!r} must lie in (0, 0.5]")


def integer_range(low: int, high: int):
    """A check(name, value) admitting the integers low <= value <= high.

    E.g. substeps in [1, 10000]; the check's reason states that allowed range.

    Parameters
    ----------
    low, high : the bounds (both admitted)

    Returns
    -------
    that check
    """
    def check(name: str, value: int):
        """None if low <= value <= high, else the reason stating the range.

        Parameters
        ----------
        name : the parameter's name, for the reason
        value : the integer checked
        """
        if low <= value <= high:
            return None
        return f"{name} = {value!r} must lie in [{low}, {high}]"
    return check


def one_of(choices: dict):
    """A check(name, value) admitting the keys of `choices` (code -> description),
    which lists them in its reason. Returns that check."""
    def check(name: str, value: int):
        """None if value is a key of `choices`, else the reason listing them.

        Parameters
        ----------
        name : the parameter's name, for the reason
        value : the code checked
        """
        if value in choices:
            return None
        listed = ", ".join(f"{k} ({v})" for k, v in choices.items())
        return f"{name} = {value!r} must be one of {listed}"
    return check

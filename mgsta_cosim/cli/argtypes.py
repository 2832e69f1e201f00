"""Argument types of the command lines (argparse `type=`): each returns the
parsed value or raises argparse.ArgumentTypeError with one line for the
usage error."""
from __future__ import annotations

import argparse
import math

from .. import cosim, study
from ..cosim.names import NameProblem, split_name
from ..cosim.options import RESULT_FORMATS
from ..cosim.values import parse_number
from ..study import settings

__all__ = ["positive", "whole", "byte_count", "at_least_two", "assignment", "system_assignment",
           "rate_assignment", "setting_type",
           "figure_formats", "result_formats", "recorded_name", "time_window", "theta_bound", "coupling_bound", "mgsta_power",
           "non_negative", "wheel_factors", "fraction"]


def positive(text: str) -> float:
    """`text` as a positive finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"'{text}' must be a positive number")
    return value


def whole(text: str, of: str = "") -> int:
    """`text` as a positive whole number.

    Parameters
    ----------
    text : the argument
    of : ends the message ("a positive whole number of bytes"), default ""
    """
    try:
        count = parse_number(text)
    except ValueError:
        count = None
    if not isinstance(count, int) or count <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive whole number{of}")
    return count


def byte_count(text: str) -> int:
    """`text` as a positive whole number of bytes."""
    return whole(text, " of bytes")


def at_least_two(text: str) -> int:
    """`text` as a whole number >= 2 (the design's directions, grid points)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if v < 2:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {text}")
    return v


def assignment(text: str) -> tuple[str, int | float]:
    """`text` "instance.variable=value" as (name, value), checked as a run
    file's [set] entry (study.settings): an int for a whole decimal literal
    (kept exact, so the checks see 4294967297 as it is), else a float."""
    name, number = system_assignment(text)
    problem = settings.start_value_problem(name, number)
    if problem:
        raise argparse.ArgumentTypeError(problem)
    return name, number


def system_assignment(text: str) -> tuple[str, int | float]:
    """`text` "instance.variable=value" of any system (simulate --set) as
    (name, value): the name by the engine's rule (cosim.names.split_name),
    the value an int for a whole decimal literal, else a float (whether the
    variable exists and takes it is the master's check)."""
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"'{text}' is not instance.variable=value")
    try:
        number = parse_number(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': value '{value}' is not a number") from None
    try:
        split_name(name.strip())
    except NameProblem as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return name.strip(), number


def rate_assignment(text: str) -> tuple[str, int]:
    """`text` "instance=n" (--rate) as (instance, n), n a positive whole number."""
    instance, sep, count = text.partition("=")
    if not sep or not instance.strip() or "." in instance:
        raise argparse.ArgumentTypeError(f"'{text}' is not INSTANCE=N (e.g. controller=10)")
    return instance.strip(), whole(count.strip(), f" (the rate of {instance.strip()})")


def setting_type(key: str):
    """The argparse type of the run setting `key` (of study.settings.SETTINGS):
    the option's text as the setting's value (a float for stop_time and
    step), refused with the setting's own problem text."""
    def convert(text: str):
        value = text
        if key in ("stop_time", "step"):
            try:
                value = float(text)
            except ValueError:
                pass   # the setting's check names the text
        problem = settings.problem(key, value)
        if problem:
            raise argparse.ArgumentTypeError(problem)
        return value

    convert.__name__ = key.replace("_", " ")   # argparse names the option's type by it
    return convert


def figure_formats(text: str) -> tuple[str, ...]:
    """`text`, one figure format or a comma list of them ("png,pdf"), as a
    tuple of study.plots.FORMATS (loads the plots, which the figures need
    anyway)."""
    known = study.plots.FORMATS
    formats = tuple(part.strip().lower() for part in text.split(","))
    unknown = [fmt for fmt in formats if fmt not in known]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown figure format '{unknown[0]}' (one of {', '.join(known)})")
    return formats


def result_formats(text: str) -> tuple[str, ...]:
    """`text`, one result format or a comma list of them ("csv,mat"), as a
    tuple of cosim.options.RESULT_FORMATS; parquet only with pyarrow
    installed (else the one line naming the extra)."""
    formats = tuple(part.strip().lower() for part in text.split(","))
    unknown = [fmt for fmt in formats if fmt not in RESULT_FORMATS]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown result format '{unknown[0]}' (one of {', '.join(RESULT_FORMATS)})")
    missing = "parquet" in formats and cosim.results_files.parquet_problem()
    if missing:
        raise argparse.ArgumentTypeError(missing)
    return formats


def recorded_name(text: str) -> str:
    """`text` as a recorded variable "instance.variable" (cosim.names.split_name's check)."""
    problem = settings.start_value_problem(text, 0)
    if problem:
        raise argparse.ArgumentTypeError(problem)
    return text


def time_window(text: str) -> tuple[float, float]:
    """`text` "T0:T1" (times in s) as (T0, T1), finite with T0 < T1."""
    start, sep, stop = text.partition(":")
    try:
        window = (float(start), float(stop)) if sep else None
    except ValueError:
        window = None
    if window is None or not all(map(math.isfinite, window)):
        raise argparse.ArgumentTypeError(f"'{text}' is not T0:T1 (two times in s, e.g. 2:4)")
    if window[0] >= window[1]:
        raise argparse.ArgumentTypeError(f"'{text}': T0 must be less than T1")
    return window


def theta_bound(text: str) -> float:
    """`text` as the design's |theta| bound, rad: positive and < pi/2."""
    v = positive(text)
    if not v < math.pi / 2:
        raise argparse.ArgumentTypeError(f"must be < pi/2 (G + G^T is singular at pi/2), got {text}")
    return v


def coupling_bound(text: str) -> float:
    """`text` as the academic example's coupling bound gbar, in [0, 1)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not 0 <= v < 1:
        raise argparse.ArgumentTypeError(f"gbar must be in [0, 1), got {text}")
    return v


def _number(text: str) -> float:
    """`text` as a finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return v


def mgsta_power(text: str) -> float:
    """`text` as the MGSTA power p, in (0, 1/2]."""
    v = _number(text)
    if not 0 < v <= 0.5:
        raise argparse.ArgumentTypeError(f"p must be in (0, 1/2], got {text}")
    return v


def non_negative(text: str) -> float:
    """`text` as a finite number >= 0."""
    v = _number(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return v


def fraction(text: str) -> float:
    """`text` as a number in (0, 1]."""
    v = _number(text)
    if not 0 < v <= 1:
        raise argparse.ArgumentTypeError(f"must be in (0, 1], got {text}")
    return v


def wheel_factors(text: str) -> tuple:
    """`text` as four comma-separated wheel effectiveness factors, each in (0, 1]."""
    parts = text.split(",")
    if len(parts) != 4:
        raise argparse.ArgumentTypeError(f"'{text}' is not four comma-separated factors (E1,E2,E3,E4)")
    values = tuple(_number(part) for part in parts)
    if not all(0 < v <= 1 for v in values):
        raise argparse.ArgumentTypeError(f"each factor must be in (0, 1], got {text}")
    return values

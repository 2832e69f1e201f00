"""Values from text and their range: what a file or an option may hold.

Python's `float` and `int` accept more than the files' own grammars (`1_000`,
non-ASCII digits, `infinity`), and ctypes wraps an integer that does not fit
an fmi2Integer silently. These functions read numbers by the grammars of
XML Schema (SSP's .ssv files: xs:double, xs:int) and check that an Integer
value is one an FMU can receive.
"""
from __future__ import annotations

import math
import numbers
import re

__all__ = ["INT32", "parse_double", "parse_int", "parse_number", "is_int32"]

INT32 = (-2**31, 2**31 - 1)
"""The range of an fmi2Integer (a C int), both bounds included."""

_DECIMAL = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_DOUBLE = re.compile(rf"(?:{_DECIMAL}|[+-]?INF|NaN)")
_INTEGER = re.compile(r"[+-]?[0-9]+")
_NUMBER = re.compile(rf"(?:{_DECIMAL}|[+-]?(?:inf|infinity)|nan)", re.IGNORECASE)


def parse_double(text: str | None) -> float:
    """The xs:double written `text` (ASCII digits, `INF`, `-INF`, `NaN`;
    surrounding white space allowed).

    Raises
    ------
    ValueError
        otherwise
    """
    stripped = (text or "").strip()
    if not _DOUBLE.fullmatch(stripped):
        raise ValueError(text)
    return float(stripped.replace("INF", "inf"))


def parse_int(text: str | None) -> int:
    """The xs:int written `text` (ASCII digits, within INT32; surrounding white space allowed).

    Raises
    ------
    ValueError
        otherwise
    """
    stripped = (text or "").strip()
    if not _INTEGER.fullmatch(stripped):
        raise ValueError(text)
    value = int(stripped)
    if not is_int32(value):
        raise ValueError(text)
    return value


def parse_number(text: str) -> int | float:
    """A number given on the command line or in a table cell.

    An int if `text` is a whole decimal literal (kept exact, e.g. 4294967297),
    else a float (decimal or exponent notation, inf, nan).

    Raises
    ------
    ValueError
        for anything else (`1_000`, non-ASCII digits, `0x10`, empty)
    """
    stripped = text.strip()
    if _INTEGER.fullmatch(stripped):
        return int(stripped)
    if not _NUMBER.fullmatch(stripped):
        raise ValueError(text)
    return float(stripped)


def is_int32(value) -> bool:
    """Whether `value` (any real number, not a bool) is finite, whole and
    within INT32: a value an fmi2Integer can hold exactly."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    if isinstance(value, numbers.Integral):
        return INT32[0] <= value <= INT32[1]
    return math.isfinite(value) and value == math.floor(value) and INT32[0] <= value <= INT32[1]

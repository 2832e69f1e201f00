"""Argument types shared by the command lines (argparse `type=`)."""
from __future__ import annotations

import argparse
import math

__all__ = ["positive"]


def positive(text: str) -> float:
    """`text` as a positive finite number; raises argparse.ArgumentTypeError
    (one line for argparse's usage error) otherwise."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"'{text}' must be a positive number")
    return value

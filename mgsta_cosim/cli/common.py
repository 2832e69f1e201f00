"""What the commands share: argument types, the progress bar, exit codes."""
from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from ..cosim import CoSimulationError, Interrupted
from ..cosim.values import parse_number
from ..outputs import OutputError, check_base_name

__all__ = ["assignment", "byte_count", "whole", "step_progress", "exit_code", "base_name"]


def assignment(text: str) -> tuple[str, int | float]:
    """`text` "instance.variable=value" as (name, value): an int for a whole
    decimal literal (kept exact, so the checks see 4294967297 as it is),
    else a float."""
    name, sep, value = text.partition("=")
    if not sep or "." not in name:
        raise argparse.ArgumentTypeError(f"'{text}' is not instance.variable=value")
    try:
        return name.strip(), parse_number(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': value '{value}' is not a number") from None


def byte_count(text: str) -> int:
    """`text` as a positive whole number of bytes (argparse type)."""
    try:
        count = parse_number(text)
    except ValueError:
        count = None
    if not isinstance(count, int) or count <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive whole number of bytes")
    return count


def step_progress(total: int):
    """A progress callback update(k) for `total` steps: a tqdm bar on a
    terminal, nothing in logs/CI."""
    bar = tqdm(total=total, unit="step", disable=not sys.stderr.isatty(), leave=False)

    def update(k: int):
        bar.update(k - bar.n)
        if k >= total:
            bar.close()
    return update


def whole(text: str) -> int:
    """`text` as a positive whole number (argparse type)."""
    try:
        count = parse_number(text)
    except ValueError:
        count = None
    if not isinstance(count, int) or count <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive whole number")
    return count


def exit_code(failure: CoSimulationError) -> int:
    """Exit code of a run stopped part-way by `failure`: 128 + the signal
    (130 Ctrl-C, 143 SIGTERM) if it was interrupted, else 1."""
    return 128 + failure.signum if isinstance(failure, Interrupted) else 1


def base_name(text: str) -> str:
    """`text` as the base name of a run's files (argparse type; the rules:
    outputs.check_base_name)."""
    try:
        return check_base_name(text)
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None

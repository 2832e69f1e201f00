"""What the commands share: argument types, the progress bar, exit codes."""
from __future__ import annotations

import argparse
import math
import signal
import sys

from .. import study
from ..cosim import CoSimulationError, Interrupted
from ..cosim.options import MAX_UNPACKED_SIZE
from ..cosim.values import parse_number
from ..study.outputs import OutputError, check_base_name

__all__ = ["assignment", "byte_count", "whole", "step_progress", "exit_code", "stopped_after_run",
           "figure_formats", "time_window", "add_format_option", "base_name",
           "add_unpacked_size_option"]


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
    return whole(text, " of bytes")


def step_progress():
    """A progress callback update(k, n) for step k of a run's n steps: a
    tqdm bar of n steps (made at the first call) on a terminal, nothing in
    logs/CI."""
    bar = None

    def update(k: int, n: int):
        nonlocal bar
        if bar is None:
            from tqdm import tqdm  # only here: tqdm costs tens of ms at the start
            bar = tqdm(total=n, unit="step", disable=not sys.stderr.isatty(), leave=False)
        bar.update(k - bar.n)
        if k >= n:
            bar.close()
    return update


def whole(text: str, of: str = "") -> int:
    """`text` as a positive whole number (argparse type); `of` ends the
    message ("a positive whole number of bytes")."""
    try:
        count = parse_number(text)
    except ValueError:
        count = None
    if not isinstance(count, int) or count <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive whole number{of}")
    return count


def exit_code(failure: CoSimulationError) -> int:
    """Exit code of a run stopped part-way by `failure`: 128 + the signal
    (130 Ctrl-C, 143 SIGTERM) if it was interrupted, else 1."""
    return 128 + failure.signum if isinstance(failure, Interrupted) else 1


def stopped_after_run(exc: BaseException) -> tuple[str, int]:
    """What stopped a command after its run's CSV was in place, `exc` (a
    KeyboardInterrupt, a SIGTERM's with `signum`, or a MemoryError): (its
    words, e.g. "interrupted (SIGTERM)", the exit code: 128 + the signal,
    1 for a MemoryError)."""
    if isinstance(exc, MemoryError):
        return "out of memory", 1
    signum = getattr(exc, "signum", signal.SIGINT)
    return f"interrupted ({signal.Signals(signum).name})", 128 + signum


def figure_formats(text: str) -> tuple[str, ...]:
    """`text`, one figure format or a comma list of them ("png,pdf"), as a
    tuple of study.plots.FORMATS (argparse type; loads the plots, which
    the figures need anyway)."""
    known = study.plots.FORMATS
    formats = tuple(part.strip().lower() for part in text.split(","))
    unknown = [fmt for fmt in formats if fmt not in known]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown figure format '{unknown[0]}' (one of {', '.join(known)})")
    return formats


class _Formats(argparse.Action):
    """--format given once or more: the formats of every one, in order and
    once each; the first replaces the default."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = getattr(namespace, self.dest)
        before = () if given is self.default else given
        setattr(namespace, self.dest, tuple(dict.fromkeys(before + values)))


def add_format_option(p: argparse.ArgumentParser) -> None:
    """Add --format (the figures' file formats, default png) to parser `p`."""
    p.add_argument("--format", type=figure_formats, action=_Formats, default=("png",),
                   metavar="FMT", help="file format of the figures: png (200 dpi), pdf or svg; "
                                       "a comma list or repeated for several (default: png)")


def time_window(text: str) -> tuple[float, float]:
    """`text` "T0:T1" (times in s) as (T0, T1), finite with T0 < T1
    (argparse type)."""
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


def base_name(text: str) -> str:
    """`text` as the base name of a run's files (argparse type; the rules:
    outputs.check_base_name)."""
    try:
        return check_base_name(text)
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_unpacked_size_option(p: argparse.ArgumentParser) -> None:
    """Add --max-unpacked-size (the largest archive to unpack, bytes) to parser `p`."""
    p.add_argument("--max-unpacked-size", type=byte_count, default=MAX_UNPACKED_SIZE,
                   metavar="BYTES", help="refuse an SSP or FMU archive whose files would unpack "
                                         f"to more (default: {MAX_UNPACKED_SIZE}, 2 GiB)")

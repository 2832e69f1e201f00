"""What the commands share: exit codes, the --format and --max-unpacked-size options."""
from __future__ import annotations

import argparse
import signal

from ..cosim import CoSimulationError, Interrupted
from ..cosim.options import MAX_UNPACKED_SIZE
from .argtypes import byte_count, figure_formats

__all__ = ["exit_code", "stopped_after_run", "add_format_option", "add_unpacked_size_option"]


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


def add_unpacked_size_option(p: argparse.ArgumentParser) -> None:
    """Add --max-unpacked-size (the largest archive to unpack, bytes) to parser `p`."""
    p.add_argument("--max-unpacked-size", type=byte_count, default=MAX_UNPACKED_SIZE,
                   metavar="BYTES", help="refuse an SSP or FMU archive whose files would unpack "
                                         f"to more (default: {MAX_UNPACKED_SIZE}, 2 GiB)")

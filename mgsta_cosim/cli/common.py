"""What the commands share: exit codes, the --format, --results and
--max-unpacked-size options, the result files of a run's table."""
from __future__ import annotations

import argparse
import signal
from pathlib import Path

from .. import cosim
from ..cosim import CoSimulationError, Interrupted
from ..cosim.options import MAX_UNPACKED_SIZE, RESULT_FORMATS, RESULT_SUFFIXES
from .argtypes import byte_count, figure_formats, result_formats

__all__ = ["exit_code", "stopped_after_run", "add_format_option", "add_results_option",
           "add_unpacked_size_option", "result_names", "stage_results"]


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
    """--format (or --results) given once or more: the formats of every one,
    in order and once each; the first replaces the default."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = getattr(namespace, self.dest)
        before = () if given is self.default else given
        setattr(namespace, self.dest, tuple(dict.fromkeys(before + values)))


def add_format_option(p: argparse.ArgumentParser) -> None:
    """Add --format (the figures' file formats, default png) to parser `p`."""
    p.add_argument("--format", type=figure_formats, action=_Formats, default=("png",),
                   metavar="FMT", help="file format of the figures: png (200 dpi), pdf or svg; "
                                       "a comma list or repeated for several (default: png)")


def add_results_option(p: argparse.ArgumentParser, formats: tuple = RESULT_FORMATS,
                       default: tuple = ("csv",), what: str = "") -> None:
    """Add --results (the formats of the run's table) to parser `p`.

    Parameters
    ----------
    p : the parser
    formats : the formats offered (each of cosim.options.RESULT_FORMATS)
    default : the formats without the option
    what : the help's words after its list of formats
    """
    def chosen(text: str) -> tuple[str, ...]:
        got = result_formats(text)
        other = [fmt for fmt in got if fmt not in formats]
        if other:
            raise argparse.ArgumentTypeError(f"unknown result format '{other[0]}' "
                                             f"(one of {', '.join(formats)})")
        return got

    chosen.__name__ = "result formats"
    p.add_argument("--results", type=chosen, action=_Formats, default=default, metavar="FMT",
                   help=f"format of the results: {', '.join(formats)}; a comma list or repeated "
                        f"for several{what} (default: {','.join(default)})")


def add_unpacked_size_option(p: argparse.ArgumentParser) -> None:
    """Add --max-unpacked-size (the largest archive to unpack, bytes) to parser `p`."""
    p.add_argument("--max-unpacked-size", type=byte_count, default=MAX_UNPACKED_SIZE,
                   metavar="BYTES", help="refuse an SSP or FMU archive whose files would unpack "
                                         f"to more (default: {MAX_UNPACKED_SIZE}, 2 GiB)")


def result_names(csv: Path, formats) -> dict[str, str]:
    """The file name of each result format of a run into `csv`: the CSV's
    own, the others its name with their suffix (options.RESULT_SUFFIXES).

    Parameters
    ----------
    csv : the CSV's path
    formats : the chosen formats (of cosim.options.RESULT_FORMATS)

    Returns
    -------
    format -> file name, in the order of `formats`
    """
    return {fmt: csv.name if fmt == "csv" else csv.with_suffix(RESULT_SUFFIXES[fmt]).name
            for fmt in formats}


def stage_results(data, files, names: dict[str, str]) -> list[str]:
    """Write the run's table `data` in every format of `names` but csv (the
    recorder streams that) into the staging folder of `files`.

    Parameters
    ----------
    data : the run's table, a structured array
    files : the run's OutputFiles
    names : format -> file name (result_names')

    Returns
    -------
    the names written

    Raises
    ------
    OSError
        if a file cannot be written (its name in `filename`)
    """
    written = []
    for fmt, name in names.items():
        if fmt != "csv":
            cosim.results_files.write_results(data, files.staged(name), fmt)
            written.append(name)
    return written

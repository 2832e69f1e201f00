"""What the commands share: exit codes, the --format, --results and
--max-unpacked-size options, the engine's --events, --rate, --record-every
and --real-time, the result files of a run's table."""
from __future__ import annotations

import argparse
import signal
from pathlib import Path

from .. import cosim
from ..cosim import CoSimulationError, Interrupted
from ..cosim.options import MAX_UNPACKED_SIZE, RESULT_FORMATS, RESULT_SUFFIXES
from .argtypes import byte_count, figure_formats, positive, rate_assignment, result_formats, whole

__all__ = ["exit_code", "stopped_after_run", "add_format_option", "add_results_option",
           "add_unpacked_size_option", "add_engine_options", "engine_settings", "pacing_text",
           "result_names", "stage_results"]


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


def add_engine_options(p: argparse.ArgumentParser) -> None:
    """Add the engine's --events, --rate, --record-every and --real-time to parser `p`."""
    p.add_argument("--events", type=Path, default=None, metavar="FILE.toml",
                   help="timed events: [[event]] tables of time (s), set (a table "
                        "\"instance.variable\" = value) and an optional ramp (s), applied at the "
                        "first communication point at or after their time (docs/master.md) "
                        "(default: none)")
    p.add_argument("--rate", type=rate_assignment, action="append", metavar="INSTANCE=N",
                   help="the instance steps every N-th communication point (over N steps), its "
                        "outputs held in between; repeatable (default: every point, or the SSP's "
                        "rate annotation)")
    p.add_argument("--record-every", type=whole, default=1, metavar="N",
                   help="record every N-th communication point and the last (default: 1)")
    p.add_argument("--real-time", type=positive, nargs="?", const=1.0, default=None,
                   metavar="FACTOR",
                   help="pace the run to the wall clock, FACTOR simulated seconds per second "
                        "(1 if not given), and report how it kept up (default: as fast as it goes)")


def engine_settings(args, on_pacing) -> dict:
    """The RunOptions fields of the engine's options in parsed `args`.

    The events file is read here, so that a bad one is refused before
    anything is built or loaded.

    Parameters
    ----------
    args : the parsed args (add_engine_options')
    on_pacing : on_pacing(report), called with a paced run's report

    Raises
    ------
    CoSimulationError
        for a bad events file or an instance given two rates (one line)
    """
    rates = {}
    for instance, n in args.rate or []:
        if rates.setdefault(instance, n) != n:
            raise CoSimulationError(f"--rate: {instance} is given two rates, "
                                    f"{rates[instance]} and {n}")
    return {"events": cosim.read_events(args.events) if args.events is not None else None,
            "rates": rates or None, "record_every": args.record_every,
            "real_time": args.real_time, "on_pacing": on_pacing}


def pacing_text(report: dict) -> str:
    """A paced run's report (cosim.pacing.Pacer.report) in two lines."""
    ms = {k: 1e3 * report[k] for k in ("lateness_p50_s", "lateness_p90_s", "lateness_p99_s",
                                         "lateness_max_s", "min_slack_s")}
    return (f"real time x{report['factor']:g}: {report['points']} points in "
            f"{report['wall_time_s']:.3f} s wall, {report['late_points']} late "
            f"(smallest slack {ms['min_slack_s']:.3f} ms)\n"
            f"lateness at release: p50 {ms['lateness_p50_s']:.3f} ms, p90 "
            f"{ms['lateness_p90_s']:.3f} ms, p99 {ms['lateness_p99_s']:.3f} ms, max "
            f"{ms['lateness_max_s']:.3f} ms")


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

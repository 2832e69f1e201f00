"""`mgsta-cosim plot`: the three figures of run CSVs (ours or any with the
same columns), several overlaid in one figure per quantity."""
from __future__ import annotations

import argparse
from pathlib import Path

from .. import study
from ..cosim import CoSimulationError
from ..study.outputs import OutputError
from .argtypes import time_window
from .common import add_format_option

__all__ = ["OVERLAY", "PLOTTED", "cmd_plot", "register"]

OVERLAY = "overlay"
"""The figures' base name when several CSVs are overlaid."""
PLOTTED = "_plot"
"""Added to a CSV's base name where the figures of that name exist (the run's own)."""


def cmd_plot(args) -> int:
    """`plot` with parsed `args`: every CSV read (streamed, decimated) and
    checked, then the figures written into --out.

    Returns
    -------
    the exit code

    Raises
    ------
    CoSimulationError
        for bad input, before anything is written
    """
    labels = _labels(args.csv, args.label)
    read = {label: _read(path, args.window) for label, path in zip(labels, args.csv)}
    runs = {label: got.data for label, got in read.items()}
    reached = {label: got.reached for label, got in read.items()}
    out = args.out if args.out is not None else args.csv[0].parent
    name = _name(args.csv, out, args.format, args.force)
    title = _title(args.csv, labels)
    try:
        out.mkdir(parents=True, exist_ok=True)
        paths = study.plots.figures(runs, out, name, args.format, args.window, title,
                                     reached)
    except OSError as exc:
        raise OutputError(f"cannot write {exc.filename or out}: {exc.strerror or exc}") from None
    for path in paths:
        print(f"wrote {path}")
    return 0


def _name(paths: list[Path], out: Path, formats, force: bool) -> str:
    """The figures' base name: OVERLAY for several CSVs; for one, its stem,
    or `<stem>_plot` where a figure `<stem>_<figure>.<format>` is in `out`
    already (the run's own) unless `force`.

    Parameters
    ----------
    paths : the CSVs
    out : the figures' folder
    formats : the figures' formats
    force : --force: write over the existing figures
    """
    if len(paths) > 1:
        return OVERLAY
    stem = paths[0].stem
    taken = any((out / name).exists() for name in study.plots.figure_names(stem, formats))
    return f"{stem}{PLOTTED}" if taken and not force else stem


def _title(paths: list[Path], labels: list[str]) -> str:
    """The figures' title: one CSV's run record's title (provenance.record_title),
    else "file: NAME"; several CSVs' "runs: " and their labels.

    Parameters
    ----------
    paths : the CSVs
    labels : their labels (_labels)
    """
    if len(paths) > 1:
        return "runs: " + ", ".join(labels)
    return study.provenance.record_title(paths[0]) or f"file: {paths[0].name}"


def _labels(paths: list[Path], given: list[str] | None) -> list[str]:
    """The legend label of each CSV: `given`, else the file stems, else (two
    stems alike) `<parent folder>/<stem>`, else the paths as given.

    Parameters
    ----------
    paths : the CSVs
    given : one label per CSV, or None
    """
    if given is not None and len(given) != len(paths):
        raise CoSimulationError(f"--label given {len(given)} times for {len(paths)} CSV files "
                                "(give one label per CSV, in order)")
    labels = given or [p.stem for p in paths]
    if given is None and len(set(labels)) < len(labels):
        labels = [f"{p.resolve().parent.name}/{p.stem}" for p in paths]
    if given is None and len(set(labels)) < len(labels):
        labels = [str(p) for p in paths]
    twice = [label for label in labels if labels.count(label) > 1]
    if twice:
        raise CoSimulationError(f"two CSVs would have the label '{twice[0]}' "
                                "(give each a different --label)")
    return labels


def _read(path: Path, window: tuple[float, float] | None) -> study.plot_input.PlotInput:
    """The run CSV `path` as its figures draw it (streamed and decimated, see
    study.plot_input).

    Parameters
    ----------
    path : the run CSV
    window : the time (T0, T1), s: only the rows in it if given

    Raises
    ------
    CoSimulationError
        one line naming the file, for a file that is no run table, or with fewer
        than two rows (in the window)
    """
    if not path.is_file():
        raise CoSimulationError(f"{path}: no such file")
    got = study.plot_input.read_for_plot(path, window)
    if got.total < 2:
        raise CoSimulationError(f"{path}: {got.total} rows; the figures need at least 2")
    if got.rows < 2:
        raise CoSimulationError(f"--window {window[0]:g}:{window[1]:g} holds {got.rows} rows of "
                                f"{path} (its time runs from {got.first:g} to {got.last:g} s); "
                                "the figures need at least 2")
    return got


def register(sub) -> argparse.ArgumentParser:
    """Add the `plot` subcommand to subparsers `sub`; returns its parser."""
    p = sub.add_parser("plot", help="draw the three figures of run CSVs, several overlaid",
                       description="Draw the sliding variables, configuration and voltage "
                                   "figures of one run CSV or of several overlaid (colours: "
                                   "runs, line styles: components) into "
                                   "<out>/<name>_<figure>.<format>, where name is the CSV's "
                                   "file name without .csv (.mat, .parquet), or "
                                   f"'{OVERLAY}' for several. A run's own figures are never "
                                   f"overwritten: where they exist, name is '<name>{PLOTTED}' "
                                   "(unless --force). The title is the run record's "
                                   "(<name>.json beside the CSV) if there is one.")
    p.add_argument("csv", nargs="+", type=Path, metavar="CSV",
                   help="run CSV (as `run` writes it, or any CSV with the same columns, in any "
                        "order), or its .mat or .parquet (run --results); several are overlaid")
    p.add_argument("--out", type=Path, default=None,
                   help="folder for the figures (default: the folder of the first CSV)")
    add_format_option(p)
    p.add_argument("--window", type=time_window, default=None, metavar="T0:T1",
                   help="draw only the rows with T0 <= time <= T1, in s (default: the whole run)")
    p.add_argument("--label", action="append", default=None, metavar="NAME",
                   help="legend label of a CSV, once per CSV in their order (default: the "
                        "file names without .csv)")
    p.add_argument("--force", action="store_true",
                   help=f"write <name>_<figure> over existing figures of that name (default: "
                        f"<name>{PLOTTED}_<figure> where they exist)")
    p.set_defaults(func=cmd_plot)
    return p

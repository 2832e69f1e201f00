"""`mgsta-cosim plot`: the three figures of run CSVs (ours or any with the
same columns), several overlaid in one figure per quantity."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from .. import cosim, study
from ..cosim import CoSimulationError
from ..outputs import OutputError
from .common import add_format_option, time_window

if TYPE_CHECKING:
    import numpy as np

__all__ = ["OVERLAY", "cmd_plot", "register"]

OVERLAY = "overlay"
"""The figures' base name when several CSVs are overlaid."""


def cmd_plot(args) -> int:
    """`plot` with parsed `args`: every CSV read and checked, then the
    figures written into --out; the exit code (bad input raises
    CoSimulationError before anything is written)."""
    labels = _labels(args.csv, args.label)
    runs = {label: _read(path) for label, path in zip(labels, args.csv)}
    if args.window is not None:
        for path, data in zip(args.csv, runs.values()):
            _check_window(path, data, args.window)
    out = args.out if args.out is not None else args.csv[0].parent
    name = args.csv[0].stem if len(args.csv) == 1 else OVERLAY
    title = ("file: " if len(args.csv) == 1 else "files: ") + ", ".join(p.name for p in args.csv)
    try:
        out.mkdir(parents=True, exist_ok=True)
        paths = study.plots.figures(runs, out, name, args.format, args.window, title)
    except OSError as exc:
        raise OutputError(f"cannot write {exc.filename or out}: {exc.strerror or exc}") from None
    for path in paths:
        print(f"wrote {path}")
    return 0


def _labels(paths: list[Path], given: list[str] | None) -> list[str]:
    """The legend label of each CSV of `paths`: `given` (one per CSV), else
    the file stems, else (two stems alike) the paths as given."""
    if given is not None and len(given) != len(paths):
        raise CoSimulationError(f"--label given {len(given)} times for {len(paths)} CSV files "
                                "(give one label per CSV, in order)")
    labels = given or [p.stem for p in paths]
    if given is None and len(set(labels)) < len(labels):
        labels = [str(p) for p in paths]
    twice = [label for label in labels if labels.count(label) > 1]
    if twice:
        raise CoSimulationError(f"two CSVs would have the label '{twice[0]}' "
                                "(give each a different --label)")
    return labels


def _read(path: Path) -> np.ndarray:
    """The run table in CSV file `path`, with every column a figure needs
    (one line CoSimulationError naming the file otherwise)."""
    if not path.is_file():
        raise CoSimulationError(f"{path}: no such file")
    try:
        data = cosim.read_csv(path)
    except (ValueError, CoSimulationError) as exc:  # UnicodeDecodeError is a ValueError
        reason = " ".join(str(exc).replace(f"{path}: ", "").split())
        raise CoSimulationError(f"{path}: not a CSV table of numbers under a header of column "
                                f"names ({reason})") from None
    missing = study.plots.missing_columns(data)
    if missing:
        raise CoSimulationError(f"{path}: lacks the columns the figures need: {', '.join(missing)}")
    if len(data) < 2:
        raise CoSimulationError(f"{path}: {len(data)} rows; the figures need at least 2")
    return data


def _check_window(path: Path, data: np.ndarray, window: tuple[float, float]) -> None:
    """Refuse (CoSimulationError) a time `window` (T0, T1 in s) that holds
    fewer than two rows of run table `data`, read from `path`."""
    rows = len(study.plots.in_window(data, window))
    if rows < 2:
        t = data["time"]
        raise CoSimulationError(f"--window {window[0]:g}:{window[1]:g} holds {rows} rows of {path} "
                                f"(its time runs from {t[0]:g} to {t[-1]:g} s); the figures need "
                                "at least 2")


def register(sub) -> argparse.ArgumentParser:
    """Add the `plot` subcommand to subparsers `sub`; returns its parser."""
    p = sub.add_parser("plot", help="draw the three figures of run CSVs, several overlaid",
                       description="Draw the sliding variables, configuration and voltage "
                                   "figures of one run CSV or of several overlaid (colours: "
                                   "runs, line styles: components) into "
                                   "<out>/<name>_<figure>.<format>, where name is the CSV's "
                                   f"file name without .csv, or '{OVERLAY}' for several.")
    p.add_argument("csv", nargs="+", type=Path, metavar="CSV",
                   help="run CSV (as `run` writes it, or any CSV with the same columns, in any "
                        "order); several are overlaid")
    p.add_argument("--out", type=Path, default=None,
                   help="folder for the figures (default: the folder of the first CSV)")
    add_format_option(p)
    p.add_argument("--window", type=time_window, default=None, metavar="T0:T1",
                   help="draw only the rows with T0 <= time <= T1, in s (default: the whole run)")
    p.add_argument("--label", action="append", default=None, metavar="NAME",
                   help="legend label of a CSV, once per CSV in their order (default: the "
                        "file names without .csv)")
    p.set_defaults(func=cmd_plot)
    return p

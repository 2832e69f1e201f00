"""The results of a campaign in its folder.

- `runs.csv`: one row per run (id, seed, every sampled value, the metrics
  of METRICS, pass, status, message), appended and flushed as each run
  finishes, rewritten sorted by id at the end; floats are written with
  repr, so reading them back gives the same bits;
- `envelope.csv`: run id (-1: the nominal run) and ||s||(t) every
  ENVELOPE_STEP s, appended the same way (the envelope figure's data);
- `runs.parquet` (with `parquet`): runs.csv's table as Parquet, written at
  the end from the sorted rows (id, seed as int64, pass as bool, status,
  verdict and message as strings, every other column float64, or int64 if
  each of its values is an int), the same bits as runs.csv read back;
- `summary.txt`: counts, pass rate, percentiles of each metric, the worst run;
- figures: `envelope.png`, `histograms.png`, `sensitivity.png`.

A campaign over any SSP system has its own metrics, the statuses
SYSTEM_STATUSES, no envelope and no worst run: runs.csv, summary.txt and
histograms.png (`write_histograms`).
"""
from __future__ import annotations

import csv
import math
import os
import re
import time
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

from ..cosim import CoSimulationError
from ..cosim.results_files import parquet_modules
from ..design.certificate import VERDICTS
from ..study import verdict
from ..study.outputs import OutputError
from .region import REGION, region_axes, region_lines, region_points
from .runner import COMPLETED, ENVELOPE_STEP
from .spec import METRICS

__all__ = ["agg_pyplot", "RUNS", "RUNS_PARQUET", "write_runs_parquet", "ENVELOPE", "SUMMARY", "FIGURES",
           "HISTOGRAMS", "STATUSES", "SYSTEM_STATUSES", "CERTIFICATE_COLUMNS", "columns", "Table",
           "passes", "worst_run", "summary_text", "write_figures", "write_histograms",
           "histogram", "LOG_SPAN", "best_parameter"]

RUNS, ENVELOPE, SUMMARY = "runs.csv", "envelope.csv", "summary.txt"
SYNC_PERIOD = 1.0
"""At most how long (s) the rows appended to runs.csv and envelope.csv
wait before they are on the disk (one fsync a row would cost more than a
run)."""
RUNS_PARQUET = "runs.parquet"
"""runs.csv's table as Parquet (campaign --results parquet)."""
_TEXT_COLUMNS = ("status", "verdict", "message")
FIGURES = ("envelope.png", "histograms.png", "sensitivity.png")
HISTOGRAMS = FIGURES[1]
LOG_SPAN = 2.0
"""A histogram's x axis is logarithmic when its positive values span more
than this many decades."""
SENSITIVITY = ("floor_s", "reaching_time")
"""Metrics shown against the parameter that explains each best."""
PERCENTILES = (5, 50, 95)
STATUSES = (*verdict.STATUSES, "failed")
"""The statuses of a row of runs.csv: a run's verdict, or failed."""
SYSTEM_STATUSES = (COMPLETED, "failed")
"""The statuses of a row of a campaign over a system."""
REGION_STYLE = {verdict.CONVERGED: ("tab:green", "o", 10), verdict.NOT_CONVERGED: ("tab:orange", "s", 12),
                verdict.DIVERGED: ("tab:red", "x", 16), "failed": ("0.4", "+", 16)}
"""The colour, marker and size of each status in the region figure."""


CERTIFICATE_COLUMNS = ("certificate", "verdict")
"""The columns `campaign --certify` adds: the plant's (eq:FeasibCond) margin
and its verdict (design.certificate.VERDICTS)."""


def columns(parameters: list[str], certify: bool = False, metrics=METRICS) -> list[str]:
    """The header of runs.csv.

    Parameters
    ----------
    parameters : the sampled parameters
    certify : with the CERTIFICATE_COLUMNS (before message)
    metrics : the metrics' names (default METRICS)
    """
    extra = list(CERTIFICATE_COLUMNS) if certify else []
    return ["id", "seed", *parameters, *metrics, "pass", "status", *extra, "message"]


class Table:
    """runs.csv and envelope.csv in a campaign's folder: rows appended and
    flushed one by one (`append`), the rows already there read back and
    checked (`rows`, for resume). Never writes through a symbolic link
    (`check_links`, O_NOFOLLOW).

    Parameters
    ----------
    out : the folder
    parameters : the sampled parameters
    certify : with the CERTIFICATE_COLUMNS
    metrics : the metrics' names (default METRICS)
    statuses : the statuses of a row (default STATUSES)
    parquet : also runs.parquet, written at the end (write_runs_parquet)
    """

    def __init__(self, out: Path, parameters: list[str], certify: bool = False, metrics=METRICS,
                 statuses=STATUSES, parquet: bool = False):
        self.out = Path(out)
        self.parameters = list(parameters)
        self.header = columns(parameters, certify, metrics)
        self.statuses = statuses
        self.runs, self.envelope = self.out / RUNS, self.out / ENVELOPE
        self.parquet = parquet
        self._synced: dict[Path, float] = {}  # file -> when it was last fsynced (the first row: now)
        self._unsynced: set[Path] = set()

    def check_links(self, worst: str) -> None:
        """Check that no file of the campaign (nor the folder `worst`, nor a
        file in it) is a symbolic link.

        Raises
        ------
        OutputError
            (one line) if one is
        """
        names = [RUNS, RUNS_PARQUET, ENVELOPE, SUMMARY, *FIGURES, REGION, worst]
        paths = [self.out / name for name in names]
        if (self.out / worst).is_dir() and not (self.out / worst).is_symlink():
            paths += sorted((self.out / worst).iterdir())
        for path in paths:
            if path.is_symlink():
                raise OutputError(f"{path} is a symbolic link: a campaign never writes through "
                                  f"one (remove it, or use another --out)")

    def rows(self, count: int) -> tuple[dict[int, dict], dict[int, np.ndarray]]:
        """The rows of runs.csv by id and the envelope samples by id of the
        files there (empty if none), of a campaign of `count` runs; a torn
        last line (no newline yet) is left out.

        Raises
        ------
        CoSimulationError
            (one line naming the file and line) for anything else that is
            not what the campaign writes
        """
        rows, envelope = {}, {}
        lines = _lines(self.runs)
        if lines:
            header = next(csv.reader([lines[0]]))
            if header != self.header:
                raise CoSimulationError(f"{self.runs}: its columns are not this campaign's "
                                        f"(another spec?); use another --out")
        for number, text in enumerate(lines[1:], 2):
            where = f"{self.runs}, line {number}"
            try:
                (cells,) = csv.reader([text])
            except (csv.Error, ValueError):
                raise CoSimulationError(f"{where}: not a row of the campaign") from None
            if len(cells) != len(self.header):
                raise CoSimulationError(f"{where}: {len(cells)} fields, the header has "
                                        f"{len(self.header)}")
            row = _typed(dict(zip(self.header, cells)), where, self.statuses)
            _check_id(row["id"], 0, count, rows, where)
            rows[row["id"]] = row
        for number, text in enumerate(_lines(self.envelope), 1):
            where = f"{self.envelope}, line {number}"
            fields = text.rstrip("\n").split(",")
            run_id = _integer(fields[0], where)
            _check_id(run_id, -1, count, envelope, where)
            envelope[run_id] = np.array([_real(x, where) for x in fields[1:]])
        return rows, envelope

    def keep(self, rows: dict[int, dict], envelope: dict[int, np.ndarray]) -> None:
        """Replace runs.csv and envelope.csv (each atomically): what resume
        keeps, torn and orphan lines gone.

        Parameters
        ----------
        rows : the rows of runs.csv, by id
        envelope : the envelope samples, by id
        """
        self.rewrite([rows[i] for i in sorted(rows)])
        staged = self.envelope.with_suffix(".csv.tmp")
        with _open(staged, "w") as f:
            f.writelines(_envelope_line(i, s) for i, s in sorted(envelope.items()))
        os.replace(staged, self.envelope)

    def append(self, row: dict, s_norm: np.ndarray) -> None:
        """Append `s_norm` to envelope.csv, then `row` to runs.csv, each
        written out at once (a killed campaign keeps it) and on the disk
        within SYNC_PERIOD (fsync; `sync` at the end): a run is in runs.csv
        only once its envelope sample is written (resume redoes a row whose
        sample a crash of the machine lost).

        Parameters
        ----------
        row : the run's row, column -> value
        s_norm : its envelope sample (||s|| samples)
        """
        self.append_envelope(row["id"], s_norm)
        new = not self.runs.is_file() or self.runs.stat().st_size == 0
        with _open(self.runs, "a") as f:
            writer = csv.writer(f)
            if new:
                writer.writerow(self.header)
            writer.writerow([_text(row[c]) for c in self.header])
            self._write_out(f, self.runs)

    def append_envelope(self, run_id: int, s_norm: np.ndarray) -> None:
        """Append a run's ||s|| samples to envelope.csv, written out at once
        and on the disk within SYNC_PERIOD, as `append` (nothing if empty).

        Parameters
        ----------
        run_id : the run's id
        s_norm : its ||s|| samples
        """
        if len(s_norm):
            with _open(self.envelope, "a") as f:
                f.write(_envelope_line(run_id, s_norm))
                self._write_out(f, self.envelope)

    def sync(self) -> None:
        """Put on the disk what `append` wrote and has not put there yet
        (fsync envelope.csv, then runs.csv)."""
        for path in (self.envelope, self.runs):
            if path in self._unsynced and path.is_file():
                with _open(path, "a") as f:
                    os.fsync(f.fileno())
                self._synced[path] = time.monotonic()
        self._unsynced.clear()

    def _write_out(self, f, path: Path) -> None:
        """Flush the file `f` just appended to, and fsync it if `path` was
        last put on the disk SYNC_PERIOD ago or more (else `sync` does).

        Parameters
        ----------
        f : the file
        path : its path (envelope.csv or runs.csv)
        """
        f.flush()
        if time.monotonic() - self._synced.get(path, -math.inf) >= SYNC_PERIOD:
            os.fsync(f.fileno())
            self._synced[path] = time.monotonic()
            self._unsynced.discard(path)
        else:
            self._unsynced.add(path)

    def rewrite(self, rows: list[dict]) -> None:
        """Replace runs.csv by `rows` (sorted by id by the caller), atomically."""
        staged = self.runs.with_suffix(".csv.tmp")
        with _open(staged, "w") as f:
            writer = csv.writer(f)
            writer.writerow(self.header)
            writer.writerows([_text(row[c]) for c in self.header] for row in rows)
        os.replace(staged, self.runs)


def write_runs_parquet(path: Path, header: list[str], rows: list[dict]) -> Path:
    """Write the campaign table `rows` as Parquet at `path`, atomically
    (staged as path.tmp, then renamed; see the module for the column types).

    Parameters
    ----------
    path : the .parquet file
    header : the columns, in order (runs.csv's)
    rows : the rows, one dict per run

    Returns
    -------
    the path written

    Raises
    ------
    CoSimulationError
        (one line) if pyarrow is not installed
    """
    pa, pq = parquet_modules()
    arrays = []
    for name in header:
        values = [row[name] for row in rows]
        if name in _TEXT_COLUMNS:
            arrays.append(pa.array([str(v) for v in values], type=pa.string()))
        elif name == "pass":
            arrays.append(pa.array([bool(v) for v in values], type=pa.bool_()))
        elif name in ("id", "seed") or (values and all(type(v) is int for v in values)):
            arrays.append(pa.array(values, type=pa.int64()))
        else:
            arrays.append(pa.array([float(v) for v in values], type=pa.float64()))
    staged = path.with_name(path.name + ".tmp")
    pq.write_table(pa.Table.from_arrays(arrays, names=list(header)), staged)
    os.replace(staged, path)
    return path


def _open(path: Path, mode: str):
    """A file opened as text, never through a symbolic link.

    Parameters
    ----------
    path : the file
    mode : "a" or "w" (truncated)

    Raises
    ------
    OSError
        ELOOP if `path` is a symbolic link
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW | (os.O_APPEND if mode == "a" else os.O_TRUNC)
    return os.fdopen(os.open(path, flags, 0o644), mode, newline="")


def _envelope_line(run_id: int, s_norm: np.ndarray) -> str:
    """The envelope.csv line of a run.

    Parameters
    ----------
    run_id : the run's id
    s_norm : its ||s|| samples
    """
    return ",".join([str(run_id), *map(repr, np.asarray(s_norm, float).tolist())]) + "\n"


def _lines(path: Path) -> list[str]:
    """The lines of the UTF-8 text file `path` (none if it is missing) up
    to its last newline: a line torn by a kill is left out, so its run is
    done again.

    Raises
    ------
    CoSimulationError
        (one line) for a file that is no UTF-8 text
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except FileNotFoundError:
        return []
    with os.fdopen(fd, "rb") as f:
        data = f.read()
    data = data[:data.rfind(b"\n") + 1]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise CoSimulationError(f"{path}, line {line}: not UTF-8 text (not written by a "
                                f"campaign); use another --out") from None
    if "\0" in text:
        line = text[:text.index("\0")].count("\n") + 1
        raise CoSimulationError(f"{path}, line {line}: a NUL byte (not written by a campaign); "
                                f"use another --out")
    return text.splitlines(keepends=True)


_INTEGER = re.compile(r"-?[0-9]{1,19}")
_REAL = re.compile(r"[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]{1,4})?|-?inf|nan")


def _integer(text: str, where: str) -> int:
    """The whole number `text` (decimal digits).

    Parameters
    ----------
    text : a cell
    where : the file and line, named in the error

    Raises
    ------
    CoSimulationError
        if `text` is not one
    """
    if not _INTEGER.fullmatch(text):
        raise CoSimulationError(f"{where}: {text[:30]!r} is not a whole number")
    return int(text)


def _real(text: str, where: str) -> float:
    """The number `text` as the campaign writes it (repr).

    Parameters
    ----------
    text : a cell
    where : the file and line, named in the error

    Raises
    ------
    CoSimulationError
        if `text` is not one
    """
    if not _REAL.fullmatch(text):
        raise CoSimulationError(f"{where}: {text[:30]!r} is not a number")
    return float(text)


def _check_id(run_id: int, low: int, count: int, seen: dict, where: str) -> None:
    """Check a run id read back.

    Parameters
    ----------
    run_id : the id
    low, count : the ids allowed, [low, count)
    seen : the ids read so far (its keys)
    where : the file and line, named in the error

    Raises
    ------
    CoSimulationError
        unless `run_id` is in [low, count) and not in `seen`
    """
    if not low <= run_id < count:
        raise CoSimulationError(f"{where}: run id {run_id} is not one of this campaign's "
                                f"{low}..{count - 1} (another spec or --runs?)")
    if run_id in seen:
        raise CoSimulationError(f"{where}: run {run_id} is there twice")


def _text(value) -> str:
    """A cell: floats by repr (exact round trip), booleans as 1/0."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _typed(line: dict, where: str, statuses=STATUSES) -> dict:
    """A runs.csv line with its numbers as numbers (int if whole text).

    Parameters
    ----------
    line : the line, column -> text
    where : the file and line, named in the error
    statuses : the statuses a row may have

    Raises
    ------
    CoSimulationError
        (one line, at `where`) for a cell the campaign does not write
    """
    row = {}
    for key, text in line.items():
        if key == "message":
            row[key] = text
        elif key == "status":
            if text not in statuses:
                raise CoSimulationError(f"{where}: status {text[:30]!r} is none of "
                                        f"{', '.join(statuses)}")
            row[key] = text
        elif key == "verdict":
            if text not in VERDICTS:
                raise CoSimulationError(f"{where}: verdict {text[:30]!r} is none of "
                                        f"{', '.join(VERDICTS)}")
            row[key] = text
        elif key == "pass":
            if text not in ("0", "1"):
                raise CoSimulationError(f"{where}: pass {text[:30]!r} is neither 0 nor 1")
            row[key] = text == "1"
        elif key in ("id", "seed"):
            row[key] = _integer(text, where)
        else:
            row[key] = int(text) if _INTEGER.fullmatch(text) else _real(text, where)
    return row


def passes(metrics: dict, criteria: dict) -> bool:
    """Whether `metrics` meet every entry of `criteria`; a nan metric meets none.

    Parameters
    ----------
    metrics : METRICS key -> value
    criteria : metric -> {"max": bound, "min": bound}
    """
    for name, bounds in criteria.items():
        value = metrics[name]
        if math.isnan(value) or value > bounds.get("max", math.inf) \
                or value < bounds.get("min", -math.inf):
            return False
    return True


def worst_run(rows: list[dict]) -> dict | None:
    """The worst of `rows`: the largest steady sup||s|| among the runs
    that ran to the end (any verdict); None if none did."""
    ran = [r for r in rows if r["status"] in verdict.STATUSES and not math.isnan(r["steady_s"])]
    return max(ran, key=lambda r: (r["steady_s"], -r["id"])) if ran else None


def summary_text(rows: list[dict], parameters: list[str], criteria: dict, metrics=None,
                 condition: str | None = None) -> str:
    """summary.txt of a campaign.

    Parameters
    ----------
    rows : the campaign table
    parameters : the sampled parameters
    criteria : the pass criteria
    metrics : the metrics of a campaign over a system (None: the closed
        loop's METRICS, with its region of attraction and worst run)
    condition : the text of a system campaign's `pass` (None: none)
    """
    statuses = STATUSES if metrics is None else SYSTEM_STATUSES
    status = {s: sum(r["status"] == s for r in rows) for s in statuses}
    passed = sum(r["pass"] for r in rows)
    bounds = [f"{m} {op} {b:g}" for m, c in criteria.items()
              for op, b in (("<=", c.get("max")), (">=", c.get("min"))) if b is not None]
    bounds += [f"pass = {condition}"] if condition else []
    width = max([16, *(len(m) + 2 for m in metrics or ())])
    lines = [f"runs: {len(rows)} (" + ", ".join(f"{s} {n}" for s, n in status.items()) + ")",
             f"pass rate: {passed}/{len(rows)} = {100 * passed / max(len(rows), 1):.1f} %",
             "criteria: " + (", ".join(bounds) or "none"),
             "", f"{'metric':<{width}}" + "".join(f"{'p' + str(p):>12}" for p in PERCENTILES)
             + f"{'max':>12}{'n/a':>6}"]
    for name in metrics or METRICS:
        values = np.array([r[name] for r in rows], float)
        good = values[~np.isnan(values)]
        cells = (np.percentile(good, PERCENTILES).tolist() + [good.max()]) if good.size else \
            [math.nan] * (len(PERCENTILES) + 1)
        lines.append(f"{name:<{width}}" + "".join(f"{v:>12.4g}" for v in cells)
                     + f"{values.size - good.size:>6}")
    if metrics is not None:
        return "\n".join(lines) + "\n"
    region = region_lines(rows, parameters)
    if region:
        lines += ["", "region of attraction: the verdicts by distance from the origin", *region]
    worst = worst_run(rows)
    lines.append("")
    if worst is None:
        lines.append("worst run: none ran to the end")
    else:
        lines.append(f"worst run (largest steady_s): id {worst['id']}, status {worst['status']}")
        lines += [f"  {k} = {worst[k]!r}" for k in [*parameters, *METRICS]]
    return "\n".join(lines) + "\n"


def best_parameter(rows: list[dict], parameters: list[str], metric: str = "steady_s"):
    """The entry of `parameters` whose values explain `metric` best over
    the finished `rows`: the largest |Spearman rank correlation|.

    Parameters
    ----------
    rows : the campaign table
    parameters : the sampled parameters
    metric : the metric, a METRICS key (default "steady_s")

    Returns
    -------
    (name, rho), or (None, nan) if no parameter varies
    """
    ran = [r for r in rows if not math.isnan(r[metric])]
    best, best_rho = None, math.nan
    for name in parameters:
        x = np.array([r[name] for r in ran], float)
        y = np.array([r[metric] for r in ran], float)
        if len(ran) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
            continue
        rho = float(spearmanr(x, y).statistic)
        if best is None or abs(rho) > abs(best_rho):
            best, best_rho = name, rho
    return best, best_rho


def write_figures(out: Path, rows: list[dict], envelope: dict, parameters: list[str]) -> list[Path]:
    """Write FIGURES: the envelope of ||s||(t) over the runs of `envelope`
    (median and 5-95 % band, log scale, the nominal run -1 on top), the
    histograms of the metrics of `rows`, and floor_s and the reaching time
    (SENSITIVITY) each against the `parameters` entry that explains it best
    (best_parameter), failed runs marked; and REGION, the region of
    attraction, when the campaign samples two initial states or more.

    Parameters
    ----------
    out : the folder
    rows : the campaign table
    envelope : run id -> ||s|| samples every ENVELOPE_STEP s
    parameters : the sampled parameters

    Returns
    -------
    the paths of the figures
    """
    plt = agg_pyplot()
    out = Path(out)
    paths = [out / name for name in FIGURES]
    runs = [s for i, s in envelope.items() if i >= 0 and len(s)]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if runs:
        n = min(map(len, runs))
        stack = np.array([s[:n] for s in runs])
        t = np.arange(n) * ENVELOPE_STEP
        low, mid, high = np.nanpercentile(stack, (5, 50, 95), axis=0)
        ax.fill_between(t, low, high, alpha=0.3, label=f"5-95 % of {len(runs)} runs")
        ax.plot(t, mid, label="median")
    if -1 in envelope:
        nominal = envelope[-1]
        ax.plot(np.arange(len(nominal)) * ENVELOPE_STEP, nominal, "k", lw=0.9, label="nominal")
    ax.set(yscale="log", xlabel="time (s)", ylabel="‖s‖",  # plain text: no mathtext parser
           title="Envelope of ‖s‖(t)")
    ax.legend()
    ax.grid(alpha=0.3)
    _save(plt, fig, paths[0])
    _histograms(plt, paths[1], rows, METRICS)
    fig, axes = plt.subplots(1, len(SENSITIVITY), figsize=(6 * len(SENSITIVITY), 4))
    ok = np.array([bool(r["pass"]) for r in rows])
    for ax, metric in zip(axes, SENSITIVITY):
        name, rho = best_parameter(rows, parameters, metric)
        if name is not None:
            x = np.array([r[name] for r in rows], float)
            y = np.array([r[metric] for r in rows], float)
            ax.scatter(x[ok], y[ok], s=6, label="pass")
            ax.scatter(x[~ok], y[~ok], s=14, c="tab:red", marker="x", label="fail")
            ax.set(xlabel=name, title=f"{METRICS[metric]} against {name}\n"
                                      f"(Spearman rho {rho:+.2f}, the largest |rho|)")
            ax.legend(fontsize=8)
        ax.set(ylabel=METRICS[metric], yscale="log" if metric == "floor_s" else "linear")
        ax.grid(alpha=0.3)
    _save(plt, fig, paths[2])
    region = _region_figure(plt, out / REGION, rows, parameters)
    return paths + ([region] if region else [])


def write_histograms(out: Path, rows: list[dict], metrics) -> Path:
    """Write HISTOGRAMS: the histogram of each metric over `rows` (its
    finite values).

    Parameters
    ----------
    out : the folder
    rows : the campaign table
    metrics : the metrics' names

    Returns
    -------
    the figure's path
    """
    path = Path(out) / HISTOGRAMS
    _histograms(agg_pyplot(), path, rows, {name: name for name in metrics})
    return path


def _histograms(plt, path: Path, rows: list[dict], metrics: dict) -> None:
    """Draw the histograms of `metrics` (column -> title) over `rows` into `path`.

    Parameters
    ----------
    plt : matplotlib.pyplot
    path : the figure's file
    rows : the campaign table
    metrics : column -> the title of its histogram
    """
    fig, axes = plt.subplots(1, len(metrics), figsize=(3 * len(metrics), 3), squeeze=False)
    for ax, name in zip(axes[0], metrics):
        histogram(ax, np.array([r[name] for r in rows], float), metrics[name])
    _save(plt, fig, path)


def histogram(ax, values: np.ndarray, title: str) -> None:
    """Onto `ax`: the histogram of `values`, on a log x axis (log-spaced bins)
    when their positive values span more than LOG_SPAN decades, each value
    not drawn (nan, infinite, or zero or negative on a log axis) counted in
    the title.

    Parameters
    ----------
    ax : the matplotlib axes
    values : the metric of each run (nan: none)
    title : the metric's title
    """
    finite = values[np.isfinite(values)]
    positive = finite[finite > 0]
    log = bool(len(positive) >= 2 and np.log10(positive.max() / positive.min()) > LOG_SPAN)
    if log:
        bins = np.logspace(np.log10(positive.min()), np.log10(positive.max()), 21)
        ax.hist(positive, bins=bins)
        ax.set_xscale("log")
    else:
        ax.hist(finite, bins=20)
    left = [f"{len(finite) - len(positive)} <= 0"] if log and len(positive) < len(finite) else []
    left += [f"{len(values) - len(finite)} nan"] if len(finite) < len(values) else []
    notes = ["log x"] * log + [f"not shown: {', '.join(left)}"] * bool(left)
    ax.set_title(f"{title}\n({', '.join(notes)})" if notes else title, fontsize=8)


def _region_figure(plt, path: Path, rows: list[dict], parameters: list[str]) -> Path | None:
    """Draw the region of attraction: one panel per pair of sampled initial
    states (region.region_axes), each run a point at its initial state in
    the colour of its status.

    Parameters
    ----------
    plt : matplotlib.pyplot
    path : the figure's file (removed if the campaign samples fewer than
        two initial states: an older campaign's)
    rows : the campaign table
    parameters : the sampled parameters

    Returns
    -------
    `path`, or None if there is no figure to draw
    """
    pairs = region_axes(parameters)
    if not pairs:
        path.unlink(missing_ok=True)
        return None
    fig, axes = plt.subplots(1, len(pairs), figsize=(4.6 * len(pairs), 4.4), squeeze=False)
    for ax, (x, y) in zip(axes[0], pairs):
        for status, (xs, ys) in region_points(rows, x, y).items():
            colour, marker, size = REGION_STYLE[status]
            ax.scatter(xs, ys, c=colour, marker=marker, s=size, label=f"{status} ({len(xs)})")
        ax.set(xlabel=x, ylabel=y)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Region of attraction: each run's verdict at its initial state", fontsize=10)
    _save(plt, fig, path)
    return path


def agg_pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path) -> None:
    """Save a figure and close it.

    Parameters
    ----------
    plt : matplotlib.pyplot
    fig : the figure
    path : the file, written at 110 dpi
    """
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)

"""A run CSV read for its figures (`mgsta-cosim plot`): streamed, checked
and decimated, so a file of any length is drawn in bounded memory. A MAT or
Parquet file (`cosim.results_files`) is read whole, then its rows go the
same way, CHUNK at a time.

The file is read CHUNK lines at a time and only the columns a figure
needs (plots.COLUMNS) are kept. A row whose field count is not the
header's, a value that is not a number, a header the csv module refuses
or a file that is not UTF-8 is one line naming the file (and the line).

A run of up to FULL rows (in the time window, if one is given) is drawn
with every row. A longer one is cut into buckets of `size` consecutive
rows; of each bucket, for every drawn series (each column, ||s|| and each
|q_i - q_d,i|) the rows of its minimum and of its maximum are kept, so
every line keeps the extreme values of each bucket and looks as it does
with every row. `size` is the smallest power of 2 that makes at most
2 * BUCKETS buckets, doubling (merging bucket pairs) as the rows come:
between BUCKETS and 2 * BUCKETS buckets are kept.
"""
from __future__ import annotations

import csv
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..cosim.errors import CoSimulationError, shown
from ..cosim.results_files import read_results
from .metrics import REACHED
from .plots import COLUMNS

__all__ = ["BUCKETS", "CHUNK", "FULL", "NEEDED", "PlotInput", "read_for_plot", "series"]

FULL = 20000
"""The longest run drawn with every row (20 s at the paper's step)."""
BUCKETS = 250
"""The fewest buckets a long run is cut into (at most twice as many): a
line has at most 2 * len(series) points per bucket, its own minimum and
maximum among them."""
CHUNK = 8192
"""Lines read and parsed at a time."""
NEEDED = list(dict.fromkeys(c for columns in COLUMNS.values() for c in columns))
"""The columns the figures need, time first."""
_S = [NEEDED.index(f"controller.s[{i}]") for i in (1, 2, 3)]
"""Where s_1, s_2, s_3 are in NEEDED."""


@dataclass
class PlotInput:
    """A run CSV as the figures draw it: `data`, the kept rows (a structured
    array of the NEEDED columns, in file order); `index`, their row numbers
    among the rows drawn; `size`, the rows per bucket; `rows`, the rows
    drawn (in the window); `total`, the rows of the file; `first`, `last`,
    its first and last time (s, nan without rows); `reached`, the reaching
    time of all its rows (metrics.reaching_time)."""

    data: np.ndarray
    index: np.ndarray
    size: int
    rows: int
    total: int
    first: float
    last: float
    reached: float


def series(rows: np.ndarray) -> list[np.ndarray]:
    """The drawn series of `rows` (a 2-D array, the NEEDED columns in order):
    every column but time, ||s|| and |q_i - q_d,i| (i = 1..3)."""
    col = {name: rows[:, j] for j, name in enumerate(NEEDED)}
    s = [col[f"controller.s[{i}]"] for i in (1, 2, 3)]
    error = [np.abs(col[f"robot.q[{i}]"] - col[f"reference.qd[{i}]"]) for i in (1, 2, 3)]
    return [*(rows[:, j] for j in range(1, len(NEEDED))), np.sqrt(s[0]**2 + s[1]**2 + s[2]**2),
            *error]


def extremes(groups: np.ndarray, columns: list[np.ndarray]) -> np.ndarray:
    """The positions of the first minimum and the first maximum of each column
    in each run of equal `groups`, sorted, once each.

    Parameters
    ----------
    groups : the group of each row (ascending)
    columns : 1-D arrays, NaN left aside
    """
    starts = np.flatnonzero(np.r_[True, groups[1:] != groups[:-1]])
    ordinal = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(groups)]))
    found = []
    for values in columns:
        for reduce in (np.fmin, np.fmax):
            at = np.flatnonzero(values == reduce.reduceat(values, starts)[ordinal])
            first = np.ones(len(at), dtype=bool)
            first[1:] = ordinal[at][1:] != ordinal[at][:-1]
            found.append(at[first])
    return np.unique(np.concatenate(found))


def read_for_plot(path: Path, window: tuple[float, float] | None = None,
                  buckets: int = BUCKETS) -> PlotInput:
    """Read the run CSV `path` for the figures, decimated to between `buckets`
    and 2 * `buckets` buckets (see the module).

    Parameters
    ----------
    path : the run CSV (or .mat, .parquet: read_results')
    window : (T0, T1), s: only the rows with window[0] <= time <= window[1];
        None: all rows
    buckets : default BUCKETS

    Raises
    ------
    CoSimulationError
        (one line naming the file) for a file that is no such table or lacks a
        column
    """
    if Path(path).suffix.lower() in (".mat", ".parquet"):
        return _read_table(Path(path), window, buckets)
    try:
        with open(path, encoding="utf-8", newline="") as file:
            reader = csv.reader(file, strict=True)  # an unterminated quote is an error
            names = next(reader, None)
            if not names:
                raise _not_table(path, "no header")
            fields = _fields(path, names, file)
            return _read_rows(path, file, reader.line_num, len(names), fields, window, buckets)
    except UnicodeDecodeError:
        raise _not_table(path, "not UTF-8 text") from None
    except csv.Error as exc:
        raise _not_table(path, f"the header: {exc}") from None
    except OSError as exc:
        raise CoSimulationError(f"{path}: cannot read it ({exc.strerror or exc})") from None


def _read_table(path: Path, window, buckets: int) -> PlotInput:
    """A MAT or Parquet run table (read_results) as read_for_plot gives a CSV.

    Parameters
    ----------
    path : the file
    window : see `read_for_plot`
    buckets : see `read_for_plot`

    Raises
    ------
    CoSimulationError
        (one line naming the file) for a file that is no table or lacks a column
    """
    data = read_results(path)
    missing = [c for c in NEEDED if c not in data.dtype.names]
    if missing:
        raise CoSimulationError(f"{path}: lacks the columns the figures need: {', '.join(missing)}")
    rows = np.column_stack([data[c] for c in NEEDED]) if len(data) else np.empty((0, len(NEEDED)))
    return _decimated((rows[k:k + CHUNK] for k in range(0, len(rows), CHUNK)), window, buckets)


def _not_table(path: Path, reason: str) -> CoSimulationError:
    """The one line error: `path` is no run table, for `reason`.

    Parameters
    ----------
    path : the file
    reason : why not
    """
    return CoSimulationError(f"{path}: not a CSV table of numbers under a header of column "
                             f"names ({reason})")


def _fields(path: Path, names: list[str], file) -> list[int]:
    """The field index of each NEEDED column in the header.

    A header that lacks one over a first row that is not numbers is no table at all.

    Parameters
    ----------
    path : the file
    names : its header's names
    file : the open file (the first row is read from it)
    """
    missing = [c for c in NEEDED if c not in names]
    if missing:
        first = next((text.strip() for text in file if text.strip()), "")
        try:
            [float(field) for field in first.split(",") if first]
        except ValueError:
            raise _not_table(path, f"a first row of '{shown(first[:40])}'") from None
        raise CoSimulationError(f"{path}: lacks the columns the figures need: {', '.join(missing)}")
    twice = [c for c in NEEDED if names.count(c) > 1]
    if twice:
        raise CoSimulationError(f"{path}: the header names the column {twice[0]} twice")
    return [names.index(c) for c in NEEDED]


def _read_rows(path: Path, file, line: int, width: int, fields: list[int], window,
               buckets: int) -> PlotInput:
    """The rows of open `file` after its header, their `fields` parsed and decimated.

    Parameters
    ----------
    path : the file's path
    file : the open file
    line : the line the header ended on
    width : the number of fields of each row
    fields : the field indices parsed
    window : see `read_for_plot`
    buckets : see `read_for_plot`
    """
    def parsed():
        """The rows of the file, a 2-D array of the NEEDED columns a chunk."""
        nonlocal line
        while chunk := list(itertools.islice(file, CHUNK)):
            lines = [text for text in chunk if (start := text.lstrip()) and start[0] != "#"]
            if lines:
                if any(text.count(",") != width - 1 for text in lines):
                    _refuse(path, chunk, line, width, fields)
                try:
                    rows = np.loadtxt(lines, delimiter=",", usecols=fields, comments=None, ndmin=2)
                except ValueError:
                    _refuse(path, chunk, line, width, fields)
                yield rows
            line += len(chunk)

    return _decimated(parsed(), window, buckets)


def _decimated(chunks, window, buckets: int) -> PlotInput:
    """The PlotInput of the rows in `chunks`, decimated.

    Parameters
    ----------
    chunks : 2-D arrays of the NEEDED columns, the rows in order
    window : see `read_for_plot`
    buckets : see `read_for_plot`
    """
    kept, reaching = _Kept(buckets), _Reaching()
    total, first, last = 0, float("nan"), float("nan")
    for rows in chunks:
        if not len(rows):
            continue
        first = float(rows[0, 0]) if total == 0 else first
        total, last = total + len(rows), float(rows[-1, 0])
        reaching.add(rows)
        if window is not None:
            rows = rows[(rows[:, 0] >= window[0]) & (rows[:, 0] <= window[1])]
        kept.add(rows)
    view = np.ascontiguousarray(kept.rows_kept[:, :-1]).view([(c, "f8") for c in NEEDED])
    return PlotInput(view.reshape(-1), kept.rows_kept[:, -1].astype(np.int64), kept.size,
                     kept.count, total, first, last, reaching.time)


def _refuse(path: Path, chunk: list[str], line: int, width: int, fields: list[int]) -> None:
    """Raise the one line error for the first bad line of `chunk`: its field
    count is not `width`, or one of its `fields` is not a number.

    Parameters
    ----------
    path : the file
    chunk : lines of the file
    line : the line `chunk` follows
    width : the number of fields a line has
    fields : the field indices that must be numbers
    """
    for n, text in enumerate(chunk, line + 1):
        start = text.lstrip()
        if not start or start[0] == "#":
            continue
        parts = text.split(",")
        if len(parts) != width:
            raise CoSimulationError(f"{path} line {n}: {len(parts)} fields, the header has {width}")
        for j in fields:
            try:
                float(parts[j])
            except ValueError:
                raise CoSimulationError(f"{path} line {n}: '{shown(parts[j].strip()[:40])}' is "
                                        f"not a number") from None
    raise CoSimulationError(f"{path}: lines {line + 1} to {line + len(chunk)}: not numbers")


class _Kept:
    """The rows kept of those added so far (see the module), each with its
    row number as a last column."""

    def __init__(self, buckets: int):
        self.buckets, self.size, self.count = buckets, 1, 0
        self.rows_kept = np.empty((0, len(NEEDED) + 1))

    def add(self, rows: np.ndarray) -> None:
        """Add `rows` (the NEEDED columns), the next in the file."""
        if not len(rows):
            return
        numbers = np.arange(self.count, self.count + len(rows), dtype=np.float64)
        self.count += len(rows)
        while self.count > FULL and -(-self.count // self.size) > 2 * self.buckets:
            self.size *= 2
        both = np.concatenate([self.rows_kept, np.column_stack([rows, numbers])])
        groups = both[:, -1].astype(np.int64) // self.size
        self.rows_kept = both[extremes(groups, series(both[:, :-1]))]


class _Reaching:
    """metrics.reaching_time of the rows added so far, chunk by chunk: the
    time of the row after the last with ||s|| >= REACHED (`time`; the first
    time if there is none, nan if it is the last row)."""

    def __init__(self):
        self.time, self.pending = float("nan"), True

    def add(self, rows: np.ndarray) -> None:
        """Add `rows` (the NEEDED columns), the next in the file."""
        above = np.flatnonzero(np.linalg.norm(rows[:, _S], axis=1) >= REACHED)
        if len(above):
            after = above[-1] + 1
            self.pending = after == len(rows)
            self.time = float("nan") if self.pending else float(rows[after, 0])
        elif self.pending:
            self.time, self.pending = float(rows[0, 0]), False

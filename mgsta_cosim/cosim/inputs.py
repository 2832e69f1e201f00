"""Tables that drive unconnected inputs over time (`--input CSV`).

A table is a CSV file with a `time` column (non-decreasing) and one column
per driven input, named `instance.variable`. At a communication time t a
continuous Real input takes the linear interpolation between the rows
around t; a discrete Real, an Integer or a Boolean input takes the value
of the last row at or before t (`coupling.interpolated` decides).
Outside the table's time range the first (before) or last (after) row's
value is held: constant extrapolation.

A CSV file gets one clear line for what is wrong with it: empty, a row of
the wrong length, a name missing or twice, a cell that is not a number (`#` lines,
such as a run's closing note, are skipped).
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from .errors import CoSimulationError, shown
from .values import parse_number

__all__ = ["InputTable"]


class InputTable:
    """Time series of input values, by `instance.variable` name.

    Parameters
    ----------
    data : a structured array with a `time` field (s) and one field per input
    source : names the table in messages, default "input table"
    """

    def __init__(self, data: np.ndarray, source: str = "input table"):
        names = data.dtype.names or ()
        if "time" not in names:
            raise CoSimulationError(f"{source}: no 'time' column")
        self.time = np.asarray(data["time"], float).reshape(-1)
        if self.time.size == 0:
            raise CoSimulationError(f"{source}: no rows")
        if not np.all(np.isfinite(self.time)) or np.any(np.diff(self.time) < 0):
            raise CoSimulationError(f"{source}: the time column must be finite and non-decreasing")
        self.columns = {}
        for name in names:
            if name == "time":
                continue
            values = np.asarray(data[name], float).reshape(-1)
            if not np.all(np.isfinite(values)):
                raise CoSimulationError(f"{source}: column {shown(name)} holds a non-finite value")
            self.columns[name] = values
        self.source = source

    @classmethod
    def from_csv(cls, path: Path | str) -> "InputTable":
        """The table in the CSV file at `path`: a header of names, then rows of numbers.

        Raises
        ------
        CoSimulationError
            (one line) for a bad file
        """
        path = Path(path)
        if not path.is_file():
            raise CoSimulationError(f"input table not found: {path}")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            raise CoSimulationError(f"{path}: cannot be read as a UTF-8 text file") from None
        lines = _rows(text, str(path))
        if not lines:
            raise CoSimulationError(f"{path}: empty file (a header line "
                                    f"time,instance.variable,... is needed)")
        names = [name.strip() for name in lines[0][1]]
        if "" in names:
            raise CoSimulationError(f"{path}: column {names.index('') + 1} of the header has no name")
        twice = sorted({name for name in names if names.count(name) > 1})
        if twice:
            raise CoSimulationError(f"{path}: column {shown(twice[0])} appears more than once")
        data = np.empty(len(lines) - 1, dtype=[(name, float) for name in names])
        for k, (line, row) in enumerate(lines[1:]):
            data[k] = _numbers(row, names, f"{path}: line {line}")
        return cls(data, str(path))

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def sample(self, name: str, times: np.ndarray, interpolate: bool = True) -> np.ndarray:
        """Values of column `name` at `times`; held outside the table's time span.

        Parameters
        ----------
        name : the column, instance.variable
        times : s
        interpolate : linear interpolation if True (default), else the last row at or before t
        """
        values = self.columns[name]
        if interpolate:
            return np.interp(times, self.time, values)
        rows = np.searchsorted(self.time, times, side="right") - 1
        return values[np.clip(rows, 0, len(values) - 1)]


def _rows(text: str, source: str) -> list[tuple[int, list[str]]]:
    """(line number, cells) of each CSV row of `text` that is neither empty nor a `#` comment.

    Parameters
    ----------
    text : the CSV text
    source : names the file in the one-line error
    """
    reader = csv.reader(io.StringIO(text))
    rows = []
    try:
        for row in reader:
            if row and not row[0].lstrip().startswith("#"):
                rows.append((reader.line_num, row))
    except csv.Error as exc:
        raise CoSimulationError(f"{source}: line {reader.line_num} is not valid CSV ({exc})") from None
    return rows


def _numbers(row: list[str], names: list[str], context: str) -> tuple:
    """The cells of CSV `row` as numbers.

    Parameters
    ----------
    row : the cells
    names : the header's names
    context : file and line; starts the one-line CoSimulationError for a bad row
    """
    if len(row) != len(names):
        raise CoSimulationError(f"{context} has {len(row)} fields, the header {len(names)}")
    values = []
    for name, cell in zip(names, row):
        try:
            values.append(float(parse_number(cell)))
        except ValueError:
            raise CoSimulationError(f"{context}, column {shown(name)}: '{shown(cell.strip())}' "
                                    f"is not a number") from None
        except OverflowError:
            raise CoSimulationError(f"{context}, column {shown(name)}: "
                                    f"{shown(cell.strip()[:20])}... is too large for a double") from None
    return tuple(values)

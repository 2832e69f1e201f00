"""Tables that drive unconnected inputs over time (`--input CSV`).

A table is a CSV file with a `time` column (non-decreasing) and one column
per driven input, named `instance.variable`. At a communication time t a
continuous Real input takes the linear interpolation between the rows
around t; a discrete Real, an Integer or a Boolean input takes the value
of the last row at or before t (`coupling.interpolated` decides).
Outside the table's time range the first (before) or last (after) row's
value is held: constant extrapolation.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import CoSimulationError

__all__ = ["InputTable"]


class InputTable:
    """Time series of input values, by `instance.variable` name: `data` is
    a structured array with a `time` field (s) and one field per input;
    `source` names the table in messages."""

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
                raise CoSimulationError(f"{source}: column {name} holds a non-finite value")
            self.columns[name] = values
        self.source = source

    @classmethod
    def from_csv(cls, path: Path | str) -> "InputTable":
        path = Path(path)
        if not path.is_file():
            raise CoSimulationError(f"input table not found: {path}")
        try:
            data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", ndmin=1)
        except ValueError as exc:
            raise CoSimulationError(f"{path}: not a CSV table of numbers ({exc})") from None
        return cls(data, str(path))

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def sample(self, name: str, times: np.ndarray, interpolate: bool = True) -> np.ndarray:
        """Values of column `name` at `times` (s): linear interpolation if
        `interpolate`, else the last row at or before t; held outside."""
        values = self.columns[name]
        if interpolate:
            return np.interp(times, self.time, values)
        rows = np.searchsorted(self.time, times, side="right") - 1
        return values[np.clip(rows, 0, len(values) - 1)]

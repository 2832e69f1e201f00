"""Recording a run: the table of rows in memory and its CSV stream.

The run loop hands the recorder the master's row of values at every
communication point; the recorder keeps the recorded columns in a table
and, with an output file, appends complete rows to it every CHUNK rows,
ending it with a `# stopped ...` note when the run stops early.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .csv_files import CsvWriter

__all__ = ["Recorder", "CHUNK", "as_structured"]

CHUNK = 1000
"""Rows written to the output file at a time."""


class Recorder:
    """Rows t_0 ... t_N of the recorded columns, streamed to CSV if asked."""

    def __init__(self, times: np.ndarray, columns: list[str], slots: np.ndarray,
                 output_file: Path | str | None = None):
        """times: the communication points (s); columns: the recorded names;
        slots: where each column's value sits in the master's row;
        output_file: CSV file to stream to (None: memory only)."""
        self.columns, self.slots = columns, slots
        self.data = np.empty((len(times), len(columns) + 1))
        self.data[:, 0] = times
        self.done = 0      # rows recorded
        self.written = 0   # rows written to the file
        self.writer = CsvWriter(output_file, ["time", *columns]) if output_file is not None else None

    def record(self, k: int, row: np.ndarray) -> None:
        """Take row k (at t_k) from the master's `row` of values."""
        np.take(row, self.slots, out=self.data[k, 1:])
        self.done = k + 1
        if self.writer is not None and self.done - self.written >= CHUNK:
            self.writer.write(self.data[self.written:self.done])
            self.written = self.done

    def last_time(self, default: float) -> float:
        """Time of the last recorded row (s), `default` if none was."""
        return float(self.data[self.done - 1, 0]) if self.done else default

    def finish(self, note: str | None, start_time: float) -> np.ndarray:
        """Write what is left and close the file, with `note` as the closing
        `# stopped after t = ... s: note` line if the run stopped early
        (start_time, s, is the time named when no row was recorded).
        Returns the rows recorded, as a structured array."""
        if self.writer is not None:
            self.writer.write(self.data[self.written:self.done])
            self.written = self.done
            if note is not None:
                self.writer.note(f"stopped after t = {self.last_time(start_time):.9g} s: {note}")
            self.writer.close()
        return as_structured(self.data[:self.done], self.columns)


def as_structured(data: np.ndarray, columns: list[str]) -> np.ndarray:
    """`data`, a 2-D float array (time first, then `columns`), as a structured array
    with fields `time` and the column names (a view, no copy when contiguous)."""
    dtype = np.dtype([("time", "f8")] + [(c, "f8") for c in columns])
    return np.ascontiguousarray(data).view(dtype).reshape(-1)

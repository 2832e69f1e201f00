"""Recording a run: the table of rows in memory, or its CSV stream.

The run loop hands the recorder the master's row of values at every
communication point. Without an output file the recorder keeps the whole
table in memory, allocated up front; a table larger than MEMORY_LIMIT is
refused before anything runs, with the size it would need. With an output
file it holds one chunk only (CHUNK rows, whatever the number of steps),
appends complete rows to the file every CHUNK rows and at least every
FLUSH_SECONDS, and ends the file with a `# stopped ...` note when the run
stops early; the table it returns is then the file read back (exact: the
values are written as round-trip reprs) plus any row the file could not
take. Once a complete run's file is closed, and before it is read back,
`on_complete(rows)` is called: it may move the file into place (returning
its new path, read back from there), which is then final whatever happens
to the read-back.
"""
from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from .csv_files import CsvWriter, CsvWriteError, read_csv, table
from .errors import CoSimulationError

__all__ = ["Recorder", "CHUNK", "FLUSH_SECONDS", "MEMORY_LIMIT", "as_structured", "table_size"]

CHUNK = 1000
"""Rows held and written to the output file at a time."""
FLUSH_SECONDS = 1.0
"""The output file receives the rows recorded at least this often (s)."""
MEMORY_LIMIT = 4 * 2**30
"""Largest table (bytes) held in memory: a bigger one is refused up front
(without an output file) or not read back (with one)."""


def table_size(rows: int, columns: int) -> int:
    """Bytes of a table of float64 columns.

    Parameters
    ----------
    rows : the number of rows
    columns : the number of columns (time included)

    Returns
    -------
    rows * columns * 8
    """
    return rows * columns * 8


def _bytes(n: int) -> str:
    """`n` bytes, readably (e.g. '480 GB')."""
    for unit in ("bytes", "kB", "MB", "GB", "TB", "PB"):
        if n < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return ""  # pragma: no cover - the loop returns


class Recorder:
    """Rows t_0 ... t_N of the recorded columns, in memory or streamed to CSV."""

    def __init__(self, n_rows: int, columns: list[str], slots: np.ndarray,
                 output_file: Path | str | None = None,
                 on_complete: Callable[[int], Path | None] | None = None):
        """An empty table, in memory or as a CSV file with its header.

        Parameters
        ----------
        n_rows : the rows the run will record (N + 1)
        columns : the recorded names
        slots : where each column's value sits in the master's row
        output_file : CSV file to stream to (None: the whole table in memory)
        on_complete : on_complete(rows), called once the output file holds every
            row of a complete run and is closed, before it is read back; returns
            the file's new path if it moved it, else None

        Raises
        ------
        CoSimulationError
            if the table cannot be held or the file cannot be written
        """
        self.columns, self.slots = columns, slots
        self.on_complete = on_complete
        width = len(columns) + 1
        if output_file is None:
            need = table_size(n_rows, width)
            if need > MEMORY_LIMIT:
                raise CoSimulationError(
                    f"the result table would need {_bytes(need)} in memory ({n_rows} rows x "
                    f"{width} columns x 8 bytes), more than the limit of {_bytes(MEMORY_LIMIT)}: "
                    f"give an output file to stream the rows to, or fewer steps or variables")
            self.writer = None
        else:
            self.writer = CsvWriter(output_file, ["time", *columns])
        self.data = np.empty((n_rows if output_file is None else min(CHUNK, n_rows), width))
        self.done = 0       # rows recorded
        self.base = 0       # row index of data[0] (streaming: the first row not yet written)
        self.last_t = None  # time of the last row recorded (s)
        self.file_t = None  # time of the last row in the output file (s)
        self.unwritten = np.empty((0, width))  # rows a failed write did not take
        self.flushed_at = time.monotonic()

    def record(self, k: int, t: float, row: np.ndarray) -> None:
        """Take row k from the master's `row` of values.

        Parameters
        ----------
        k : the row's step index
        t : its time, s
        row : the master's row of values

        Raises
        ------
        CsvWriteError
            if the output file cannot take the rows
        """
        line = self.data[k - self.base]
        line[0] = t
        np.take(row, self.slots, out=line[1:])
        self.done, self.last_t = k + 1, t
        self._flush_if_due()

    def advance(self, done: int, t: float) -> None:
        """The compiled step loop wrote rows up to done - 1 into `data`: take them as `record` does.

        It flushes to the output file when the chunk is full or FLUSH_SECONDS passed.

        Parameters
        ----------
        done : one past the last row written
        t : the last row's time, s

        Raises
        ------
        CsvWriteError
            if the file cannot take them
        """
        if done > self.done:
            self.done, self.last_t = done, t
        self._flush_if_due()

    def _flush_if_due(self) -> None:
        """Flush to the output file (if any) when the chunk is full or
        FLUSH_SECONDS have passed since the last flush."""
        if self.writer is not None and (self.done - self.base == len(self.data)
                                        or time.monotonic() - self.flushed_at >= FLUSH_SECONDS):
            self.flush()

    def flush(self) -> None:
        """Append the rows not yet written to the output file (if any).

        Raises
        ------
        CsvWriteError
            if it cannot take them (the rows it did not take are kept for the result)
        """
        if self.writer is None:
            return
        pending = self.data[:self.done - self.base]
        self.base, self.flushed_at = self.done, time.monotonic()
        try:
            self.writer.write(pending)
        except CsvWriteError as exc:
            self._taken(pending[:exc.rows])
            self.unwritten = pending[exc.rows:].copy()
            raise
        self._taken(pending)

    def _taken(self, rows: np.ndarray) -> None:
        """Note that `rows` reached the output file (its last time, s)."""
        if len(rows):
            self.file_t = float(rows[-1, 0])

    def last_time(self, default: float) -> float:
        """Time of the last recorded row (s), `default` if none was; with an
        output file, of the last row in the file."""
        if self.writer is not None:
            return default if self.file_t is None else self.file_t
        return float(self.last_t) if self.done else default

    def finish(self, note: str | None, start_time: float, stopped: bool = True) -> np.ndarray:
        """Write what is left and close the file, with `note` as the closing comment line if given.

        The line is `# stopped after t = ... s: note` if `stopped`, else `# note`;
        without a note (the run is complete) it then calls on_complete, and reads
        the file back from where that left it.

        Parameters
        ----------
        note : the closing comment, or None
        start_time : s, the time named when no row was recorded
        stopped : whether the note says where the run stopped, default True

        Returns
        -------
        the rows recorded, as a structured array
        """
        if self.writer is None:
            return as_structured(self.data[:self.done], self.columns)
        try:
            self.flush()
        except CsvWriteError:
            pass  # the run is over; the rows not taken are in the result
        if note is not None:
            text = f"stopped after t = {self.last_time(start_time):.9g} s: {note}" if stopped else note
            self.writer.note(text)
        self.writer.close()
        if note is None and not len(self.unwritten) and self.on_complete:
            self.writer.path = Path(self.on_complete(self.done) or self.writer.path)
        return as_structured(np.concatenate([self._read_back(), self.unwritten]), self.columns)

    def _read_back(self) -> np.ndarray:
        """The rows in the output file, as a 2-D array (none, with a warning,
        if the file is no regular file or its table would exceed MEMORY_LIMIT)."""
        path, width = self.writer.path, len(self.columns) + 1
        need = table_size(self.done, width)
        if need > MEMORY_LIMIT or not path.is_file():
            why = "not a regular file" if need <= MEMORY_LIMIT else f"{_bytes(need)} as a table"
            warnings.warn(f"the rows are in {path} only, the result holds none of them ({why})",
                          stacklevel=4)
            return np.empty((0, width))
        return table(read_csv(path))


def as_structured(data: np.ndarray, columns: list[str]) -> np.ndarray:
    """`data` as a structured array with fields `time` and the column names.

    A view, no copy when contiguous.

    Parameters
    ----------
    data : a 2-D float array, time first, then `columns`
    columns : the column names
    """
    dtype = np.dtype([("time", "f8")] + [(c, "f8") for c in columns])
    return np.ascontiguousarray(data).view(dtype).reshape(-1)

"""Writing recorded tables as CSV, at once or row by row as a run goes.

Names are quoted per RFC 4180 when they need it (FMI allows `m[1,2]`: a
name holding a comma, a double quote, a line break or `#` is written in
double quotes, an inner quote doubled), and `read_csv` reads them back.
Values are written as Python's shortest round-trip repr writes them and
read back exactly, both in compiled C++ where it can be (float_text.py),
else by Python's repr and NumPy's loadtxt. Rows are written as whole
lines with plain `os.write` calls: a write that
fails part-way (a full or read-only file system, a file size limit) is cut
back to the last complete row, so the file never ends in half a line.
"""
from __future__ import annotations

import csv
import io
import os
import warnings
from pathlib import Path

import numpy as np

from .errors import CoSimulationError
from .float_text import format_rows, parse_rows

__all__ = ["CsvWriter", "CsvWriteError", "write_csv", "read_csv", "table", "quote"]

_SPECIAL = (",", '"', "\r", "\n", "#")


class CsvWriteError(CoSimulationError):
    """The output file could not be written: `reason` (the system's word,
    e.g. 'No space left on device'); `rows` of the rows handed to the
    failed write did reach the file, complete."""

    def __init__(self, path: Path, reason: str, rows: int = 0):
        """The error of a failed write to `path`.

        Parameters
        ----------
        path : the file
        reason : why it could not be written
        rows : complete rows of the failed write kept in the file, default 0
        """
        super().__init__(f"cannot write {path}: {reason}")
        self.reason, self.rows = reason, rows


def quote(name: str) -> str:
    """`name` as a CSV field (RFC 4180): in double quotes, inner quotes
    doubled, if it holds a comma, a quote, a line break or `#`, or begins
    or ends with a space; as it is otherwise.

    Parameters
    ----------
    name : a column name

    Returns
    -------
    the field as written in the header
    """
    if any(c in name for c in _SPECIAL) or name != name.strip():
        return '"' + name.replace('"', '""') + '"'
    return name


class CsvWriter:
    """A CSV file written as a run goes: the header of column names first,
    then rows appended as whole lines (every value as Python's shortest
    round-trip repr, so reading it back is exact), and, if the run stopped
    early, a closing `# ...` line that says where and why."""

    def __init__(self, path: Path | str, names: list[str]):
        """Create `path` (and its folder) and write the header of `names`.

        Parameters
        ----------
        path : the CSV file
        names : the column names

        Raises
        ------
        CsvWriteError
            (one line) if that fails
        """
        self.path = Path(path)
        self.size = 0          # bytes of complete lines in the file
        self.failed = False    # a write failed: nothing more is written but the note
        self.fd = None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
        except OSError as exc:
            raise CsvWriteError(self.path, exc.strerror or str(exc)) from None
        try:
            self._append((",".join(quote(n) for n in names) + "\n").encode("utf-8"))
        except CsvWriteError:
            self.close()
            raise

    def _append(self, data: bytes) -> None:
        """Write `data` (whole lines) at the end.

        Raises
        ------
        CsvWriteError
            on failure, after cutting the file back to its last complete line
        """
        done = 0
        view = memoryview(data)
        try:
            while done < len(data):
                done += os.write(self.fd, view[done:])
        except OSError as exc:
            keep = data.rfind(b"\n", 0, done) + 1
            try:
                os.ftruncate(self.fd, self.size + keep)
                os.lseek(self.fd, self.size + keep, os.SEEK_SET)
            except OSError:
                pass  # not a regular file: nothing to cut
            self.size += keep
            self.failed = True
            raise CsvWriteError(self.path, exc.strerror or str(exc),
                              rows=data.count(b"\n", 0, keep)) from None
        self.size += len(data)

    def write(self, rows: np.ndarray) -> None:
        """Append `rows`, a 2-D float array with one column per name (nothing once a write failed).

        Raises
        ------
        CsvWriteError
            if the file cannot take them
        """
        if len(rows) and not self.failed:
            text = format_rows(rows) if rows.dtype == np.float64 else None
            if text is None:  # no compiled float text: Python's repr, the same bytes
                text = "".join(",".join(map(repr, r)) + "\n" for r in rows.tolist()).encode()
            self._append(text)

    def note(self, text: str) -> None:
        """Append `text` as a comment line `# ...` (skipped by read_csv), only
        where there is room (never part of it: the note
        closes a run that stopped, so its own failure is not raised)."""
        try:
            self._append(("# " + " ".join(text.split()) + "\n").encode("utf-8"))
        except CsvWriteError:
            pass

    def close(self) -> None:
        """Close the file."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def table(data: np.ndarray) -> np.ndarray:
    """`data`, a structured array of float64 fields, as a plain 2-D array (a view)."""
    return data.view(np.float64).reshape(len(data), -1) if len(data) else np.empty((0, len(data.dtype)))


def write_csv(data: np.ndarray, path: Path) -> Path:
    """Write `data` to `path` as CSV with a header of its field names.

    Parameters
    ----------
    data : a structured array
    path : the CSV file

    Returns
    -------
    the path written
    """
    writer = CsvWriter(path, list(data.dtype.names))
    try:
        writer.write(table(data))
    finally:
        writer.close()
    return writer.path


def read_csv(path: Path) -> np.ndarray:
    """Read the CSV at `path` (written by write_csv or CsvWriter) back into a
    structured array.

    One float64 field per column; the header's names are taken verbatim
    (RFC 4180 quoting undone), `#` lines are skipped.

    Raises
    ------
    CoSimulationError
        (one line) for rows of another width than the header, or a header the
        csv module refuses
    """
    with open(path, "rb") as file:
        data = file.read()
    line, _, rest = data.partition(b"\n")
    if b'"' in line or b"\r" in line:  # quoted names: the csv module reads the header
        names, rest = _quoted_header(path, data)
    else:
        names = next(csv.reader([line.decode("utf-8")]), None)
    if not names:
        raise CoSimulationError(f"{path}: no header of column names")
    rows = parse_rows(rest, len(names))
    if rows is None or not rest.isascii():
        text = rest.decode("utf-8")  # text that is not UTF-8 is refused, as it was
    if rows is None:  # not plain rows (or no compiled float text): NumPy reads and judges them
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # a header without rows
            rows = np.loadtxt(io.StringIO(text, newline=""), delimiter=",", comments="#",
                              ndmin=2)
    if rows.size and rows.shape[1] != len(names):
        raise CoSimulationError(f"{path}: {rows.shape[1]} fields a row, the header has "
                                f"{len(names)}")
    dtype = np.dtype([(name, "f8") for name in names])
    return np.ascontiguousarray(rows.reshape(-1, len(names))).view(dtype).reshape(-1)


def _quoted_header(path: Path, data: bytes) -> tuple[list[str] | None, bytes]:
    """The header of the CSV `data` read by the csv module (quoted names,
    line breaks in them), and the bytes after it.

    Parameters
    ----------
    path : the file, named in the error
    data : its bytes

    Returns
    -------
    (the names, None for no header; the bytes after the header)

    Raises
    ------
    CoSimulationError
        (one line) for a header the csv module refuses
    """
    lines = data.splitlines(keepends=True)
    taken = [0]

    def feed():
        for line in lines:
            taken[0] += len(line)
            yield line.decode("utf-8")
    try:
        names = next(csv.reader(feed(), strict=True), None)
    except csv.Error as exc:
        raise CoSimulationError(f"{path}: not a CSV header of column names ({exc})") from None
    return names, data[taken[0]:]

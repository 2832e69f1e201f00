"""Writing recorded tables as CSV, at once or row by row as a run goes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["CsvWriter", "write_csv", "read_csv", "table"]


class CsvWriter:
    """A CSV file written as a run goes: the header of column names first,
    then rows appended and flushed chunk by chunk (every value as Python's
    shortest round-trip repr, so reading it back is exact), and, if the run
    stopped early, a closing `# ...` line that says where and why."""

    def __init__(self, path: Path | str, names: list[str]):
        """Create `path` (and its folder) and write the header of `names`."""
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = open(self.path, "w", encoding="utf-8", newline="")
        self.file.write(",".join(names) + "\n")
        self.file.flush()

    def write(self, rows: np.ndarray) -> None:
        """Append `rows`, a 2-D float array with one column per name."""
        if len(rows):
            self.file.write("".join(",".join(map(repr, r)) + "\n" for r in rows.tolist()))
            self.file.flush()

    def note(self, text: str) -> None:
        """Append `text` as a comment line `# ...` (skipped by read_csv)."""
        self.file.write("# " + " ".join(text.split()) + "\n")
        self.file.flush()

    def close(self) -> None:
        """Close the file."""
        self.file.close()


def table(data: np.ndarray) -> np.ndarray:
    """`data`, a structured array of float64 fields, as a plain 2-D array (a view)."""
    return data.view(np.float64).reshape(len(data), -1) if len(data) else np.empty((0, len(data.dtype)))


def write_csv(data: np.ndarray, path: Path) -> Path:
    """Write `data`, a structured array, to `path` as CSV with a header of
    its field names. Returns the path written."""
    writer = CsvWriter(path, list(data.dtype.names))
    writer.write(table(data))
    writer.close()
    return writer.path


def read_csv(path: Path) -> np.ndarray:
    """Read the CSV at `path` (written by write_csv or CsvWriter) back into
    a structured array, one float64 field per column."""
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="", ndmin=1)

"""Writing recorded tables as CSV."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def write_csv(data: np.ndarray, path: Path) -> Path:
    """Write a structured array as CSV with a header of its field names,
    full double precision (17 significant digits)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = data.view(np.float64).reshape(len(data), -1) if len(data) else np.empty((0, len(data.dtype)))
    np.savetxt(path, table, delimiter=",", header=",".join(data.dtype.names), comments="", fmt="%.17g")
    return path


def read_csv(path: Path) -> np.ndarray:
    """Read a CSV written by write_csv back into a structured array."""
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="", ndmin=1)

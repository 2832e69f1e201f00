"""A run's table as a MAT v5 or a Parquet file, and any of the three
result formats (CSV, MAT, Parquet) read back (`read_results`).

- MAT (MATLAB 5, `scipy.io.savemat`): one 1-D double variable per column,
  named as MATLAB accepts (`matlab_names`), and `names`, a cell array of two
  columns pairing each MATLAB name with the column's name as recorded
  ("robot.q[1]", `time` first), in the table's order;
- Parquet (pyarrow, the optional extra mgsta-cosim[parquet]): one float64
  column per column of the table, named as it is.

Both hold the float64 values themselves, so a table read back from either is
bit for bit the CSV's (whose values are round-trip reprs).
"""
from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import numpy as np
import scipy.io

from .csv_files import read_csv
from .errors import CoSimulationError, shown

__all__ = ["NAME_MAP", "MATLAB_LENGTH", "PARQUET_MISSING", "matlab_names",
           "write_mat", "write_parquet", "write_results", "read_results", "parquet_problem",
           "parquet_modules"]

NAME_MAP = "names"
"""The MAT file's variable pairing the MATLAB names with the recorded names."""
MATLAB_LENGTH = 63
"""The longest MATLAB variable name (namelengthmax)."""
PARQUET_MISSING = "Parquet needs pyarrow: install mgsta-cosim[parquet] (pip install pyarrow)"
"""The one line when pyarrow is not installed."""
_MATLAB_KEYWORDS = frozenset(
    "break case catch classdef continue else elseif end for function global if otherwise "
    "parfor persistent return spmd switch try while".split())
_NOT_NAME = re.compile(r"[^A-Za-z0-9_]+")


def matlab_names(names: list[str]) -> list[str]:
    """A MATLAB variable name for each of `names`, unique, in order.

    Each run of characters other than ASCII letters, digits and _ becomes _,
    leading and trailing _ are dropped (robot.q[1] -> robot_q_1); a name not
    starting with a letter gets x_ before it (an empty one is x), a MATLAB
    keyword an _ after it; it is cut to MATLAB_LENGTH characters; a name taken already (or
    NAME_MAP) gets _2, _3, ... (within the length).

    Parameters
    ----------
    names : the column names

    Returns
    -------
    the MATLAB names, one per column
    """
    taken = {NAME_MAP}
    chosen = []
    for name in names:
        base = _NOT_NAME.sub("_", name).strip("_")
        if not base[:1].isalpha():
            base = "x" + ("_" + base if base else "")
        if base in _MATLAB_KEYWORDS:
            base += "_"
        base = base[:MATLAB_LENGTH]
        candidate, n = base, 1
        while candidate in taken:
            n += 1
            suffix = f"_{n}"
            candidate = base[:MATLAB_LENGTH - len(suffix)] + suffix
        taken.add(candidate)
        chosen.append(candidate)
    return chosen


def write_mat(data: np.ndarray, path: Path | str) -> Path:
    """Write the table `data` as a MAT v5 file (see the module).

    Parameters
    ----------
    data : a structured array of float64 fields (a run's table)
    path : the .mat file

    Returns
    -------
    the path written
    """
    names = list(data.dtype.names)
    short = matlab_names(names)
    pairs = np.empty((len(names), 2), dtype=object)
    pairs[:, 0], pairs[:, 1] = short, names
    columns = {m: np.ascontiguousarray(data[n], dtype=np.float64) for m, n in zip(short, names)}
    scipy.io.savemat(path, {**columns, NAME_MAP: pairs}, format="5", oned_as="column")
    return Path(path)


def parquet_problem() -> str | None:
    """PARQUET_MISSING if pyarrow cannot be imported, else None."""
    return None if importlib.util.find_spec("pyarrow") else PARQUET_MISSING


def parquet_modules():
    """pyarrow and pyarrow.parquet.

    Raises
    ------
    CoSimulationError
        PARQUET_MISSING if pyarrow is not installed
    """
    if parquet_problem():
        raise CoSimulationError(PARQUET_MISSING)
    import pyarrow
    import pyarrow.parquet
    return pyarrow, pyarrow.parquet


def write_parquet(data: np.ndarray, path: Path | str) -> Path:
    """Write the table `data` as a Parquet file, one float64 column per
    field, named as it is.

    Parameters
    ----------
    data : a structured array of float64 fields
    path : the .parquet file

    Returns
    -------
    the path written

    Raises
    ------
    CoSimulationError
        PARQUET_MISSING if pyarrow is not installed
    """
    pa, pq = parquet_modules()
    names = list(data.dtype.names)
    arrays = [pa.array(np.ascontiguousarray(data[n], dtype=np.float64)) for n in names]
    pq.write_table(pa.Table.from_arrays(arrays, names=names), path)
    return Path(path)


def write_results(data: np.ndarray, path: Path | str, fmt: str) -> Path:
    """Write the table `data` to `path` in the result format `fmt`.

    Parameters
    ----------
    data : a structured array of float64 fields
    path : the file
    fmt : "mat" or "parquet" (of options.RESULT_FORMATS but csv, which the
        recorder streams)

    Returns
    -------
    the path written
    """
    return {"mat": write_mat, "parquet": write_parquet}[fmt](data, path)


def read_results(path: Path | str) -> np.ndarray:
    """The table in the result file `path` (.csv, .mat or .parquet, by its
    suffix) as read_csv gives it: a structured array, one float64 field per
    column under its recorded name, in the file's order.

    Parameters
    ----------
    path : the file

    Returns
    -------
    the structured array

    Raises
    ------
    CoSimulationError
        (one line naming the file) for another suffix, or a file that is no
        table of that format
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return read_csv(path)
    if suffix in (".mat", ".parquet") and not path.is_file():
        raise CoSimulationError(f"{path}: cannot read it (no such file)")
    if suffix == ".mat":
        names, columns = _mat_columns(path)
    elif suffix == ".parquet":
        names, columns = _parquet_columns(path)
    else:
        raise CoSimulationError(f"{path}: not a result file (.csv, .mat or .parquet)")
    twice = [name for name in names if names.count(name) > 1]
    if twice:
        raise CoSimulationError(f"{path}: the column {shown(twice[0])} is named twice")
    lengths = {len(c) for c in columns}
    if len(lengths) > 1:
        raise CoSimulationError(f"{path}: its columns have different lengths")
    rows = np.column_stack(columns) if columns else np.empty((0, 0))
    return _table_of(rows, names)


def _table_of(rows: np.ndarray, names: list[str]) -> np.ndarray:
    """`rows`, a 2-D float array, as a structured array with fields `names`.

    Parameters
    ----------
    rows : one column per name
    names : the field names

    Returns
    -------
    the structured array (contiguous)
    """
    dtype = np.dtype([(name, "f8") for name in names])
    return np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, len(names)).view(dtype).reshape(-1)


def _mat_columns(path: Path) -> tuple[list[str], list[np.ndarray]]:
    """The recorded names and columns of a MAT file written by write_mat.

    Parameters
    ----------
    path : the file

    Raises
    ------
    CoSimulationError
        (one line) for a file that is no such MAT file
    """
    try:
        content = scipy.io.loadmat(path)
    except OSError as exc:
        raise CoSimulationError(f"{path}: cannot read it ({exc.strerror or exc})") from None
    except (scipy.io.matlab.MatReadError, ValueError, TypeError, NotImplementedError, EOFError,
            IndexError, KeyError, UnicodeDecodeError) as exc:
        raise CoSimulationError(f"{path}: not a MAT v5 file ({shown(str(exc))})") from None
    pairs = content.get(NAME_MAP)
    if pairs is None or pairs.ndim != 2 or pairs.shape[1] != 2 or pairs.dtype != object:
        raise CoSimulationError(f"{path}: no '{NAME_MAP}' cell array pairing MATLAB names "
                                f"with the recorded names")
    names, columns = [], []
    for short, name in pairs:
        short, name = _text(short), _text(name)
        column = content.get(short)
        if column is None or not np.issubdtype(column.dtype, np.floating):
            raise CoSimulationError(f"{path}: '{NAME_MAP}' names {short}, which is no "
                                    f"double variable of the file")
        names.append(name)
        columns.append(column.astype(np.float64, copy=False).reshape(-1))
    return names, columns


def _text(cell) -> str:
    """A string of a loaded cell array (scipy gives a 1-element array of
    str, or an empty array for '')."""
    return str(cell[0]) if cell.size else ""


def _parquet_columns(path: Path) -> tuple[list[str], list[np.ndarray]]:
    """The names and columns of a Parquet file of numbers.

    Parameters
    ----------
    path : the file

    Raises
    ------
    CoSimulationError
        (one line) for a file that is no Parquet table of numbers, or without pyarrow
    """
    pa, pq = parquet_modules()
    try:
        loaded = pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        raise CoSimulationError(f"{path}: not a Parquet file ({shown(str(exc))})") from None
    columns = []
    for name, column in zip(loaded.column_names, loaded.columns):
        if not (pa.types.is_floating(column.type) or pa.types.is_integer(column.type)):
            raise CoSimulationError(f"{path}: column {name} is {column.type}, not numbers")
        columns.append(column.to_numpy().astype(np.float64, copy=False))
    return list(loaded.column_names), columns


"""The CSV's float text in C++: rows of float64 written exactly as Python's
`repr` writes each value (the shortest text that reads back to the same
double), and such rows read back, both about ten times faster than Python.

The C++ (float_text.cpp) is compiled on first use by `compiler.cached_library`
(into the same private cache as the step loop). Where it cannot be (no
compiler, a failed compile, a library that does not load), `format_rows` and
`parse_rows` return None once asked and the callers use Python's repr and
NumPy's loadtxt, which give the same bytes and the same values.
"""
from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from .compiler import CompileError, cache_dir, cached_library, compiler

__all__ = ["SOURCE", "WIDEST", "library", "format_rows", "parse_rows"]

SOURCE = Path(__file__).with_name("float_text.cpp")
WIDEST = 25
"""Bytes a value takes at most, its comma or line end included."""

_LOADED: dict = {}  # (compiler, cache folder) -> CDLL or None


def library():
    """The compiled float text library for the current compiler and cache
    folder (a ctypes CDLL), or None where it cannot be compiled or loaded."""
    key = (compiler(), str(cache_dir()))
    if key not in _LOADED:
        try:
            lib = ctypes.CDLL(str(cached_library(SOURCE)))
            fmt, parse = lib.mgsta_format_rows, lib.mgsta_parse_rows
        except (CompileError, OSError, AttributeError):
            lib = None
        else:
            fmt.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_long, ctypes.c_void_p]
            parse.argtypes = [ctypes.c_char_p, ctypes.c_long, ctypes.c_long, ctypes.c_void_p,
                              ctypes.c_long]
            fmt.restype = parse.restype = ctypes.c_long
        _LOADED[key] = lib
    return _LOADED[key]


def format_rows(rows: np.ndarray) -> bytes | None:
    """`rows` as CSV lines, every value as `repr` writes it, comma-separated.

    Parameters
    ----------
    rows : a 2-D float array

    Returns
    -------
    the lines (each ending in a line feed), or None without the library
    """
    lib = library()
    if lib is None:
        return None
    data = np.ascontiguousarray(rows, dtype=np.float64)
    out = np.empty(data.size * WIDEST + len(data), dtype=np.uint8)
    size = lib.mgsta_format_rows(data.ctypes.data, len(data), data.shape[1], out.ctypes.data)
    return out[:size].tobytes()


def parse_rows(text: bytes, columns: int) -> np.ndarray | None:
    """The rows of CSV lines `text` of `columns` plain values each, `#` lines skipped.

    Parameters
    ----------
    text : the lines (the last one may lack its line feed)
    columns : fields a row

    Returns
    -------
    a (rows, columns) float array, or None without the library or for text
    that is not plain such rows (another width, blank lines, spaces, words
    but inf and nan): the caller reads it its usual way
    """
    lib = library()
    if lib is None or columns < 1:
        return None
    most = text.count(b"\n") + 1
    out = np.empty((most, columns))
    rows = lib.mgsta_parse_rows(text, len(text), columns, out.ctypes.data, most)
    return None if rows < 0 else out[:rows]

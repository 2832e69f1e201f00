"""The compiled CSV float text (float_text.cpp): every value is written
with the bytes of Python's own repr (checked against repr itself on random
bit patterns of every exponent, normals, integers up to 2**53, decimals and
the edge cases), read back bit for bit, and text that is not plain rows is
left to NumPy's loadtxt, so read_csv reads it as before; a CsvWriter without
the compiled library writes the same bytes."""
import csv
import io
import math
import shutil
import struct

import numpy as np
import pytest

from mgsta_cosim.cosim import CoSimulationError, float_text, read_csv
from mgsta_cosim.cosim import csv_files
from mgsta_cosim.cosim.csv_files import CsvWriter

pytestmark = pytest.mark.skipif(not (shutil.which("g++") or shutil.which("c++")),
                                reason="no C++ compiler for the float text")

EDGES = [0.0, -0.0, 5e-324, -5e-324, 1e-320, 2.2250738585072014e-308, 2.225073858507201e-308,
         1.7976931348623157e308, -1.7976931348623157e308, 1e16, 9999999999999998.0, 1e15,
         1e-4, 1e-5, 0.00011, 9.999999999999999e-05, 0.1 + 0.2, 0.1, 1 / 3, 2.0**53,
         2.0**53 + 2, -(2.0**53), 1.0, -1.0, 100.0, 123456789012345678.0, 1e22, 1e23, 5e-5,
         1.5e300, 1e-300, math.inf, -math.inf, math.nan, -math.nan]


def test_the_float_text_is_compiled_where_there_is_a_cpp_compiler():
    assert float_text.library() is not None


def corpus() -> np.ndarray:
    """Values of every kind, as one column."""
    rng = np.random.default_rng(24)
    values = [rng.integers(0, 2**64, size=300_000, dtype=np.uint64).view(np.float64),
              rng.standard_normal(100_000) * 10.0 ** rng.integers(-30, 30, 100_000),
              rng.integers(-2**53, 2**53, size=50_000).astype(float),
              np.arange(-50_000, 50_000) / 10.0 ** rng.integers(0, 20, 100_000),
              np.array(EDGES), 10.0 ** np.arange(-323, 309), 2.0 ** np.arange(-1074, 1024)]
    return np.concatenate(values).reshape(-1, 1)


def reprs(rows: np.ndarray) -> bytes:
    """The CSV lines of `rows` written by Python's repr (an independent writer)."""
    return "".join(",".join(map(repr, row)) + "\n" for row in rows.tolist()).encode()


def test_every_value_is_written_as_repr_writes_it():
    values = corpus()
    written = float_text.format_rows(values).decode().splitlines()
    expected = [repr(v) for v in values[:, 0].tolist()]
    assert len(written) == len(expected)
    assert [(e, w) for e, w in zip(expected, written) if e != w] == []


def test_rows_are_comma_separated_lines_as_the_python_writer_writes_them():
    rows = np.random.default_rng(5).standard_normal((300, 7)) ** 3
    rows[3, 2], rows[4, 0], rows[5, 6] = -0.0, math.inf, math.nan
    assert float_text.format_rows(rows) == reprs(rows)


def bits(array: np.ndarray) -> list:
    """The float64 bit patterns of `array` (nan, -0.0 told apart)."""
    return [struct.pack("<d", v) for v in array.ravel().tolist()]


def test_written_rows_read_back_bit_for_bit():
    values = corpus()
    values = values[~np.isnan(values[:, 0])]  # nan reads back as the one nan repr writes
    rows = values[: len(values) // 4 * 4].reshape(-1, 4)
    back = float_text.parse_rows(float_text.format_rows(rows), 4)
    assert back.shape == rows.shape
    assert bits(back) == bits(rows)


def test_nan_reads_back_as_nan_and_comment_lines_are_skipped():
    back = float_text.parse_rows(b"nan,-inf\n# stopped after t = 1 s: why\n1.5,-0.0", 2)
    assert math.isnan(back[0, 0]) and back[0, 1] == -math.inf
    assert bits(back[1]) == bits(np.array([1.5, -0.0]))


@pytest.mark.parametrize("text", [
    b"1.0,2.0,3.0\n", b"1.0\n", b"1.0,2.0\n\n3.0,4.0\n", b"1.0, 2.0\n", b"+1.0,2.0\n",
    b"1.0,2.0\r\n", b"infinity,2.0\n", b"1e,2.0\n", b"1.0,2.0 # note\n", b'"1.0",2.0\n',
    b"-nan,1.0\n", b",1.0\n"])
def test_text_that_is_not_plain_rows_is_left_to_the_caller(text):
    assert float_text.parse_rows(text, 2) is None


@pytest.mark.filterwarnings("ignore:loadtxt")
@pytest.mark.parametrize("body", [
    "0,1\n1,2\n", "0, 1\n\n1,2\r\n", "+1,2\n# note\n3,4 # late note\n", "1e5,-0.0\n", "",
    "# only a note\n"])
def test_read_csv_reads_as_loadtxt_does(tmp_path, body):
    path = tmp_path / "t.csv"
    path.write_bytes(b"time,x\n" + body.encode())
    expected = np.loadtxt(body.splitlines(), delimiter=",", comments="#", ndmin=2)
    got = read_csv(path)
    assert got.dtype.names == ("time", "x")
    assert bits(np.column_stack([got["time"], got["x"]])) == bits(expected.reshape(-1, 2))


def test_a_row_of_another_width_is_still_refused(tmp_path):
    path = tmp_path / "wide.csv"
    path.write_text("time,x\n0,1,2\n")
    with pytest.raises(CoSimulationError, match="3 fields a row, the header has 2"):
        read_csv(path)


def test_the_writer_writes_the_same_bytes_without_the_compiled_library(tmp_path, monkeypatch):
    rows = np.concatenate([corpus()[:40_000].reshape(-1, 8),
                           np.random.default_rng(1).standard_normal((100, 8))])
    fast = CsvWriter(tmp_path / "fast.csv", [f"c{i}" for i in range(8)])
    fast.write(rows)
    fast.close()
    monkeypatch.setattr(csv_files, "format_rows", lambda rows: None)
    slow = CsvWriter(tmp_path / "slow.csv", [f"c{i}" for i in range(8)])
    slow.write(rows)
    slow.close()
    written = (tmp_path / "fast.csv").read_bytes()
    assert written == (tmp_path / "slow.csv").read_bytes()
    assert written == b"c0,c1,c2,c3,c4,c5,c6,c7\n" + reprs(rows)


@pytest.mark.parametrize("header", ['time,"a,b"\n', 'time,"two\nlines"\n', "time,x\r\n",
                                    "time,x\r", 'time,"say ""hi"""\n'])
def test_quoted_headers_are_read_by_the_csv_module(tmp_path, header):
    path = tmp_path / "q.csv"
    path.write_bytes(header.encode() + b"1.5,-2.0\n# note\n3.0,4.0\n")
    names = next(csv.reader(io.StringIO(header, newline="")))
    got = read_csv(path)
    assert list(got.dtype.names) == names
    assert got[names[1]].tolist() == [-2.0, 4.0]


def test_a_file_that_is_not_utf8_is_refused_as_before(tmp_path):
    path = tmp_path / "latin.csv"
    path.write_bytes(b"time,x\n0,1\n# caf\xe9\n")
    with pytest.raises(UnicodeDecodeError):
        read_csv(path)

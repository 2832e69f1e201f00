"""Results as MAT v5 and Parquet (issue #23, item 5): a run's table written
as CSV, MAT and Parquet reads back bit for bit the same from each, by
scipy.io.loadmat and pandas.read_parquet (readers of their own, not ours),
and by read_results; MATLAB names are valid, unique and mapped back."""
import re

import numpy as np
import pandas
import pytest
import scipy.io

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, System, read_csv,
                               simulate_system, write_csv)
from mgsta_cosim.cosim import results_files
from mgsta_cosim.cosim.results_files import (MATLAB_LENGTH, NAME_MAP, matlab_names, read_results,
                                             write_mat, write_parquet)

MATLAB_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
KEYWORDS = {"break", "case", "catch", "classdef", "continue", "else", "elseif", "end", "for",
            "function", "global", "if", "otherwise", "parfor", "persistent", "return", "spmd",
            "switch", "try", "while"}


def bits(column):
    return np.ascontiguousarray(column, dtype=np.float64).view(np.uint64)


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    """A run's CSV streamed by the recorder (int.x, g.y, and the parameter g.k)."""
    fmus = built_fmus()
    loop = System("Loop", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])],
                  [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                  {"base": {"int.x0": 1.0, "g.k": -0.3}}, stop_time=2.0)
    path = tmp_path_factory.mktemp("run") / "loop.csv"
    data = simulate_system(loop, 2.0, 0.01, output_file=path,
                           record=["int.x", "g.y", "g.u", "g.k"])
    return path, data


def test_mat_and_parquet_read_back_bit_for_bit_as_the_csv(run_csv, tmp_path):
    path, data = run_csv
    from_csv = read_csv(path)
    write_mat(data, tmp_path / "loop.mat")
    write_parquet(data, tmp_path / "loop.parquet")
    mat = scipy.io.loadmat(tmp_path / "loop.mat")
    pairs = [(str(a[0]), str(b[0])) for a, b in mat[NAME_MAP]]
    assert [original for _, original in pairs] == list(from_csv.dtype.names)
    assert pairs[:2] == [("time", "time"), ("int_x", "int.x")]
    frame = pandas.read_parquet(tmp_path / "loop.parquet")
    assert list(frame.columns) == list(from_csv.dtype.names)
    for short, original in pairs:
        assert mat[short].shape == (len(from_csv), 1) and mat[short].dtype == np.float64
        assert np.array_equal(bits(mat[short][:, 0]), bits(from_csv[original]))
        assert np.array_equal(bits(frame[original].to_numpy()), bits(from_csv[original]))
    # the run's values themselves: x_n = (1 - 0.003)^n, g.k recorded as the parameter
    assert np.allclose(from_csv["int.x"], 0.997 ** np.arange(201), rtol=1e-13, atol=0)
    assert set(from_csv["g.k"]) == {-0.3}


@pytest.mark.parametrize("suffix", [".csv", ".mat", ".parquet"])
def test_read_results_gives_read_csv_s_table(run_csv, tmp_path, suffix):
    path, data = run_csv
    target = tmp_path / f"loop{suffix}"
    {".csv": write_csv, ".mat": write_mat, ".parquet": write_parquet}[suffix](data, target)
    got, expected = read_results(target), read_csv(path)
    assert got.dtype == expected.dtype
    assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))


def test_awkward_values_survive_each_format(tmp_path):
    names = ["time", "a.q[1]", "a.m[1,2]", 'a."quoted"']
    values = np.array([[0.0, -0.0, 5e-324, np.inf], [0.1 + 0.2, np.nan, -np.inf, 1e308],
                       [1 / 3, 2.0**-1074, -1.7976931348623157e308, 7.0]])
    data = np.ascontiguousarray(values).view([(n, "f8") for n in names]).reshape(-1)
    write_csv(data, tmp_path / "t.csv")
    write_mat(data, tmp_path / "t.mat")
    write_parquet(data, tmp_path / "t.parquet")
    expected = read_csv(tmp_path / "t.csv")
    assert np.array_equal(expected.view(np.uint64), values.view(np.uint64).reshape(-1))
    for suffix in (".mat", ".parquet"):
        got = read_results(tmp_path / f"t{suffix}")
        assert got.dtype.names == tuple(names)
        assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))


def test_matlab_names_of_awkward_names():
    names = ["time", "robot.q[1]", "robot.q_1", "1st.x", "m[1,2]", "end", "names", "_x_",
             "ünï.côde", "a" * 70, "a" * 70 + "b", "", "robot.q[1] "]
    assert matlab_names(names) == [
        "time", "robot_q_1", "robot_q_1_2", "x_1st_x", "m_1_2", "end_", "names_2", "x",
        "n_c_de", "a" * 63, "a" * 61 + "_2", "x_2", "robot_q_1_3"]


@pytest.mark.parametrize("seed", range(3))
def test_matlab_names_are_valid_unique_and_short(seed):
    rng = np.random.default_rng(seed)
    alphabet = list("ab1._[], é") + ["end", "names", "x"]
    names = ["".join(rng.choice(alphabet, size=rng.integers(0, 40))) for _ in range(300)]
    chosen = matlab_names(names)
    assert len(set(chosen)) == len(chosen) and NAME_MAP not in chosen
    assert all(MATLAB_NAME.fullmatch(n) and len(n) <= MATLAB_LENGTH and n not in KEYWORDS
               for n in chosen)


def test_a_mat_file_keeps_colliding_names_apart(tmp_path):
    names = ["time", "robot.q[1]", "robot.q_1", "names"]
    values = np.arange(12, dtype=np.float64).reshape(3, 4)
    data = values.view([(n, "f8") for n in names]).reshape(-1)
    write_mat(data, tmp_path / "c.mat")
    mat = scipy.io.loadmat(tmp_path / "c.mat")
    assert mat["robot_q_1"][:, 0].tolist() == [1.0, 5.0, 9.0]
    assert mat["robot_q_1_2"][:, 0].tolist() == [2.0, 6.0, 10.0]
    assert mat["names_2"][:, 0].tolist() == [3.0, 7.0, 11.0]
    assert read_results(tmp_path / "c.mat").dtype.names == tuple(names)


def test_other_files_are_one_line(tmp_path):
    (tmp_path / "r.txt").write_text("x")
    with pytest.raises(CoSimulationError, match=r"r.txt: not a result file \(.csv, .mat or "):
        read_results(tmp_path / "r.txt")
    scipy.io.savemat(tmp_path / "plain.mat", {"a": np.zeros(3)})
    with pytest.raises(CoSimulationError, match="plain.mat: no 'names' cell array"):
        read_results(tmp_path / "plain.mat")
    twice = np.empty((2, 2), dtype=object)
    twice[:, 0], twice[:, 1] = ["a", "b"], ["x.y", "x.y"]
    scipy.io.savemat(tmp_path / "twice.mat", {"a": np.zeros(2), "b": np.ones(2), NAME_MAP: twice})
    with pytest.raises(CoSimulationError, match="twice.mat: the column x.y is named twice"):
        read_results(tmp_path / "twice.mat")
    (tmp_path / "bad.mat").write_bytes(b"not a MAT file " * 20)
    with pytest.raises(CoSimulationError, match="bad.mat: not a MAT v5 file"):
        read_results(tmp_path / "bad.mat")
    with pytest.raises(CoSimulationError, match=r"gone.mat: cannot read it \(no such file\)"):
        read_results(tmp_path / "gone.mat")
    (tmp_path / "bad.parquet").write_bytes(b"not parquet")
    with pytest.raises(CoSimulationError, match="bad.parquet: not a Parquet file") as caught:
        read_results(tmp_path / "bad.parquet")
    assert "\n" not in str(caught.value)


def test_without_pyarrow_parquet_is_one_line_naming_the_extra(tmp_path, monkeypatch):
    monkeypatch.setattr(results_files.importlib.util, "find_spec",
                        lambda name: None if name == "pyarrow" else object())
    data = np.zeros(2, dtype=[("time", "f8")])
    with pytest.raises(CoSimulationError, match=r"install mgsta-cosim\[parquet\]"):
        write_parquet(data, tmp_path / "x.parquet")
    assert not (tmp_path / "x.parquet").exists()

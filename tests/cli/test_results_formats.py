"""Start values, recording and result formats of `simulate` and `run`
(issue #23, items 1 and 5): simulate --set changes a start value (against
the closed form of the tests' C FMUs), a bad one is one line and exit 2
before any step; --results csv,mat,parquet writes each file, read back
by scipy.io.loadmat and pandas bit for bit as the CSV; without csv the CSV
is not moved in; run --record adds the named variables to the study's
columns; plot draws a .mat or .parquet as it draws the CSV."""
import numpy as np
import pandas
import pytest
import scipy.io

from c_fmus import built_fmus
from mgsta_cosim.cli import argtypes
from mgsta_cosim.cosim import Component, Connection, System, read_csv, write_csv, write_ssp
from mgsta_cosim.cosim.results_files import NAME_MAP, write_mat, write_parquet
from mgsta_cosim.study import plot_input
from mgsta_cosim.study.runner import STUDY_COLUMNS

H = 0.1


@pytest.fixture(scope="module")
def ssp(tmp_path_factory):
    """x' = k x: Integrator int (x0) fed by Gain g (k) of its x; x_n = x0 (1 + h k)^n."""
    fmus = built_fmus()
    loop = System("Loop", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])],
                  [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                  {"base": {"int.x0": 1.0, "g.k": -0.5}}, stop_time=1.0)
    return write_ssp(loop, tmp_path_factory.mktemp("ssp") / "Loop.ssp", step=H)


def bits(column):
    return np.ascontiguousarray(column, dtype=np.float64).view(np.uint64)


def test_set_changes_start_values_against_the_closed_form(cli, ssp, tmp_path):
    done = cli("simulate", ssp, "--step", H, "--set", "int.x0=3", "--set", "g.k=-2",
               "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    x = read_csv(tmp_path / "r.csv")["int.x"]
    assert np.allclose(x, 3.0 * (1 - 2 * H) ** np.arange(11), rtol=1e-14, atol=0)
    base = cli("simulate", ssp, "--step", H, "--out", "b.csv")   # the variant's values
    assert base.returncode == 0
    assert np.allclose(read_csv(tmp_path / "b.csv")["int.x"], 0.95 ** np.arange(11), rtol=1e-14)


@pytest.mark.parametrize("assignment,line", [
    ("g.nope=1", "error: g: no variable 'nope' in Gain"),
    ("g.y=1", "error: g.y is an output, not a parameter: its value cannot be set"),
    ("int.u=1", "error: int.u is connected to g.y: its value comes from there and cannot be set"),
    ("zz.k=1", "error: parameter zz.k: instance must be one of g, int (as instance.variable)"),
])
def test_a_bad_set_is_one_line_exit_2_before_any_step(cli, ssp, tmp_path, assignment, line):
    done = cli("simulate", ssp, "--step", H, "--set", assignment, "--out", "r.csv")
    assert (done.returncode, done.stderr.splitlines()) == (2, [line])
    assert done.stdout == "" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", ["abc", "1e999x", ""])
def test_a_set_that_is_no_number_is_a_usage_error(cli, ssp, value):
    done = cli("simulate", ssp, "--set", f"g.k={value}")
    assert done.returncode == 2
    assert f"argument --set: 'g.k={value}': value '{value}' is not a number" in done.stderr


def test_results_in_three_formats_read_back_bit_for_bit(cli, ssp, tmp_path):
    done = cli("simulate", ssp, "--step", H, "--results", "csv,mat", "--results", "parquet",
               "--record", "int.x", "g.k", "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [f"wrote {name} (11 rows)"
                                        for name in ("r.csv", "r.mat", "r.parquet")]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.mat", "r.parquet"]
    table = read_csv(tmp_path / "r.csv")
    mat = scipy.io.loadmat(tmp_path / "r.mat")
    assert [(str(a[0]), str(b[0])) for a, b in mat[NAME_MAP]] == [
        ("time", "time"), ("int_x", "int.x"), ("g_k", "g.k")]
    frame = pandas.read_parquet(tmp_path / "r.parquet")
    for short, name in (("time", "time"), ("int_x", "int.x"), ("g_k", "g.k")):
        assert np.array_equal(bits(mat[short][:, 0]), bits(table[name]))
        assert np.array_equal(bits(frame[name].to_numpy()), bits(table[name]))
    assert set(table["g.k"]) == {-0.5}   # a parameter is recorded too


def test_without_csv_the_stream_is_not_moved_in(cli, ssp, tmp_path):
    (tmp_path / "r.csv").write_text("an older file\n")
    done = cli("simulate", ssp, "--step", H, "--results", "mat", "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    assert done.stdout == "wrote r.mat (11 rows)\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.mat"]
    assert (tmp_path / "r.csv").read_text() == "an older file\n"   # left as it was
    x = scipy.io.loadmat(tmp_path / "r.mat")["int_x"][:, 0]
    assert np.allclose(x, 0.95 ** np.arange(11), rtol=1e-14, atol=0)


def test_an_out_named_mat_puts_the_csv_beside_it(cli, ssp, tmp_path):
    done = cli("simulate", ssp, "--step", H, "--results", "csv,mat", "--out", "r.mat")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.mat"]


def test_an_unknown_format_is_a_usage_error(cli, ssp):
    done = cli("simulate", ssp, "--results", "csv,xlsx")
    assert done.returncode == 2
    assert "argument --results: unknown result format 'xlsx' (one of csv, mat, parquet)" in done.stderr


def test_parquet_without_pyarrow_is_one_line_exit_2(cli, ssp, tmp_path, monkeypatch):
    monkeypatch.setattr(argtypes.cosim.results_files, "parquet_problem",
                        lambda: "Parquet needs pyarrow: install mgsta-cosim[parquet] "
                                "(pip install pyarrow)")
    done = cli("simulate", ssp, "--results", "parquet", "--out", "r.csv")
    assert done.returncode == 2
    assert "argument --results: Parquet needs pyarrow: install mgsta-cosim[parquet]" in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_campaign_offers_csv_and_parquet_only(cli):
    done = cli("campaign", "spec.toml", "--results", "mat")
    assert done.returncode == 2
    assert "argument --results: unknown result format 'mat' (one of csv, parquet)" in done.stderr


def study_table(rows=3000):
    """A table with the columns the figures need, of closed-form curves."""
    t = np.arange(rows) * 1e-3
    columns = {"time": t}
    for i, name in enumerate(plot_input.NEEDED[1:]):
        columns[name] = np.sin((i + 1) * t) * np.exp(-t) + 0.01 * np.cos(37 * t * (i + 1))
    names = list(columns)
    return np.column_stack([columns[n] for n in names]).view([(n, "f8") for n in names]).reshape(-1)


@pytest.mark.parametrize("rows", [3000, plot_input.FULL + 5000])
def test_plot_reads_mat_and_parquet_as_the_csv(tmp_path, rows):
    data = study_table(rows)
    write_csv(data, tmp_path / "r.csv")
    write_mat(data, tmp_path / "r.mat")
    write_parquet(data, tmp_path / "r.parquet")
    expected = plot_input.read_for_plot(tmp_path / "r.csv", (0.5, 1e9))
    for suffix in (".mat", ".parquet"):
        got = plot_input.read_for_plot(tmp_path / f"r{suffix}", (0.5, 1e9))
        assert np.array_equal(got.data.view(np.uint64), expected.data.view(np.uint64))
        assert np.array_equal(got.index, expected.index)
        assert (got.size, got.rows, got.total) == (expected.size, expected.rows, expected.total)
        assert np.array_equal([got.first, got.last, got.reached],
                              [expected.first, expected.last, expected.reached], equal_nan=True)
    assert expected.size == (1 if rows < plot_input.FULL else 64)   # decimated when long


def test_plot_draws_a_mat_file(cli, tmp_path):
    write_mat(study_table(), tmp_path / "r.mat")
    done = cli("plot", "r.mat", "--format", "svg")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "r.mat", "r_configuration.svg", "r_sliding.svg", "r_voltages.svg"]


def test_plot_of_a_table_without_the_columns_is_one_line(cli, tmp_path):
    data = np.zeros(3, dtype=[("time", "f8"), ("a.b", "f8")])
    write_parquet(data, tmp_path / "r.parquet")
    done = cli("plot", "r.parquet")
    assert done.returncode == 2
    assert done.stderr.startswith("error: r.parquet: lacks the columns the figures need: "
                                  "controller.s[1]")


@pytest.mark.slow
def test_run_records_the_named_variables_and_the_study_s_columns(cli, models, tmp_path):
    done = cli("run", "--models", models, "--stop-time", "0.05", "--set", "controller.k1=40",
               "--record", "robot.dq[1]", "controller.k1", "robot.q[2]",
               "--results", "csv,mat,parquet")
    assert done.returncode == 0, done.stderr
    table = read_csv(tmp_path / "out" / "paper.csv")
    assert list(table.dtype.names) == [
        "time", "robot.dq[1]", "controller.k1", "robot.q[2]",
        *(c for c in STUDY_COLUMNS if c != "robot.q[2]")]
    assert set(table["controller.k1"]) == {40.0}   # the parameter, as set
    assert len(table) == 51
    mat = scipy.io.loadmat(tmp_path / "out" / "paper.mat")
    frame = pandas.read_parquet(tmp_path / "out" / "paper.parquet")
    for short, name in ((str(a[0]), str(b[0])) for a, b in mat[NAME_MAP]):
        assert np.array_equal(bits(mat[short][:, 0]), bits(table[name]))
        assert np.array_equal(bits(frame[name].to_numpy()), bits(table[name]))
    for name in ("paper.csv", "paper.mat", "paper.parquet"):
        assert f"wrote out/{name} (51 rows)" in done.stdout.splitlines()


@pytest.mark.slow
@pytest.mark.parametrize("names,line", [
    (["robot.bogus"], "error: record: no variable 'bogus' in robot (OmniRobotNative)"),
    (["controller.s[9]", "robot.q[1]"],
     "error: record: no variable 's[9]' in controller (MGSTAControllerNative)"),
])
def test_run_record_of_an_unknown_variable_is_one_line_before_the_run(cli, models, tmp_path,
                                                                     names, line):
    done = cli("run", "--models", models, "--fmus", "native", "--record", *names)
    assert (done.returncode, done.stderr.splitlines(), done.stdout) == (2, [line], "")
    assert list(tmp_path.iterdir()) == []


def test_run_record_of_an_unknown_instance_is_a_usage_error(cli, tmp_path):
    done = cli("run", "--record", "plant.q[1]")
    assert done.returncode == 2
    assert "argument --record: 'plant.q[1]': instance must be one of robot, controller, reference" in done.stderr
    assert list(tmp_path.iterdir()) == []


CAMPAIGN = """scenario = "paper"
stop_time = 0.2
step = 1e-3
fmus = "native"
runs = 3
method = "random"
seed = 5
[parameters]
"robot.m1" = {percent = 20}
"controller.k2" = {uniform = [8.0, 12.0]}
[criteria]
steady_s = {max = 1.0}
"""


@pytest.mark.slow
def test_a_campaign_s_runs_parquet_is_its_runs_csv(cli, models, tmp_path):
    import csv
    (tmp_path / "spec.toml").write_text(CAMPAIGN)
    done = cli("campaign", "spec.toml", "--out", "c", "--models", models, "--workers", "1",
               "--results", "parquet")
    assert done.returncode == 0, done.stderr
    assert "runs.parquet, summary.txt" in done.stdout
    with (tmp_path / "c" / "runs.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    frame = pandas.read_parquet(tmp_path / "c" / "runs.parquet")
    assert list(frame.columns) == list(rows[0])
    assert frame["id"].tolist() == [int(r["id"]) for r in rows] == [0, 1, 2]
    assert frame["seed"].tolist() == [int(r["seed"]) for r in rows]
    assert frame["pass"].tolist() == [r["pass"] == "1" for r in rows]
    for name in ("status", "message"):
        assert frame[name].tolist() == [r[name] for r in rows]
    numbers = [c for c in frame.columns if c not in ("id", "seed", "pass", "status", "message")]
    assert "robot.m1" in numbers and "steady_s" in numbers
    for name in numbers:
        assert frame[name].dtype == np.float64
        assert np.array_equal(bits(frame[name].to_numpy()), bits([float(r[name]) for r in rows]))


def test_a_run_that_fails_part_way_keeps_its_rows_in_every_format(cli, tmp_path):
    fmus = built_fmus()
    faulty = System("Faulty", [Component("f", fmus["Faulty"])], [],
                    {"base": {"f.fail_at": 0.45}}, stop_time=1.0)
    ssp = write_ssp(faulty, tmp_path / "Faulty.ssp", step=H)
    done = cli("simulate", ssp, "--step", H, "--results", "csv,mat,parquet", "--out", "r.csv")
    assert done.returncode == 1
    table = read_csv(tmp_path / "r.csv")
    assert 1 < len(table) < 11 and np.allclose(table["f.y"], table["time"])   # stopped
    assert done.stdout.splitlines() == [f"wrote {name} ({len(table)} rows; the run stopped early)"
                                        for name in ("r.csv", "r.mat", "r.parquet")]
    mat = scipy.io.loadmat(tmp_path / "r.mat")
    frame = pandas.read_parquet(tmp_path / "r.parquet")
    assert np.array_equal(bits(mat["f_y"][:, 0]), bits(table["f.y"]))
    assert np.array_equal(bits(frame["f.y"].to_numpy()), bits(table["f.y"]))


@pytest.mark.slow
def test_run_without_csv_writes_the_other_formats_and_the_figures(cli, models, tmp_path):
    done = cli("run", "--models", models, "--stop-time", "0.05", "--results", "parquet")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "paper.json", "paper.parquet", "paper_configuration.png", "paper_sliding.png",
        "paper_summary.txt", "paper_voltages.png"]
    assert "wrote out/paper.parquet (51 rows)" in done.stdout.splitlines()
    frame = pandas.read_parquet(tmp_path / "out" / "paper.parquet")
    assert len(frame) == 51 and frame["time"].iloc[-1] == pytest.approx(0.05, abs=1e-15)

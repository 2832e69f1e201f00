"""`mgsta-cosim plot` (issue #13, item 1): the figures of run CSVs, ours or
another tool's, several overlaid, in a time window and in PNG, PDF or SVG;
bad input is one line, exit 2, and writes nothing; `run` draws its figures
through the same code."""
import csv
import json
import shutil
from dataclasses import astuple

import numpy as np
import pytest

from mgsta_cosim.cli import main
from mgsta_cosim.cosim import read_csv
from mgsta_cosim.study import plots

KINDS = ("sliding", "configuration", "voltages")
MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF"}


def magic_ok(path):
    head = path.read_bytes()[:300]
    fmt = path.suffix[1:]
    return head.startswith(MAGIC[fmt]) if fmt in MAGIC else b"<svg" in head


def snapshot(folder):
    """relative path -> bytes of every file under `folder`."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.fixture
def plot(cli):
    """`plot(*args)`: `mgsta-cosim plot *args` in this process: (exit code,
    stdout, stderr)."""
    return lambda *args: astuple(cli("plot", *args))


@pytest.fixture(scope="module")
def csvs(models, tmp_path_factory):
    """Two 4 s runs of ours (paper, disturbed): scenario -> CSV path."""
    folder = tmp_path_factory.mktemp("runs")
    paths = {}
    for scenario in ("paper", "disturbed"):
        out = folder / scenario
        assert main(["run", "--models", str(models), "--stop-time", "4", "--out", str(out),
                     "--scenario", scenario]) == 0
        paths[scenario] = out / f"{scenario}.csv"
    return paths


@pytest.fixture
def drawn(monkeypatch):
    """The figures the next draw makes (plots.draw, which figures calls), as a list."""
    made = []
    real = plots.draw

    def keep(*args, **kwargs):
        made.append(real(*args, **kwargs))
        return made[-1]

    monkeypatch.setattr(plots, "draw", keep)
    return made


def has_line(ax, x, y):
    return any(np.array_equal(line.get_xdata(), x) and np.array_equal(line.get_ydata(), y)
               for line in ax.get_lines())


def columns(path):
    """Every column of the CSV at `path`, read with the csv module: name -> array."""
    with open(path, newline="") as file:
        rows = [row for row in csv.reader(file) if row and not row[0].startswith("#")]
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def assert_drawn_from(figures, path, window=None):
    """Each figure of `figures` holds the lines of the CSV at `path` (in `window`)."""
    cols = columns(path)
    keep = np.ones(len(cols["time"]), bool) if window is None else \
        (cols["time"] >= window[0]) & (cols["time"] <= window[1])
    t = cols["time"][keep]
    for i in (1, 2, 3):
        assert has_line(figures["sliding"].axes[0], t, cols[f"controller.s[{i}]"][keep])
        assert has_line(figures["configuration"].axes[i - 1], t, cols[f"robot.q[{i}]"][keep])
        error = np.abs(cols[f"robot.q[{i}]"] - cols[f"reference.qd[{i}]"])[keep]
        assert has_line(figures["configuration"].axes[3], t, error)
    for j in (1, 2, 3, 4):
        assert has_line(figures["voltages"].axes[0], t, cols[f"controller.nu[{j}]"][keep])


@pytest.mark.slow
def test_one_csv_gives_the_three_figures_beside_it(plot, csvs, tmp_path, drawn):
    source = tmp_path / "paper.csv"
    shutil.copy(csvs["paper"], source)
    code, out, err = plot(source)
    assert code == 0, err
    names = {f"paper_{kind}.png" for kind in KINDS}
    assert {p.name for p in tmp_path.iterdir()} == names | {"paper.csv"}
    assert all(magic_ok(tmp_path / name) for name in names)
    assert out.splitlines() == [f"wrote {tmp_path / f'paper_{kind}.png'}" for kind in KINDS]
    assert_drawn_from(drawn[0], source)
    assert drawn[0]["sliding"].get_suptitle() == "Sliding variables — file: paper.csv"


@pytest.mark.slow
def test_an_overlay_of_two_csvs_has_both_runs_in_each_figure(plot, csvs, tmp_path, drawn):
    code, _, err = plot(csvs["paper"], csvs["disturbed"], "--out", tmp_path)
    assert code == 0, err
    assert {p.name for p in tmp_path.iterdir()} == {f"overlay_{kind}.png" for kind in KINDS}
    assert_drawn_from(drawn[0], csvs["paper"])
    assert_drawn_from(drawn[0], csvs["disturbed"])
    legend = [t.get_text() for t in drawn[0]["voltages"].axes[0].get_legend().get_texts()]
    assert {"paper", "disturbed"} <= set(legend)


@pytest.mark.slow
def test_labels_name_the_runs(plot, csvs, tmp_path, drawn):
    code, _, err = plot(csvs["paper"], csvs["disturbed"], "--out", tmp_path,
                        "--label", "k1 = 42", "--label", "with w(t)")
    assert code == 0, err
    legend = [t.get_text() for t in drawn[0]["sliding"].axes[0].get_legend().get_texts()]
    assert {"k1 = 42", "with w(t)"} <= set(legend)


@pytest.mark.slow
def test_two_csvs_of_the_same_name_are_labelled_by_their_paths(plot, csvs, tmp_path, drawn):
    for folder in ("native", "python"):
        (tmp_path / folder).mkdir()
        shutil.copy(csvs["paper"], tmp_path / folder / "paper.csv")
    first, second = tmp_path / "native" / "paper.csv", tmp_path / "python" / "paper.csv"
    code, _, err = plot(first, second)
    assert code == 0, err
    assert {p.name for p in (tmp_path / "native").iterdir()} == \
        {"paper.csv"} | {f"overlay_{kind}.png" for kind in KINDS}
    legend = [t.get_text() for t in drawn[0]["sliding"].axes[0].get_legend().get_texts()]
    assert {"native/paper", "python/paper"} <= set(legend)
    assert drawn[0]["sliding"].get_suptitle() == \
        "Sliding variables — runs: native/paper, python/paper"


@pytest.mark.slow
def test_two_csvs_alike_in_folders_alike_are_labelled_by_their_paths(plot, csvs, tmp_path, drawn):
    for folder in ("a/out", "b/out"):
        (tmp_path / folder).mkdir(parents=True)
        shutil.copy(csvs["paper"], tmp_path / folder / "paper.csv")
    first, second = tmp_path / "a/out/paper.csv", tmp_path / "b/out/paper.csv"
    code, _, err = plot(first, second)
    assert code == 0, err
    assert drawn[0]["sliding"].get_suptitle() == f"Sliding variables — runs: {first}, {second}"


@pytest.mark.slow
def test_a_runs_csv_keeps_its_title_and_its_figures(plot, csvs, tmp_path, drawn):
    """In the run's folder (its figures, its record): `<name>_plot_*`, the
    record's title; --force writes over the run's figures."""
    folder = tmp_path / "run"
    shutil.copytree(csvs["paper"].parent, folder)
    before = snapshot(folder)
    record = json.loads((folder / "paper.json").read_text())
    code, out, err = plot(folder / "paper.csv", "--window", "1:2")
    assert code == 0, err
    assert out.splitlines() == [f"wrote {folder / f'paper_plot_{kind}.png'}" for kind in KINDS]
    assert {k: v for k, v in snapshot(folder).items() if k in before} == before
    assert record["title"] == "scenario 'paper'"
    assert drawn[0]["sliding"].get_suptitle() == "Sliding variables — scenario 'paper'"
    code, out, err = plot(folder / "paper.csv", "--window", "1:2", "--force")
    assert code == 0, err
    assert out.splitlines() == [f"wrote {folder / f'paper_{kind}.png'}" for kind in KINDS]
    assert snapshot(folder)["paper_sliding.png"] != before["paper_sliding.png"]


@pytest.mark.parametrize("record", ['{"format": "another tool 1", "title": "x"}', "not json",
                                    '["mgsta-cosim run record 2"]', '{"format": '
                                    '"mgsta-cosim run record 2"}'])
@pytest.mark.slow
def test_a_json_that_is_no_run_record_leaves_the_file_title(plot, csvs, tmp_path, drawn, record):
    shutil.copy(csvs["paper"], tmp_path / "paper.csv")
    (tmp_path / "paper.json").write_text(record)
    code, _, err = plot(tmp_path / "paper.csv")
    assert code == 0, err
    assert drawn[0]["sliding"].get_suptitle() == "Sliding variables — file: paper.csv"


@pytest.mark.parametrize("formats", [["pdf,svg"], ["pdf", "--format", "svg"]])
@pytest.mark.slow
def test_figures_in_each_format(plot, csvs, tmp_path, formats):
    code, _, err = plot(csvs["paper"], "--out", tmp_path, "--format", *formats)
    assert code == 0, err
    wanted = [f for given in formats if given != "--format" for f in given.split(",")]
    assert {p.name for p in tmp_path.iterdir()} == {f"paper_{k}.{f}" for k in KINDS for f in wanted}
    assert all(magic_ok(p) for p in tmp_path.iterdir())


@pytest.mark.slow
def test_the_window_restricts_every_figure(plot, csvs, tmp_path, drawn):
    code, _, err = plot(csvs["paper"], "--out", tmp_path, "--window", "1.5:3")
    assert code == 0, err
    assert_drawn_from(drawn[0], csvs["paper"], window=(1.5, 3.0))
    for figure in drawn[0].values():
        for ax in figure.axes:
            for line in ax.get_lines():
                x = line.get_xdata()
                assert len(x) <= 2 or (x.min() >= 1.5 and x.max() <= 3.0)


@pytest.mark.slow
def test_a_csv_of_another_tool_plots(plot, csvs, tmp_path, drawn):
    """Same columns in another order, extra columns, no trailing note; its
    values a closed form, not a run of ours."""
    t = np.arange(0, 2001) * 2e-3
    cols = {"solver.order": np.full_like(t, 4.0), "time": t}
    for i in (1, 2, 3):
        cols[f"reference.qd[{i}]"] = 0.5 * t
        cols[f"robot.q[{i}]"] = 0.5 * t + 1e-2 * i * np.exp(-t)
        cols[f"controller.s[{i}]"] = np.exp(-3 * t) * i
        cols[f"robot.dq[{i}]"] = np.zeros_like(t)
    for j in (1, 2, 3, 4):
        cols[f"controller.nu[{j}]"] = np.cos(j * t)
    names = sorted(cols, reverse=True)
    path = tmp_path / "other tool.csv"
    with open(path, "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(names)
        writer.writerows(zip(*(cols[n] for n in names)))
    code, _, err = plot(path)
    assert code == 0, err
    assert all(magic_ok(tmp_path / f"other tool_{kind}.png") for kind in KINDS)
    assert_drawn_from(drawn[0], path)


@pytest.mark.slow
def test_run_draws_its_figures_through_the_same_code(models, tmp_path, capsys, drawn):
    out = tmp_path / "out"
    assert main(["run", "--models", str(models), "--stop-time", "0.5", "--out", str(out),
                 "--format", "pdf"]) == 0
    assert {p.name for p in out.iterdir()} == \
        {"paper.csv", "paper.json", "paper_summary.txt"} | {f"paper_{kind}.pdf" for kind in KINDS}
    assert all(magic_ok(out / f"paper_{kind}.pdf") for kind in KINDS)
    assert len(drawn) == 1
    assert_drawn_from(drawn[0], out / "paper.csv")
    assert drawn[0]["voltages"].get_suptitle() == "Armature voltages — scenario 'paper'"


@pytest.mark.slow
def test_run_writes_png_by_default_and_several_formats_on_request(models, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--models", str(models), "--stop-time", "0.1", "--out", str(out),
                 "--format", "png,svg"]) == 0
    assert {p.name for p in out.iterdir()} == {"paper.csv", "paper.json", "paper_summary.txt"} | {
        f"paper_{kind}.{fmt}" for kind in KINDS for fmt in ("png", "svg")}
    assert all(magic_ok(p) for p in out.iterdir() if p.suffix in (".png", ".svg"))


def write_table(path, names, rows):
    with open(path, "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(names)
        writer.writerows(rows)


def bad_cases(folder, paper):
    """(arguments, what the error line must say) for each bad input; the
    files are made in `folder`, `paper` is a good CSV."""
    png = folder / "figure.csv"
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    text = folder / "notes.csv"
    text.write_text("this is not, a table\nof numbers, at all\n")
    empty = folder / "empty.csv"
    empty.write_text("")
    names = read_csv(paper).dtype.names
    lacking = folder / "lacking.csv"
    kept = [n for n in names if n not in ("controller.s[2]", "reference.qd[1]")]
    write_table(lacking, kept, [[0.0] * len(kept), [1.0] * len(kept)])
    return [
        ([folder / "missing.csv"], f"{folder / 'missing.csv'}: no such file"),
        ([png], f"{png}: not a CSV table of numbers"),
        ([text], f"{text}: not a CSV table of numbers"),
        ([empty], f"{empty}: not a CSV table of numbers"),
        ([lacking], f"{lacking}: lacks the columns the figures need: controller.s[2], "
                    "reference.qd[1]"),
        ([paper, "--label", "a", "--label", "b"], "--label given 2 times for 1 CSV files"),
        ([paper, paper, "--label", "a"], "--label given 1 times for 2 CSV files"),
        ([paper, paper], "would have the label"),
        ([paper, "--window", "20:30"], f"--window 20:30 holds 0 rows of {paper} "
                                       "(its time runs from 0 to 4 s)"),
        ([paper, "--window", "3:2"], "'3:2': T0 must be less than T1"),
        ([paper, "--window", "2:2"], "'2:2': T0 must be less than T1"),
        ([paper, "--window", "two"], "'two' is not T0:T1"),
        ([paper, "--format", "jpg"], "unknown figure format 'jpg' (one of png, pdf, svg)"),
        ([paper, "--format", "png,gif"], "unknown figure format 'gif'"),
    ]


@pytest.mark.slow
def test_each_bad_input_is_one_line_exit_2_and_writes_nothing(plot, csvs, tmp_path):
    paper = tmp_path / "paper.csv"
    shutil.copy(csvs["paper"], paper)
    for args, message in bad_cases(tmp_path, paper):
        before = snapshot(tmp_path)
        code, out, err = plot(*args)
        errors = [line for line in err.splitlines() if "error:" in line]
        assert code == 2 and "Traceback" not in err, (args, err)
        assert len(errors) == 1 and message in errors[0], (args, err)
        assert snapshot(tmp_path) == before, args
        assert out == ""


def test_an_output_folder_that_is_a_file_is_one_line(plot, csvs, tmp_path):
    blocker = tmp_path / "out"
    blocker.write_text("a file")
    code, _, err = plot(csvs["paper"], "--out", blocker)
    assert code == 2 and err.splitlines() == [f"error: cannot write {blocker}: File exists"]

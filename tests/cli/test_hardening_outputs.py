"""Hardening round 2 (issue 18) of the outputs of `run`, `simulate` and
`plot`: a finished run keeps its CSV and record whatever happens after its
last row (A); plot refuses rows of another width (J) and bad headers or
encodings in one line; user text quoted in an error cannot forge lines (S);
a run file or gains file that is no regular file is refused, never read
for ever (P)."""
import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from mgsta_cosim import cosim
from mgsta_cosim.cli import main
from mgsta_cosim.study import plots

NEEDED = list(dict.fromkeys(c for columns in plots.COLUMNS.values() for c in columns))
"""The columns the figures need, time first."""
STOP = "0.05"
"""Stop time of the runs here (s): 50 steps, enough for figures."""


def run_cli(capsys, *args):
    """main(args) in process: (exit code, stdout, stderr lines)."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err.splitlines()


def error_line(lines):
    """The only stderr line, checked to be one `error:` line."""
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    return lines[0]


@pytest.mark.parametrize("failure, code", [(KeyboardInterrupt, 130), (MemoryError, 1)])
def test_run_keeps_csv_and_record_when_drawing_fails(models, tmp_path, monkeypatch, capsys,
                                                     failure, code):
    monkeypatch.chdir(tmp_path)

    def draw(*args, **kwargs):
        raise failure

    monkeypatch.setattr(plots, "draw", draw)
    got, out, err = run_cli(capsys, "run", "--stop-time", STOP, "--models", models, "--out", "o")
    assert got == code
    verdict, *err = err    # a 0.05 s run cannot have converged (the paper reaches at 2.7 s)
    assert verdict.startswith("warning: the run's verdict is not converged: ")
    line = error_line(err)
    assert "figures" in line and "mgsta-cosim plot o/paper.csv" in line
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["paper.csv", "paper.json"]
    assert len(cosim.read_csv(tmp_path / "o" / "paper.csv")) == 51
    record = json.loads((tmp_path / "o" / "paper.json").read_text())
    assert record["status"] == "not converged" and record["rows"] == 51


@pytest.mark.parametrize("failure, code", [(KeyboardInterrupt, 130), (MemoryError, 1)])
def test_run_keeps_csv_and_record_when_read_back_fails(models, tmp_path, monkeypatch, capsys,
                                                       failure, code):
    monkeypatch.chdir(tmp_path)

    def read_back(self):
        raise failure

    monkeypatch.setattr(cosim.recorder.Recorder, "_read_back", read_back)
    got, out, err = run_cli(capsys, "run", "--stop-time", STOP, "--models", models, "--out", "o")
    assert got == code
    error_line(err)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["paper.csv", "paper.json"]
    # the record written as the last row landed, before the verdict
    assert json.loads((tmp_path / "o" / "paper.json").read_text())["status"] == "complete"


@pytest.mark.parametrize("failure, code", [(KeyboardInterrupt, 130), (MemoryError, 1)])
def test_simulate_keeps_csv_when_read_back_fails(models, tmp_path, monkeypatch, capsys,
                                                 failure, code):
    monkeypatch.chdir(tmp_path)

    def read_back(self):
        raise failure

    monkeypatch.setattr(cosim.recorder.Recorder, "_read_back", read_back)
    ssp = models / "ClosedLoop.ssp"
    got, out, err = run_cli(capsys, "simulate", ssp, "--stop-time", STOP, "--out", "o/c.csv")
    assert got == code
    error_line(err)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["c.csv"]
    assert len(cosim.read_csv(tmp_path / "o" / "c.csv")) == 51


SLOW_DRAW = """\
import os, signal, sys
from mgsta_cosim.study import plots
def draw(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGTERM)
    raise AssertionError("SIGTERM did not stop the drawing")
plots.draw = draw
from mgsta_cosim.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.slow
def test_sigterm_while_drawing_keeps_csv_and_record(models, tmp_path):
    done = subprocess.run([sys.executable, "-c", SLOW_DRAW, "run", "--stop-time", STOP,
                           "--models", str(models), "--out", "o"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 143, done.stderr
    assert "Traceback" not in done.stderr
    verdict, *err = done.stderr.splitlines()     # a 0.05 s run has not converged
    assert verdict.startswith("warning: the run's verdict is not converged")
    error_line(err)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["paper.csv", "paper.json"]


FORGED = "&#10;error: forged"
"""A line break and a forged error line, as an XML attribute holds them."""


@pytest.fixture
def loop_folder(tmp_path):
    """An unpacked SSP folder of two C FMUs in a loop: int.x -> g.u, g.y -> int.u."""
    import zipfile

    from c_fmus import built_fmus
    from mgsta_cosim.cosim import Component, Connection, System, write_ssp
    fmus = built_fmus()
    ssp = write_ssp(System("Loop", [Component("int", fmus["Integrator"]),
                                    Component("g", fmus["Gain"])],
                           [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                           stop_time=1.0), tmp_path / "Loop.ssp")
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp_path / "Loop")
    return tmp_path / "Loop"


def test_gains_message_cannot_forge_error_lines(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    design = {"model": "robot", "algorithm1": {"feasible": False,
                                               "message": "none\nerror: forged\r\x1b[2K"}}
    (tmp_path / "d.json").write_text(json.dumps(design))
    code, out, err = run_cli(capsys, "run", "--gains", "d.json", "--out", "o")
    assert code == 2
    assert error_line(err).endswith("none\\nerror: forged\\r\\x1b[2K")
    assert not (tmp_path / "o").exists()


def test_run_file_keys_cannot_forge_error_lines(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "run.toml").write_text('"k\\nerror: forged" = 1\n[set]\n"a.b\\rerror: x" = 2\n')
    code, out, err = run_cli(capsys, "run", "--config", "run.toml", "--out", "o")
    assert code == 2
    line = error_line(err)
    assert "unknown key 'k\\nerror: forged'" in line and "a.b\\rerror: x" in line


def test_connector_names_cannot_forge_error_lines(loop_folder, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    ssd = loop_folder / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text().replace('endConnector="u"', f'endConnector="u{FORGED}"'))
    code, out, err = run_cli(capsys, "simulate", loop_folder, "--out", "x.csv")
    assert code == 2
    assert len(err) == 2 and all(line.startswith("error: connection ") for line in err), err


def test_info_component_name_cannot_forge_error_lines(loop_folder, capsys):
    ssd = loop_folder / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text().replace(
        '<ssd:Component name="g" type="application/x-fmu-sharedlibrary"',
        f'<ssd:Component name="g{FORGED}" type="application/x-ssp-package"'))
    code, out, err = run_cli(capsys, "info", loop_folder)
    assert code == 2
    assert "component 'g\\nerror: forged'" in error_line(err)
    assert "\nerror: forged" not in out


class _Hung(Exception):
    """A read that did not return within the guard's time."""


@pytest.fixture
def guard():
    """Fail a test whose command has not returned after 20 s (SIGALRM)."""
    def hung(signum, frame):
        raise _Hung("the command did not return within 20 s")
    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.mark.parametrize("option", ["--config", "--gains"])
def test_run_refuses_a_fifo(option, tmp_path, monkeypatch, capsys, guard):
    monkeypatch.chdir(tmp_path)
    os.mkfifo(tmp_path / "fifo")
    code, out, err = run_cli(capsys, "run", option, "fifo", "--out", "o")
    assert code == 2
    assert error_line(err).endswith("fifo: cannot read the "
                                    f"{'run' if option == '--config' else 'gains'} file "
                                    "(not a regular file)")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("option", ["--config", "--gains"])
def test_run_refuses_dev_zero(option, tmp_path, monkeypatch, capsys, guard):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(capsys, "run", option, "/dev/zero", "--out", "o")
    assert code == 2
    assert "/dev/zero: cannot read the" in error_line(err)


def test_run_refuses_a_run_file_too_large(tmp_path, monkeypatch, capsys, guard):
    from mgsta_cosim.study.textfiles import MAX_TEXT
    monkeypatch.chdir(tmp_path)
    with open(tmp_path / "big.toml", "wb") as file:
        file.truncate(MAX_TEXT + 1)
    code, out, err = run_cli(capsys, "run", "--config", "big.toml", "--out", "o")
    assert code == 2
    assert error_line(err).endswith(f"big.toml: cannot read the run file (larger than "
                                    f"{MAX_TEXT} bytes)")


def plot_table(path, rows, names=None, extra=""):
    """Write a run CSV at `path`: a header of the columns the figures need
    (or `names`), then `rows` (a 2-D array) as repr'd values; `extra`
    ends the header line."""
    with open(path, "w") as file:
        file.write(",".join(names or NEEDED) + extra + "\n")
        file.writelines(",".join(map(repr, row)) + "\n" for row in rows.tolist())


def test_plot_refuses_rows_of_another_width(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    rows = np.random.default_rng(1).random((6, 28))
    plot_table(tmp_path / "wide.csv", rows)
    code, out, err = run_cli(capsys, "plot", "wide.csv", "--out", "o")
    assert code == 2
    assert err == ["error: wide.csv line 2: 28 fields, the header has 14"]
    assert not (tmp_path / "o").exists()


BAD_HEADERS = {
    "a 200 kB column name": (b",x" + b"y" * 200_000, b"0"),
    "an unterminated quote": (b',"never closed', b"0"),
    "Latin-1 text": (",caf\xe9".encode("latin-1"), b"0"),
    "binary bytes": (b"," + bytes(range(1, 256)), b"0"),
}


@pytest.mark.parametrize("case", BAD_HEADERS)
def test_plot_of_a_bad_header_or_encoding_is_one_line(case, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    extra, field = BAD_HEADERS[case]
    with open(tmp_path / "bad.csv", "wb") as file:
        file.write(",".join(NEEDED).encode() + extra + b"\n")
        for k in range(5):
            file.write(",".join([str(k)] + ["0.5"] * (len(NEEDED) - 1)).encode() + b"," + field
                       + b"\n")
    code, out, err = run_cli(capsys, "plot", "bad.csv", "--out", "o")
    assert code == 2
    assert error_line(err).startswith("error: bad.csv: not a CSV table of numbers")
    assert len(err[0]) < 300
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_plot_of_a_million_rows_has_bounded_memory(tmp_path, monkeypatch, capsys):
    import tracemalloc

    monkeypatch.chdir(tmp_path)
    rng = np.random.default_rng(5)
    pool = [",".join(f"{v:.6f}" for v in rng.normal(0, 1, len(NEEDED) - 1)) for _ in range(997)]
    with open("long.csv", "w") as file:
        file.write(",".join(NEEDED) + "\n")
        file.writelines(f"{k // 1000}.{k % 1000:03d},{pool[k % 997]}\n" for k in range(10**6))
    size = (tmp_path / "long.csv").stat().st_size
    with open("short.csv", "w") as file:  # a first plot imports matplotlib, loads the fonts
        file.write(",".join(NEEDED) + "\n")
        file.writelines(f"{k},{pool[k]}\n" for k in range(3))
    assert run_cli(capsys, "plot", "short.csv", "--out", "warm")[0] == 0
    tracemalloc.start()
    try:
        code, out, err = run_cli(capsys, "plot", "long.csv", "--out", "o")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert code == 0, err
    assert len(list((tmp_path / "o").iterdir())) == 3
    assert peak < size / 4, (peak, size)


def test_input_table_cells_cannot_forge_error_lines(loop_folder, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.csv").write_text('time,"int.u"\n0,"1\nerror: forged"\n')
    code, out, err = run_cli(capsys, "simulate", loop_folder, "--input", "in.csv", "--out", "x.csv")
    assert code == 2
    assert error_line(err).endswith("column int.u: '1\\nerror: forged' is not a number")

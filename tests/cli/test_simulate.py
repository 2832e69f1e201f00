"""`mgsta-cosim simulate` (issue #13, item 6): without --out the CSV is
out/<SSP name>.csv under the current folder, and the run shows the progress
bar of `run`, called up to the last step."""
import io
import sys

import pytest

from mgsta_cosim.cli import main
from mgsta_cosim.cli import simulate as simulate_command
from mgsta_cosim.cli.progress import step_progress
from mgsta_cosim.cosim import read_csv


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_default_csv_is_under_out_named_after_the_ssp(models, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(models / "ClosedLoop.ssp"), "--stop-time", "0.2"]) == 0
    csv = tmp_path / "out" / "ClosedLoop.csv"
    assert f"wrote {csv.relative_to(tmp_path)} (201 rows)" in capsys.readouterr().out
    assert len(read_csv(csv)) == 201   # t = 0, 1 ms, ..., 0.2 s
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]   # nothing in the current folder
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["ClosedLoop.csv"]


def test_an_explicit_out_is_kept(models, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(models / "ClosedLoop.ssp"), "--stop-time", "0.01",
                 "--out", "r.csv"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


@pytest.mark.parametrize("stop,step,steps", [("0.2", "1e-3", 200), (None, "0.01", 1000)])
def test_progress_is_the_run_bar_up_to_the_last_step(models, tmp_path, monkeypatch, stop, step,
                                                     steps):
    """With --stop-time and without it (the SSP's DefaultExperiment: 10 s)."""
    bars = []

    def recording_progress():
        update = step_progress()
        calls = []
        bars.append(calls)

        def progress(k, n):
            calls.append((k, n))
            update(k, n)
        return progress

    monkeypatch.setattr(simulate_command, "step_progress", recording_progress)
    argv = ["simulate", str(models / "ClosedLoopNative.ssp"), "--step", step,
            "--out", str(tmp_path / "r.csv")] + (["--stop-time", stop] if stop else [])
    assert main(argv) == 0
    (calls,) = bars
    assert {n for _, n in calls} == {steps} and calls[0][0] == 0 and calls[-1][0] == steps
    assert calls == sorted(calls)
    assert len(read_csv(tmp_path / "r.csv")) == steps + 1


def test_the_bar_shows_on_a_terminal(models, tmp_path, monkeypatch, capsys):
    terminal = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert main(["simulate", str(models / "ClosedLoopNative.ssp"), "--stop-time", "0.5",
                 "--out", str(tmp_path / "r.csv")]) == 0
    assert "0/500" in terminal.getvalue() and "step" in terminal.getvalue()
    assert capsys.readouterr().out == f"wrote {tmp_path / 'r.csv'} (501 rows)\n"   # not on stdout

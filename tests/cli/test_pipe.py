"""A reader that leaves early (`mgsta-cosim ... | head -1`) costs nothing:
the command finishes, writes its files and exits 0, without a traceback."""
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow  # every test here starts a process of its own (the pipe is its stdout)


def started(*args):
    """`mgsta-cosim *args` with its stdout a pipe whose reader reads one
    line and leaves (as `| head -1` does): a process of its own, for the
    pipe is its file descriptor 1."""
    process = subprocess.Popen([sys.executable, "-m", "mgsta_cosim.cli", *map(str, args)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = process.stdout.readline()
    process.stdout.close()
    stderr = process.stderr.read()
    return process.wait(timeout=300), first, stderr


def test_a_run_whose_reader_leaves_still_writes_everything(models, tmp_path):
    out = tmp_path / "out"
    code, first, stderr = started("run", "--models", models, "--stop-time", "0.3", "--out", out)
    assert code == 0 and first == "run: scenario 'paper'\n"
    assert stderr.startswith("warning: the run's verdict is not converged")   # 0.3 s < 2.7 s
    assert stderr.count("\n") == 1
    assert {p.name for p in out.iterdir()} == {
        "paper.csv", "paper.json", "paper_summary.txt",
        "paper_sliding.png", "paper_configuration.png", "paper_voltages.png"}
    assert len((out / "paper.csv").read_text().splitlines()) == 1 + 301


def test_info_whose_reader_leaves_ends_quietly(models):
    code, first, stderr = started("info", models / "OmniRobot.fmu")
    assert code == 0 and stderr == "" and first.startswith("FMU: ")

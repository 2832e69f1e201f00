"""Output that is never lost or mixed (issue 9, items 12-14), through
`mgsta-cosim run` and `simulate`: a bad output place gives one line before
any FMU is built or loaded; a run that fails before its first row leaves the
output as it was; a run's files are moved into place together at the end; a
lock on the output refuses a second run, is removed at the end (also on
failure and Ctrl-C), and a stale one is taken over with a warning."""
import errno
import os
import resource
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cli import main
from mgsta_cosim.cosim import Component, Connection, System, read_csv, write_ssp
from mgsta_cosim.study.outputs import lock_path, staging_folder
from mgsta_cosim.study import plots

RUN_FILES = {"paper.csv", "paper.json", "paper_sliding.png", "paper_configuration.png",
             "paper_voltages.png", "paper_summary.txt"}


def simulate_args(ssp, out):
    """The arguments of `mgsta-cosim simulate` of `ssp` at h = 0.1 s into `out`."""
    return ["simulate", str(ssp), "--step", "0.1", "--out", str(out)]


@pytest.fixture
def simulate(cli):
    """`simulate(ssp, out)`: that simulate (simulate_args) in this process."""
    return lambda ssp, out: cli(*simulate_args(ssp, out))


def snapshot(folder):
    """Every entry under `folder` (hidden ones too): relative path -> its
    bytes (a regular file), its target (a symbolic link) or its file type."""
    entries = {}
    for path in sorted(folder.rglob("*")):
        mode = path.lstat().st_mode
        if stat.S_ISREG(mode):
            entries[str(path.relative_to(folder))] = path.read_bytes()
        elif stat.S_ISLNK(mode):
            entries[str(path.relative_to(folder))] = ("link", os.readlink(path))
        else:
            entries[str(path.relative_to(folder))] = stat.S_IFMT(mode)
    return entries


def one_error_line(done, code=2):
    """The single stderr line of a refused run, after checking the exit code."""
    assert done.returncode == code, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    return lines[0]


def loop_ssp(folder, name="Loop", **faulty):
    """x' = -0.5 x (int.x -> g.u, g.y -> int.u), x(0) = 1, over 1 s; with
    `faulty` a Faulty FMU (fail_at, fail_in, ...) is added and its fault ends the run."""
    fmus = built_fmus()
    comps = [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])]
    values = {"int.x0": 1.0, "g.k": -0.5}
    if faulty:
        comps.append(Component("f", fmus["Faulty"]))
        values.update({f"f.{k}": v for k, v in faulty.items()})
    system = System(name, comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                    {"base": values}, stop_time=1.0)
    return write_ssp(system, folder / f"{name}.ssp")


@pytest.fixture(scope="module")
def ssps(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ssps")
    return {"good": loop_ssp(folder),
            # getReal fails from t = 0: before the first row
            "before first row": loop_ssp(folder, "Early", fail_at=0.0, fail_in=2, fail_status=3),
            # doStep fails leaving t = 0.5: rows t = 0 ... 0.5
            "part-way": loop_ssp(folder, "Late", fail_at=0.45, fail_in=1, fail_status=3)}


def assert_closed_form(csv, rows, step=0.1):
    """The CSV of the loop: rows t_k = k h, x_k = (1 - 0.5 h)^k."""
    data = read_csv(csv)
    k = np.arange(rows)
    assert len(data) == rows
    assert np.allclose(data["time"], k * step, rtol=0, atol=1e-12)
    assert np.allclose(data["int.x"], (1 - 0.5 * step) ** k, rtol=1e-12, atol=0)


def assert_no_lock_or_staging(csv):
    assert not lock_path(csv).exists() and not staging_folder(csv).exists()


# ---- 12: the output place is checked before any FMU is built or loaded

def test_run_into_a_file_is_refused_before_building(cli, tmp_path):
    models, out = tmp_path / "models", tmp_path / "out"
    models.mkdir()
    out.write_text("not a folder")
    line = one_error_line(cli("run", "--models", models, "--out", out))
    assert line == f"error: cannot write in {out}: it is a file, not a folder"
    assert list(models.iterdir()) == []            # nothing built, so nothing loaded
    assert out.read_text() == "not a folder"


def test_run_under_a_file_is_refused(cli, tmp_path):
    models, parent = tmp_path / "models", tmp_path / "file.txt"
    models.mkdir()
    parent.write_text("x")
    out = parent / "sub" / "out"
    line = one_error_line(cli("run", "--models", models, "--out", out))
    assert line == f"error: cannot write in {out}: {parent} is a file, not a folder"
    assert list(models.iterdir()) == [] and parent.read_text() == "x"


def test_simulate_checks_the_output_before_the_system(cli, tmp_path):
    """The system file does not even exist: the output's line comes first and alone."""
    parent = tmp_path / "file.txt"
    parent.write_text("x")
    line = one_error_line(cli("simulate", tmp_path / "missing.ssp", "--out", parent / "r.csv"))
    assert line == f"error: cannot write in {parent}: it is a file, not a folder"


def test_simulate_into_a_folder_is_refused(cli, ssps, tmp_path):
    line = one_error_line(cli("simulate", ssps["good"], "--out", tmp_path))
    assert line == f"error: cannot write {tmp_path}: it is a folder, not a file"
    assert list(tmp_path.iterdir()) == []


def test_simulate_into_a_device_is_refused(cli, ssps):
    """/dev/full (every write: No space left on device) is no regular file:
    refused before anything is written, nothing is made in /dev."""
    line = one_error_line(cli("simulate", ssps["good"], "--out", "/dev/full"))
    assert line.startswith("error: cannot write /dev/full: it is not a regular file")
    assert not lock_path("/dev/full").exists() and not staging_folder("/dev/full").exists()


@pytest.mark.parametrize("name", ["r.csv.lock", "r.csv.part"])
def test_names_of_the_lock_and_the_staging_folder_are_refused(cli, ssps, tmp_path, name):
    line = one_error_line(cli("simulate", ssps["good"], "--out", tmp_path / name))
    assert "kept for the lock and unfinished files" in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores permission bits (chmod cannot "
                                               "make a folder read-only for root)")
def test_read_only_folder_is_refused(cli, ssps, tmp_path):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        line = one_error_line(cli("simulate", ssps["good"], "--out", out / "r.csv"))
    finally:
        out.chmod(0o755)
    assert line == f"error: cannot write in {out}: Permission denied"
    assert list(out.iterdir()) == []


def limit_file_size(size):
    """preexec_fn: the kernel refuses writes beyond `size` bytes in any file
    (RLIMIT_FSIZE, EFBIG 'File too large'), as a full disk refuses them."""
    return lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))


def test_no_room_for_the_lock_is_refused_and_keeps_the_old_result(simulate, ssps, tmp_path):
    out = tmp_path / "r.csv"
    assert simulate(ssps["good"], out).returncode == 0
    before = snapshot(tmp_path)
    # a process of its own, for the limit applies to a whole process
    limited = subprocess.run([sys.executable, "-m", "mgsta_cosim.cli",
                              *simulate_args(ssps["good"], out)],
                             capture_output=True, text=True, timeout=300,
                             preexec_fn=limit_file_size(0))
    line = one_error_line(limited)
    assert line == f"error: cannot write in {tmp_path}: File too large"
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("failing,code", [("open", errno.EROFS), ("fsync", errno.ENOSPC)])
def test_write_refused_by_the_file_system(ssps, tmp_path, capsys, monkeypatch, failing, code):
    """Injected (a read-only or a small full file system of its own needs a
    mount, i.e. root): the lock's create answers EROFS, its flush ENOSPC.
    One line, the folder as it was."""
    out = tmp_path / "r.csv"
    real = getattr(os, failing)

    def refuse(target, *args, **kwargs):
        if failing == "fsync" or str(target) == str(lock_path(out)):
            raise OSError(code, os.strerror(code), str(target))
        return real(target, *args, **kwargs)

    monkeypatch.setattr(os, failing, refuse)
    assert main(["simulate", str(ssps["good"]), "--out", str(out)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"error: cannot write in {tmp_path}: {os.strerror(code)}"]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_figures_that_cannot_be_written_keep_the_csv(models, tmp_path, capsys, monkeypatch):
    """The disk fills while the figures are written (injected after the
    first one): the complete CSV and its record are moved into place, the
    figures and summary of the previous run are not left beside it, exit 1."""
    out = tmp_path / "out"
    args = ["run", "--models", str(models), "--stop-time", "0.2", "--out", str(out)]
    assert main(args) == 0
    real = plots.figures

    def fill_up(runs, folder, name, *args, **kwargs):
        real({label: data[:2] for label, data in runs.items()}, folder, name, *args, **kwargs)
        # real files, then the disk is full
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(folder / "paper_voltages.png"))

    monkeypatch.setattr(plots, "figures", fill_up)
    capsys.readouterr()
    assert main(args) == 1
    assert capsys.readouterr().err.splitlines()[1:] == [  # after the verdict's warning (0.2 s)
        f"error: cannot write {out / 'paper_voltages.png'}: No space left on device "
        "(the CSV is in place, without figures and summary)"]
    assert {p.name for p in out.iterdir()} == {"paper.csv", "paper.json"}
    data = read_csv(out / "paper.csv")
    assert len(data) == 201 and np.allclose(data["time"], np.arange(201) * 1e-3, rtol=0, atol=1e-15)


# ---- 13: a failed run does not destroy a good one

@pytest.mark.slow
def test_run_failing_before_its_first_step_leaves_the_folder(cli, models, tmp_path):
    out = tmp_path / "out"
    assert cli("run", "--models", models, "--stop-time", "0.1", "--out", out).returncode == 0
    assert {p.name for p in out.iterdir()} == RUN_FILES
    before = snapshot(out)
    line = one_error_line(cli("run", "--models", models, "--stop-time", "0.1", "--out", out,
                              "--set", "controller.k1=-1"))
    assert "k1" in line
    assert snapshot(out) == before


def test_run_failing_before_its_first_step_makes_no_folder(cli, models, tmp_path):
    out = tmp_path / "a" / "b" / "out"
    one_error_line(cli("run", "--models", models, "--stop-time", "0.1", "--out", out,
                       "--set", "controller.k1=-1"))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_run_failing_part_way_replaces_the_whole_set(cli, models, tmp_path):
    """A run that diverges to a NaN keeps its rows; the old run's figures
    and summary go with the old CSV (the folder never mixes two runs)."""
    out = tmp_path / "out"
    assert cli("run", "--models", models, "--stop-time", "0.1", "--out", out).returncode == 0
    done = cli("run", "--models", models, "--step", "1", "--stop-time", "400", "--out", out)
    assert done.returncode == 1, done.stderr
    assert {p.name for p in out.iterdir()} == {"paper.csv", "paper.json"}
    data = read_csv(out / "paper.csv")
    assert 1 <= len(data) < 401
    assert np.array_equal(data["time"], np.arange(len(data)) * 1.0)
    assert (out / "paper.csv").read_text().splitlines()[-1].startswith("# stopped after t = ")


def test_simulate_failing_before_its_first_row_keeps_the_old_csv(simulate, ssps, tmp_path):
    out = tmp_path / "r.csv"
    assert simulate(ssps["good"], out).returncode == 0
    before = snapshot(tmp_path)
    done = simulate(ssps["before first row"], out)
    line = one_error_line(done, code=1)
    assert "fmi2GetReal" in line and f"left {out} as it was" in done.stdout
    assert snapshot(tmp_path) == before
    assert_closed_form(out, 11)


def test_simulate_failing_part_way_replaces_the_csv(simulate, ssps, tmp_path):
    out = tmp_path / "r.csv"
    assert simulate(ssps["good"], out).returncode == 0
    one_error_line(simulate(ssps["part-way"], out), code=1)
    assert_closed_form(out, 6)   # t = 0 ... 0.5
    assert out.read_text().splitlines()[-1].startswith("# stopped after t = 0.5 s: f: fmi2DoStep")
    assert {p.name for p in tmp_path.iterdir()} == {"r.csv"}


# ---- 13 and 14 while a run goes: the old CSV stays until the end, a second run is refused

def long_run(ssp, out, rows):
    """Start `simulate` of `ssp` over 1e4 s at 1 ms; return the process
    once `rows` rows are in its staged CSV (a process of its own: it holds
    the lock another process meets, and gets the SIGINT)."""
    proc = subprocess.Popen([sys.executable, "-m", "mgsta_cosim.cli", "simulate", str(ssp),
                             "--stop-time", "1e4", "--step", "0.001", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    partial = staging_folder(out) / out.name
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if partial.is_file() and partial.read_text().count("\n") > rows:
            return proc
        time.sleep(0.05)
    proc.kill()
    pytest.fail(f"the run did not write {rows} rows: {proc.communicate()}")


@pytest.mark.slow
def test_second_run_is_refused_and_ctrl_c_moves_the_rows_in(cli, simulate, ssps, models,
                                                             tmp_path):
    out = tmp_path / "paper.csv"   # also the CSV of `run --out tmp_path`
    assert simulate(ssps["good"], out).returncode == 0
    old = out.read_bytes()
    first = long_run(ssps["good"], out, 2000)
    try:
        assert out.read_bytes() == old            # nothing moved in before the end
        assert lock_path(out).read_text() == f"{first.pid}\n"
        expected = f"error: another run (process {first.pid}) is writing this output: {lock_path(out)} exists"
        assert one_error_line(simulate(ssps["good"], out)) == expected
        assert one_error_line(cli("run", "--models", models, "--out", tmp_path)) == expected
    finally:
        first.send_signal(signal.SIGINT)
        _, stderr = first.communicate(timeout=60)
    assert first.returncode == 130, stderr
    text = out.read_text().splitlines()
    assert text[-1].endswith(": interrupted") and len({line.count(",") for line in text[:-1]}) == 1
    data = read_csv(out)
    assert len(data) > 2000
    assert np.allclose(data["int.x"], (1 - 0.5e-3) ** np.arange(len(data)), rtol=1e-9, atol=0)
    assert_no_lock_or_staging(out)


# ---- 14: the lock

def test_lock_is_removed_after_every_kind_of_end(simulate, ssps, tmp_path):
    out = tmp_path / "r.csv"
    for ssp, code in ((ssps["good"], 0), (ssps["before first row"], 1), (ssps["part-way"], 1),
                      (tmp_path / "missing.ssp", 2)):
        assert simulate(ssp, out).returncode == code
        assert_no_lock_or_staging(out)


def dead_pid():
    proc = subprocess.Popen(["true"])
    proc.wait()
    try:
        os.kill(proc.pid, 0)
    except ProcessLookupError:
        return proc.pid
    pytest.skip("the PID of a finished process was taken again")


def test_stale_lock_is_taken_over_with_a_warning(simulate, ssps, tmp_path):
    out = tmp_path / "r.csv"
    pid = dead_pid()
    lock_path(out).write_text(f"{pid}\n")
    leftover = staging_folder(out)
    leftover.mkdir()
    (leftover / "r.csv").write_text("time,int.x\n0.0,1.0\n")   # a killed run's rows
    done = simulate(ssps["good"], out)
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines() == [
        f"warning: taking over the lock {lock_path(out)} of process {pid}, which no longer runs",
        f"warning: removing {leftover}, the unfinished output of an earlier run"]
    assert_closed_form(out, 11)
    assert_no_lock_or_staging(out)


def fifo(path):
    os.mkfifo(path)


def symlink_to_full(path):
    path.symlink_to("/dev/full")


HOSTILE_LOCKS = {
    "empty": lambda p: p.write_text(""),
    "words": lambda p: p.write_text("held by me\n"),
    "pid 0 (the process group)": lambda p: p.write_text("0\n"),
    "negative pid": lambda p: p.write_text("-1\n"),
    "huge pid": lambda p: p.write_text("99999999999999999999\n"),
    "non-ASCII digits": lambda p: p.write_text("\u0661\u0662\u0663\n"),
    "binary": lambda p: p.write_bytes(b"\xff\xfe\x00" * 1000),
    "symlink to /dev/full": symlink_to_full,
    "fifo": fifo,
    "folder": lambda p: p.mkdir(),
}


@pytest.mark.parametrize("case", sorted(HOSTILE_LOCKS))
def test_a_lock_that_names_no_dead_process_is_never_taken(simulate, ssps, tmp_path, case):
    """A lock whose holder cannot be read refuses the run (it may be a run
    starting this instant), naming the lock; nothing is read without bound
    or blocks, nothing is touched."""
    out = tmp_path / "r.csv"
    HOSTILE_LOCKS[case](lock_path(out))
    before = snapshot(tmp_path)
    line = one_error_line(simulate(ssps["good"], out))
    assert line == (f"error: another run is writing this output: {lock_path(out)} exists "
                    "(remove it if no run is writing there)")
    assert snapshot(tmp_path) == before


def test_a_lock_of_a_running_process_is_kept(simulate, ssps, tmp_path):
    out = tmp_path / "r.csv"
    lock_path(out).write_text(f"{os.getpid()}\n")    # this test process runs
    line = one_error_line(simulate(ssps["good"], out))
    assert line == (f"error: another run (process {os.getpid()}) is writing this output: "
                    f"{lock_path(out)} exists")
    assert lock_path(out).read_text() == f"{os.getpid()}\n" and not out.exists()

"""ClosedLoop.ssp and `simulate_system` / `mgsta-cosim simulate` on it: the
paper's values in the parameter sets, agreement with the monolithic loop,
input tables, run == simulate."""
import math
import subprocess
import sys

import numpy as np
import pytest

from mgsta_cosim.cosim import open_ssp, read_csv, simulate_system, write_csv
from mgsta_cosim.study import monolithic, vectors

TABLE_I = {"m1": 2.8, "m2": 0.38, "J1": 0.0608, "J2": 3.24e-4, "J3": 4.69e-4, "L": 0.11,
           "l1": 0.1524, "l2": 0.1505, "r": 0.042, "Jm": 5.7e-7, "ka": 0.013, "ra": 1.9,
           "re": 58.0, "fv[1]": 1e-4, "fd[1]": 1e-4}
GAINS = {"k1": 42.0, "k2": 13.0, "alpha": 1.0, "beta": 1.0, "b": 3.0, "p": 0.4,
         "Theta[1]": 2.0, "Theta[2]": 2.0, "Theta[3]": 2.0}
DISTURBANCE = ((0.5, 0.5, 0.05), (1.0, 1.0, 2.0), (0.0, np.pi / 2, 0.0))


def cli(*args):
    return subprocess.run([sys.executable, "-m", "mgsta_cosim.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_closed_loop_ssp_holds_the_paper_values(models):
    with open_ssp(models / "ClosedLoop.ssp") as system:
        assert [c.name for c in system.components] == ["robot", "controller", "reference"]
        assert len(system.connections) == 16
        assert list(system.parameter_sets) == ["paper", "disturbed", "matched", "matched-disturbed"]
        paper, disturbed = system.parameter_sets["paper"], system.parameter_sets["disturbed"]
        matched = system.parameter_sets["matched"]
    for name, value in TABLE_I.items():
        assert paper[f"robot.{name}"] == pytest.approx(value, rel=1e-12)
    for name, value in GAINS.items():
        assert paper[f"controller.{name}"] == pytest.approx(value, rel=1e-12)
    assert [paper[f"reference.velocity[{i}]"] for i in (1, 2, 3)] == [0.5, 0.5, 0.0]
    assert paper["reference.start[3]"] == pytest.approx(math.pi / 4)
    assert paper["robot.integrator"] == 1 and paper["robot.substeps"] == 1
    changed = {k: v for k, v in disturbed.items() if paper[k] != v}
    assert changed == {"robot.w_amp[1]": 0.5, "robot.w_freq[1]": 1.0, "robot.w_amp[2]": 0.5,
                       "robot.w_freq[2]": 1.0, "robot.w_phase[2]": pytest.approx(math.pi / 2),
                       "robot.w_amp[3]": 0.05, "robot.w_freq[3]": 2.0}
    # the matched nominal: M_n = diag M of Table I (typed), the true gear ratio
    changed = {k: v for k, v in matched.items() if paper[k] != v}
    assert set(changed) == {"controller.Mn[1]", "controller.Mn[2]", "controller.Mn[3]",
                            "controller.ren"}
    assert [changed[f"controller.Mn[{i}]"] for i in (1, 2, 3)] == pytest.approx(
        [9.4027, 9.4027, 0.19391], rel=5e-5)
    assert changed["controller.ren"] == 58.0


@pytest.mark.parametrize("scenario", ["paper", "disturbed"])
@pytest.mark.slow
def test_ssp_run_equals_the_monolithic_loop(models, scenario):
    data = simulate_system(models / "ClosedLoop.ssp", stop_time=2.0, parameter_set=scenario)
    mono = monolithic.simulate_closed_loop(
        2.0, 1e-3, disturbance=DISTURBANCE if scenario == "disturbed" else ((0,) * 3,) * 3)
    for name, size in (("robot.q", 3), ("controller.s", 3), ("controller.nu", 4)):
        assert np.abs(vectors(data, name, size) - vectors(mono, name, size)).max() <= 1e-9


@pytest.mark.slow
def test_input_table_drives_the_disturbance(models, tmp_path):
    """The paper set plus w(t) from a table = the disturbed set (the robot
    holds w over each step, the table is sampled at the communication points)."""
    t = np.arange(2001) * 1e-3
    names = ["time", "robot.w[1]", "robot.w[2]", "robot.w[3]"]
    table = np.rec.fromarrays([t, 0.5 * np.sin(t), 0.5 * np.cos(t), 0.05 * np.sin(2 * t)], names=names)
    write_csv(table, tmp_path / "w.csv")
    ssp = models / "ClosedLoop.ssp"
    driven = simulate_system(ssp, stop_time=2.0, parameter_set="paper", input=tmp_path / "w.csv")
    disturbed = simulate_system(ssp, stop_time=2.0, parameter_set="disturbed")
    assert np.array_equal(driven["robot.w[2]"], table["robot.w[2]"])
    assert np.abs(vectors(driven, "robot.q", 3) - vectors(disturbed, "robot.q", 3)).max() <= 1e-12
    undisturbed = simulate_system(ssp, stop_time=2.0, parameter_set="paper")
    assert np.abs(vectors(driven, "controller.v", 3) - vectors(undisturbed, "controller.v", 3)).max() > 1e-2


@pytest.mark.slow
def test_run_is_simulate_of_the_ssp(models, tmp_path, capsys):
    """`mgsta-cosim run` is a thin layer: its CSV equals `simulate` of
    ClosedLoop.ssp. (In-process: a separate `run` process has been seen to
    abort at exit, in libgfortran's finalizer, after writing everything.)"""
    from mgsta_cosim.cli import main

    assert main(["run", "--scenario", "disturbed", "--stop-time", "0.3", "--models", str(models),
                 "--out", str(tmp_path), "--controller", "python"]) == 0
    assert main(["simulate", str(models / "ClosedLoop.ssp"), "--parameter-set", "disturbed",
                 "--stop-time", "0.3", "--out", str(tmp_path / "ssp.csv")]) == 0
    assert np.array_equal(read_csv(tmp_path / "disturbed.csv"), read_csv(tmp_path / "ssp.csv"))


def test_simulate_records_what_is_asked(models, tmp_path):
    out = tmp_path / "r.csv"
    done = cli("simulate", models / "ClosedLoop.ssp", "--stop-time", "0.2", "--algorithm", "jacobi",
               "--record", "robot.q[1]", "controller.nu[1]", "--out", out)
    assert done.returncode == 0, done.stderr
    assert out.read_text().splitlines()[0] == "time,robot.q[1],controller.nu[1]"
    assert len(read_csv(out)) == 201

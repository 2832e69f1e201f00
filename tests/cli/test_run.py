"""`mgsta-cosim run` writes the CSV with named columns, the three figures
and a summary; bad options give one clear line."""
import numpy as np
import pytest

from mgsta_cosim.cosim import read_csv


@pytest.mark.slow
def test_run_builds_missing_fmus_and_writes_outputs(cli, tmp_path):
    models, out = tmp_path / "models", tmp_path / "out"
    done = cli("run", "--stop-time", "0.5", "--models", str(models), "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert {p.name for p in models.glob("*.fmu")} >= {"OmniRobot.fmu", "MGSTAController.fmu",
                                                      "Reference.fmu"}
    header = (out / "paper.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time"
    expected = ([f"robot.nu[{j}]" for j in range(1, 5)] + [f"robot.w[{i}]" for i in (1, 2, 3)]
                + [f"robot.q[{i}]" for i in (1, 2, 3)] + [f"controller.s[{i}]" for i in (1, 2, 3)]
                + [f"controller.nu[{j}]" for j in range(1, 5)]
                + [f"reference.qd[{i}]" for i in (1, 2, 3)] + [f"controller.qd[{i}]" for i in (1, 2, 3)])
    assert set(expected) <= set(header)
    data = read_csv(out / "paper.csv")
    assert len(data) == 501 and data["time"][-1] == pytest.approx(0.5)
    # connected input equals its source output in every row
    assert np.array_equal(data["controller.q[3]"], data["robot.q[3]"])
    for name in ("sliding", "configuration", "voltages"):
        png = out / f"paper_{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "reaching time" in done.stdout and "real-time factor" in done.stdout
    assert "steady sup ||s||" in (out / "paper_summary.txt").read_text()


@pytest.mark.slow
def test_set_changes_a_parameter(cli, models, tmp_path):
    done = cli("run", "--stop-time", "0.2", "--models", str(models), "--out", str(tmp_path),
               "--scenario", "disturbed", "--set", "robot.q0[1]=0.3")
    assert done.returncode == 0, done.stderr
    data = read_csv(tmp_path / "disturbed.csv")
    assert data["robot.q[1]"][0] == 0.3


@pytest.mark.parametrize("args,message", [
    (["--set", "k1=3"], "'k1' is not of the form instance.variable"),
    (["--set", "controller.k1=abc"], "is not a number"),
    (["--step", "-1"], "must be a positive number"),
    (["--scenario", "nope"], "invalid choice"),
    (["--set", "plant.k1=3"], "instance must be one of"),
    (["--set", "controller.nonsense=3"], "no variable 'nonsense'"),
])
def test_bad_options_give_one_clear_line(cli, models, tmp_path, args, message):
    done = cli("run", "--stop-time", "0.01", "--models", str(models), "--out", str(tmp_path), *args)
    assert done.returncode == 2
    assert message in done.stderr
    assert "Traceback" not in done.stderr

"""`mgsta-cosim run --set robot.<plant effect>=...`: the payload and the
actuator fault parameters reach both plants; a bad value is exit 2 and one
`error:` line naming the parameter and the reason, before any row is
written (the folder left as it was)."""
import numpy as np
import pytest

from mgsta_cosim.cli import main


@pytest.mark.parametrize("plant", ["native", "python"])
@pytest.mark.parametrize("setting,reason", [
    ("robot.payload_mass=-1", "payload_mass = -1"), ("robot.payload_inertia=-0.5", "must be >= 0"),
    ("robot.effectiveness[1]=1.5", "effectiveness[1] = 1.5 must lie in [0, 1]"),
    ("robot.effectiveness[4]=-0.25", "must lie in [0, 1]"),
    ("robot.payload_time=nan", "payload_time = nan is not finite"),
    ("robot.fault_time=inf", "fault_time = inf is not finite")])
def test_bad_effect_is_one_line_and_exit_2(models, tmp_path, capsys, plant, setting, reason):
    out = tmp_path / "out"
    code = main(["run", "--models", str(models), "--stop-time", "0.01", "--out", str(out),
                 "--plant", plant, "--set", setting])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and reason in lines[0], err
    assert "Traceback" not in err
    assert not (out / "paper.csv").exists()


def _run(models, tmp_path, capsys, plant, *settings):
    out = tmp_path / f"{plant}-{len(settings)}"
    args = ["run", "--models", str(models), "--stop-time", "1", "--out", str(out),
            "--plant", plant]
    for s in settings:
        args += ["--set", s]
    assert main(args) == 0, capsys.readouterr().err
    capsys.readouterr()
    return np.genfromtxt(out / "paper.csv", delimiter=",", names=True, deletechars="")


@pytest.mark.parametrize("plant", ["native", "python"])
@pytest.mark.slow
def test_effects_change_the_closed_loop_from_their_time_on(models, tmp_path, capsys, plant):
    """A payload and a weak wheel from t = 0.5 s: the rows before equal the
    nominal run's, the later ones differ."""
    nominal = _run(models, tmp_path, capsys, plant)
    loaded = _run(models, tmp_path, capsys, plant, "robot.payload_mass=1.4",
                "robot.payload_time=0.5", "robot.effectiveness[2]=0.6", "robot.fault_time=0.5")
    t = nominal["time"]
    before, after = t <= 0.5, t > 0.5 + 1e-9
    for name in ("robot.q[1]", "robot.dq[1]", "controller.nu[2]"):
        assert np.array_equal(loaded[name][before], nominal[name][before]), name
        assert not np.array_equal(loaded[name][after], nominal[name][after]), name

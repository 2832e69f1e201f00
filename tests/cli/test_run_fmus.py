"""`mgsta-cosim run --fmus native|python [--controller ...] [--plant ...]`:
all three native by default once built (the paper's summary numbers),
one option for all three and one to override each of controller and
plant, the reference following --fmus; bad choices and bad values are one
line, the same for both implementations."""
import numpy as np
import pytest

from mgsta_cosim.cli import main

NATIVE = {"robot": "OmniRobotNative.fmu", "controller": "MGSTAControllerNative.fmu",
          "reference": "ReferenceNative.fmu"}
PYTHON = {"robot": "OmniRobot.fmu", "controller": "MGSTAController.fmu",
          "reference": "Reference.fmu"}


def _run(models, out, capsys, *extra, stop="1"):
    code = main(["run", "--models", str(models), "--stop-time", stop, "--out", str(out), *extra])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    return printed.out, np.genfromtxt(out / "paper.csv", delimiter=",", names=True, deletechars="")


def _chosen(printed: str) -> dict[str, str]:
    """instance -> FMU file of the lines "instance: impl (file)"."""
    chosen = {}
    for line in printed.splitlines():
        name, _, rest = line.partition(": ")
        if name in NATIVE and rest.endswith(".fmu)"):
            chosen[name] = rest.split("(")[1].rstrip(")")
    return chosen


@pytest.mark.slow
def test_default_is_all_native_with_the_paper_summary(models, tmp_path, capsys):
    printed, data = _run(models, tmp_path, capsys, stop="10")
    assert _chosen(printed) == NATIVE
    summary = (tmp_path / "paper_summary.txt").read_text()
    assert summary.splitlines()[1] == "verdict: converged (||s|| < 0.01 from t = 2.674 s to the end (10 s))"
    values = dict(line.rsplit(None, 1) for line in summary.splitlines()[3:])
    assert values["reaching time (s)"] == "2.674"
    assert float(f"{float(values['steady sup ||s||']):.3g}") == 2.74e-4
    assert len(data) == 10001


@pytest.mark.parametrize("options,expected", [
    (["--fmus", "native"], NATIVE),
    (["--fmus", "python"], PYTHON),
    (["--fmus", "native", "--plant", "python"], {**NATIVE, "robot": PYTHON["robot"]}),
    (["--fmus", "python", "--controller", "native"],
     {**PYTHON, "controller": NATIVE["controller"]}),
    (["--controller", "python", "--plant", "python"],
     {**PYTHON, "reference": NATIVE["reference"]}),
])
@pytest.mark.slow
def test_choices_pick_the_fmus_and_agree(models, tmp_path, capsys, options, expected):
    printed, data = _run(models, tmp_path / "chosen", capsys, *options)
    assert _chosen(printed) == expected
    _, native = _run(models, tmp_path / "native", capsys, "--fmus", "native")
    assert data.dtype.names == native.dtype.names and len(data) == 1001
    for name in data.dtype.names:
        scale = max(1.0, float(np.max(np.abs(native[name]))))
        assert np.max(np.abs(data[name] - native[name])) <= 1e-9 * scale, name


@pytest.mark.parametrize("option", ["--fmus", "--controller", "--plant"])
@pytest.mark.parametrize("value", ["cpp", "Native", ""])
def test_bad_choice_is_refused(models, tmp_path, capsys, option, value):
    with pytest.raises(SystemExit) as done:
        main(["run", "--models", str(models), "--out", str(tmp_path), option, value])
    assert done.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice" in err and "Traceback" not in err
    assert not tmp_path.joinpath("paper.csv").exists()


@pytest.mark.parametrize("setting", ["robot.substeps=0", "robot.substeps=10001",
                                     "robot.integrator=3", "reference.shape=5"])
def test_bad_value_is_the_same_line_for_both(models, tmp_path, capsys, setting):
    lines = {}
    for fmus in ("native", "python"):
        code = main(["run", "--models", str(models), "--stop-time", "0.1", "--out",
                     str(tmp_path / fmus), "--fmus", fmus, "--set", setting])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1, err
        lines[fmus] = err[0]
    assert lines["native"] == lines["python"]
    assert lines["native"].startswith(f"error: {setting.split('.')[0]}: set ")
    assert "returned fmi2Error" in lines["native"]

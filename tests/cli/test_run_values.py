"""`mgsta-cosim run` on bad values and bad FMUs (issue #9, items 6, 9, 10):
one `error:` line and exit 2, never a traceback, and nothing wrapped or
ignored silently."""
import shutil

import pytest

from mgsta_cosim import study
from mgsta_cosim.cosim import CoSimulationError

RANGE = "a whole number in [-2147483648, 2147483647]"


@pytest.fixture
def run(cli, models, tmp_path):
    """`run(*args)`: a 10 ms `mgsta-cosim run` into tmp_path/out, in this process."""
    def run(*args, models=models):
        return cli("run", "--stop-time", "0.01", "--models", models, "--out", tmp_path / "out",
                   *args)
    return run


@pytest.mark.parametrize("value", ["4294967297", "2147483648", "1e300", "inf", "nan", "2.5"])
def test_an_integer_that_does_not_fit_is_refused(run, value):
    done = run("--set", f"robot.substeps={value}")
    assert done.returncode == 2
    shown = repr(int(value)) if value.isdigit() else repr(float(value))
    assert done.stderr.splitlines() == [f"error: robot.substeps is Integer, cannot be set to "
                                        f"{shown} (it must be {RANGE})"]


@pytest.mark.parametrize("value", ["1000000000", "10001", "0"])
def test_unreasonable_substeps_are_refused_with_the_allowed_range(run, value):
    done = run("--set", f"robot.substeps={value}")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: robot: ")
    assert f"substeps = {value} must lie in [1, 10000]" in lines[0]


@pytest.mark.parametrize("value", ["1_000", "\u0661", "0x10", ""])
def test_a_value_that_is_not_a_decimal_number_is_refused(run, value):
    done = run("--set", f"robot.substeps={value}")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert f"'robot.substeps={value}': value '{value}' is not a number" in done.stderr


@pytest.mark.parametrize("name,source", [("controller.q[1]", "robot.qm[1]"),
                                         ("robot.nu[4]", "controller.nu[4]")])
def test_set_on_a_connected_input_is_refused(run, name, source):
    done = run("--set", f"{name}=1")
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"error: {name} is connected to {source}: its value "
                                        f"comes from there and cannot be set"]


@pytest.mark.slow
def test_set_on_an_unconnected_input_still_works(run):
    done = run("--set", "robot.w[1]=0.5")
    assert done.returncode == 0, done.stderr


@pytest.fixture
def broken_models(models, tmp_path):
    """A copy of the models folder, to break one FMU in."""
    folder = tmp_path / "models"
    shutil.copytree(models, folder)
    return folder


@pytest.mark.parametrize("damage,reason", [
    (lambda data: b"not a zip", "not a zip archive (or a truncated one)"),
    (lambda data: data[:len(data) // 2], "not a zip archive (or a truncated one)"),
])
def test_run_with_a_bad_fmu_is_one_line(run, broken_models, damage, reason):
    robot = broken_models / "OmniRobot.fmu"
    robot.write_bytes(damage(robot.read_bytes()))
    done = run("--controller", "native", models=broken_models)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"error: robot: cannot load OmniRobot.fmu: {reason}"]
    with pytest.raises(CoSimulationError) as info:
        study.system(broken_models, "native")
    assert str(info.value) == f"robot: cannot load OmniRobot.fmu: {reason}"

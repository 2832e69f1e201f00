"""Bad parameters and non-finite inputs give fmi2Error with a logged
reason; the instance survives, keeps the old value and never outputs NaN."""
import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from helpers import get, open_fmu

FMI2_ERROR = 3

BAD_CONTROLLER = [("p", 0.0), ("p", 0.6), ("p", -0.1), ("k1", 0.0), ("k2", -1.0), ("b", 0.0),
                  ("alpha", 0.0), ("beta", -1.0), ("k1", math.nan), ("b", math.inf),
                  ("Theta[2]", 0.0), ("Mn[1]", -1.0), ("v0[3]", math.nan)]
BAD_ROBOT_REAL = [("m1", 0.0), ("r", -0.042), ("ka", math.nan), ("fv[1]", -1e-4)]
BAD_ROBOT_INT = [("substeps", 0), ("substeps", -3), ("substeps", 10001), ("substeps", 10**9),
                 ("integrator", 3)]


def assert_error(call):
    with pytest.raises(FMICallException) as info:
        call()
    assert info.value.status == FMI2_ERROR


@pytest.mark.parametrize("name,value", BAD_CONTROLLER)
def test_bad_controller_parameter(models, name, value):
    with open_fmu(models / "MGSTAController.fmu", initialize=False) as (fmu, vr):
        fmu.setupExperiment(startTime=0.0)
        assert_error(lambda: fmu.setReal([vr[name]], [value]))
        kept = fmu.getReal([vr[name]])[0]
        assert math.isfinite(kept) and kept != value  # the default stays
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.setReal([vr["qd[1]"]], [1.0])
        fmu.doStep(0.0, 1e-3)
        assert np.all(np.isfinite(get(fmu, vr, "nu", 4) + get(fmu, vr, "v", 3)))


@pytest.mark.parametrize("name,value", BAD_ROBOT_REAL)
def test_bad_robot_parameter(models, name, value):
    with open_fmu(models / "OmniRobot.fmu", initialize=False) as (fmu, vr):
        assert_error(lambda: fmu.setReal([vr[name]], [value]))


@pytest.mark.parametrize("name,value", BAD_ROBOT_INT)
def test_bad_robot_integer_parameter(models, name, value):
    with open_fmu(models / "OmniRobot.fmu", initialize=False) as (fmu, vr):
        assert_error(lambda: fmu.setInteger([vr[name]], [value]))
        assert fmu.getInteger([vr[name]])[0] == 1  # default kept


def test_the_largest_substeps_is_accepted(models):
    with open_fmu(models / "OmniRobot.fmu", initialize=False) as (fmu, vr):
        fmu.setInteger([vr["substeps"]], [10000])
        assert fmu.getInteger([vr["substeps"]])[0] == 10000


@pytest.mark.parametrize("fmu_name,input_name", [("MGSTAController", "q[1]"),
                                                 ("MGSTAController", "dqd[3]"),
                                                 ("OmniRobot", "nu[2]"), ("OmniRobot", "w[1]")])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_non_finite_input(models, fmu_name, input_name, value):
    with open_fmu(models / f"{fmu_name}.fmu") as (fmu, vr):
        fmu.setReal([vr[input_name]], [0.25])
        assert_error(lambda: fmu.setReal([vr[input_name]], [value]))
        assert fmu.getReal([vr[input_name]]) == [0.25]
        fmu.doStep(0.0, 1e-3)
        outputs = [v for v in vr if v.split("[")[0] in ("q", "dq", "nu", "u", "s", "v")]
        assert np.all(np.isfinite(fmu.getReal([vr[v] for v in outputs])))


def test_error_reason_is_logged(models):
    """The master's error names the instance, the call, and the FMU's reason."""
    from mgsta_cosim import study

    result = study.run(models, start_values={"controller.p": 0.7}, stop_time=0.01)
    assert len(result.data) == 0
    assert "controller: set p" in result.error and "p = 0.7 must lie in (0, 0.5]" in result.error

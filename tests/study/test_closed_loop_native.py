"""Choosing implementations in the study: `system` and `run` take `fmus`
(all three) and `controller` / `plant` (one), the build writes
ClosedLoopNative.ssp (all native, ClosedLoop.ssp's parameter sets), and
the all-native paper run gives the paper's summary numbers."""
from pathlib import Path

import numpy as np
import pytest

from mgsta_cosim import study
from mgsta_cosim.cosim import CoSimulationError, open_ssp, simulate_system
from mgsta_cosim.study import metrics

PYTHON = {"robot": "OmniRobot.fmu", "controller": "MGSTAController.fmu",
          "reference": "Reference.fmu"}
NATIVE = {"robot": "OmniRobotNative.fmu", "controller": "MGSTAControllerNative.fmu",
          "reference": "ReferenceNative.fmu"}


def _files(system) -> dict[str, str]:
    return {c.name: Path(c.fmu).name for c in system.components}


@pytest.mark.parametrize("kwargs,expected", [
    ({}, PYTHON),
    ({"fmus": "native"}, NATIVE),
    ({"fmus": "python"}, PYTHON),
    ({"controller": "native"}, {**PYTHON, "controller": NATIVE["controller"]}),
    ({"fmus": "native", "controller": "python"}, {**NATIVE, "controller": PYTHON["controller"]}),
    ({"fmus": "native", "plant": "python"}, {**NATIVE, "robot": PYTHON["robot"]}),
    ({"fmus": "python", "plant": "native", "controller": "native"},
     {**NATIVE, "reference": PYTHON["reference"]}),
])
def test_system_takes_the_choice(models, kwargs, expected):
    assert _files(study.system(models, **kwargs)) == expected


def test_controller_stays_the_second_argument(models):
    assert _files(study.system(models, "native")) == {**PYTHON, "controller": NATIVE["controller"]}


@pytest.mark.parametrize("kwargs", [{"fmus": "cpp"}, {"controller": "Native"}, {"plant": "c"},
                                    {"fmus": ""}])
def test_unknown_implementation_is_one_line(models, kwargs):
    with pytest.raises(CoSimulationError) as err:
        study.system(models, **kwargs)
    assert "\n" not in str(err.value) and "choose from native, python" in str(err.value)


def test_build_writes_the_all_native_ssp_with_the_same_sets(models):
    with open_ssp(models / "ClosedLoop.ssp") as python, \
            open_ssp(models / "ClosedLoopNative.ssp") as native:
        assert _files(python) == PYTHON and _files(native) == NATIVE
        assert native.name == "ClosedLoopNative"
        assert native.connections == python.connections
        assert list(native.parameter_sets) == list(python.parameter_sets) == list(study.SCENARIOS)
        for name, values in python.parameter_sets.items():
            assert native.parameter_sets[name] == values, name
            # every parameter of robot (15 of them its sensors and saturation), controller, reference
            assert len(values) == (44 + 15) + 24 + 11


def test_the_native_ssp_runs_as_the_study_does(models):
    through_ssp = simulate_system(models / "ClosedLoopNative.ssp", stop_time=2.0, step=1e-3,
                                  parameter_set="disturbed")
    through_study = study.run(models, "disturbed", stop_time=2.0, fmus="native")
    assert through_study.error is None
    for name in through_study.data.dtype.names:
        assert np.array_equal(through_ssp[name], through_study.data[name]), name


def test_all_native_paper_run_gives_the_paper_summary(models):
    run = study.run(models, "paper", stop_time=10.0, fmus="native")
    assert run.error is None
    values = metrics.summary(run.data, run.wall_time)
    assert round(values["reaching time (s)"], 3) == 2.674
    assert float(f"{values['steady sup ||s||']:.3g}") == 2.74e-4

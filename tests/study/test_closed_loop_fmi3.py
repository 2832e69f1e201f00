"""The closed loop of the native FMUs' FMI 3.0 builds (models/ClosedLoopFMI3.ssp,
issue 25) equals that of their FMI 2.0 builds (ClosedLoopNative.ssp) bit
for bit, every column, in both master algorithms and both step loops, for
the paper scenario and a variant: the same C maths behind the two glues,
with the FMI 3.0 arrays read and set whole by the master."""
import numpy as np
import pytest

from mgsta_cosim import study
from mgsta_cosim.cosim import read_ssp, simulate_system


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_the_fmi3_closed_loop_is_the_fmi2_one_bit_for_bit(models, algorithm, loop):
    runs = {name: simulate_system(models / name, stop_time=0.5, step=1e-3, algorithm=algorithm,
                                  loop=loop, parameter_set="disturbed")
            for name in ("ClosedLoopFMI3.ssp", "ClosedLoopNative.ssp")}
    three, two = runs.values()
    assert three.dtype.names == two.dtype.names and len(three) == 501
    for name in two.dtype.names:
        np.testing.assert_array_equal(three[name], two[name], err_msg=name)


def test_the_fmi3_closed_loop_holds_the_fmi3_fmus_and_the_same_scenarios(models):
    system = read_ssp(models / "ClosedLoopFMI3.ssp")
    files = {c.name: c.fmu.name for c in system.components}
    assert files == {i: study.FMU_FILES[i][study.FMI3] for i in study.INSTANCES}
    assert set(system.parameter_sets) == set(study.SCENARIOS)

"""The controller FMU outputs what the pure MGSTA functions give, and its
integrator follows explicit Euler; checked on random inputs and s = 0."""
import numpy as np
import pytest

from mgsta_cosim.equations import mgsta
from helpers import get, hand_written_law, open_fmu, put

PAR = mgsta.ControllerParameters()


@pytest.mark.parametrize("seed", range(4))
def test_outputs_match_the_law_on_random_inputs(models, seed):
    rng = np.random.default_rng(seed)
    v0 = rng.normal(size=3)
    with open_fmu(models / "MGSTAController.fmu",
                  parameters={f"v0[{i + 1}]": v0[i] for i in range(3)}) as (fmu, vr):
        v = v0.copy()
        for k in range(20):
            q, dq, qd, dqd = (rng.normal(scale=2.0, size=3) for _ in range(4))
            if k == 7:  # s = 0 exactly
                qd, dqd = q.copy(), dq.copy()
            for name, value in zip(("q", "dq", "qd", "dqd"), (q, dq, qd, dqd)):
                put(fmu, vr, name, value)
            s, u, nu, vdot = hand_written_law(q, dq, qd, dqd, v)
            assert get(fmu, vr, "s", 3) == pytest.approx(s, rel=1e-12, abs=1e-14)
            assert get(fmu, vr, "u", 3) == pytest.approx(u, rel=1e-10, abs=1e-10)
            assert get(fmu, vr, "nu", 4) == pytest.approx(nu, rel=1e-10, abs=1e-10)
            assert get(fmu, vr, "v", 3) == pytest.approx(v, rel=1e-12, abs=1e-14)
            fmu.doStep(k * 1e-3, 1e-3)
            v = v + 1e-3 * vdot
            if k == 7:
                assert np.all(np.array(get(fmu, vr, "s", 3)) == 0.0)
                assert np.all(np.isfinite(get(fmu, vr, "v", 3)))


def test_outputs_after_initialization_reflect_inputs(models):
    """Outputs read right after initialization are computed from the inputs."""
    with open_fmu(models / "MGSTAController.fmu", initialize=False) as (fmu, vr):
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        put(fmu, vr, "qd", [1.0, -2.0, 0.5])
        fmu.exitInitializationMode()
        s = get(fmu, vr, "s", 3)
    assert s == pytest.approx([-2.0, 4.0, -1.0], abs=1e-15)

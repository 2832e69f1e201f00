"""Reference.fmu outputs the analytic trajectories at t_k = k h."""
import math

import pytest

from helpers import get, open_fmu


def test_line_is_the_papers_reference(models):
    with open_fmu(models / "Reference.fmu") as (fmu, vr):
        for k in range(2000):
            fmu.doStep(k * 1e-3, 1e-3)
        assert get(fmu, vr, "qd", 3) == pytest.approx([1.0, 1.0, math.pi / 4], rel=1e-12)
        assert get(fmu, vr, "dqd", 3) == [0.5, 0.5, 0.0]


def test_circle(models):
    R, w, cx, cy, heading = 2.0, 0.7, 1.0, -1.0, 0.3
    with open_fmu(models / "Reference.fmu", initialize=False) as (fmu, vr):
        fmu.setupExperiment(startTime=0.0)
        fmu.setInteger([vr["shape"]], [2])
        fmu.setReal([vr["radius"], vr["omega"], vr["center[1]"], vr["center[2]"], vr["start[3]"]],
                    [R, w, cx, cy, heading])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        for k in range(100):
            fmu.doStep(k * 0.03, 0.03)
        t = 3.0
        assert get(fmu, vr, "qd", 3) == pytest.approx(
            [cx + R * math.cos(w * t), cy + R * math.sin(w * t), heading], rel=1e-12)
        assert get(fmu, vr, "dqd", 3) == pytest.approx(
            [-R * w * math.sin(w * t), R * w * math.cos(w * t), 0.0], rel=1e-12, abs=1e-15)

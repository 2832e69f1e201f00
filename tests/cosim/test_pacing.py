"""Real-time pacing (issue 23, item 3): a paced run cannot end before its
last point's deadline, every point is reported, a step slower than the
wall clock allows is counted late; no timing is asserted beyond those
bounds (benchmarks/bench_real_time.py measures the jitter)."""
import math

import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, CoSimulationError, simulate
from mgsta_cosim.cosim.pacing import Pacer


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_a_paced_run_reports_every_point_and_takes_its_span(fmus, loop):
    reports = []
    data = simulate([Component("s", fmus["Slow"])], [], 0.5, 1e-2, loop=loop, real_time=10.0,
                    on_pacing=reports.append)
    assert len(data) == 51
    (report,) = reports
    assert report["points"] == 50 and report["factor"] == 10.0
    assert report["wall_time_s"] >= 0.5 / 10.0           # the last deadline: t_N / factor
    assert report["lateness_p50_s"] <= report["lateness_p99_s"] <= report["lateness_max_s"]
    assert report["lateness_p50_s"] >= 0


@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_steps_slower_than_the_clock_are_counted_late(fmus, loop):
    reports = []
    # every doStep sleeps 20 ms, the points are 10 ms apart in real time
    simulate([Component("s", fmus["Slow"], {"delay": 0.02})], [], 0.1, 1e-2, loop=loop,
             real_time=1.0, on_pacing=reports.append)
    (report,) = reports
    assert report["late_points"] == report["points"] == 10
    assert report["min_slack_s"] < 0
    assert report["lateness_max_s"] >= 10 * 0.01          # 20 ms a step against 10 ms


def test_the_report_of_a_pacer_by_hand():
    # the clock reads: 0 (t0 = 1 s), 0.2 (the work of t = 1.5 s ended; its deadline
    # is 0.25), 0.3 (past the deadline: no sleep), 0.3 (released), 0.4 (the report)
    readings = iter([0.0, 0.0, 0.2, 0.3, 0.3, 0.4])
    pacer = Pacer(2.0, 1.0, clock=lambda: next(readings))
    pacer.begin()
    pacer.wait(1.5)
    report = pacer.report()
    assert report["points"] == 1 and report["late_points"] == 0
    assert math.isclose(report["min_slack_s"], 0.05)
    assert math.isclose(report["lateness_max_s"], 0.05)
    assert math.isclose(report["wall_time_s"], 0.4)


@pytest.mark.parametrize("factor", [0, -1, math.inf, math.nan, "fast"])
def test_a_bad_factor_is_refused(fmus, factor):
    with pytest.raises(CoSimulationError, match="real-time factor must be a positive number"):
        simulate([Component("s", fmus["Slow"])], [], 0.1, 1e-2, real_time=factor)

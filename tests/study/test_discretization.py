"""The discretizations on the robot closed loop (all native, 10 s at 1 ms):
with the true plant as the nominal model (kappa = 1) the implicit law with
disturbance prediction removes the numerical chattering (steady sup||s||
<= 1e-6 with and without w(t), total variation of nu <= 0.1 V/s over the
last half), the plain implicit law too without w(t) and to O(h) with it;
with the paper's nominal (kappa_3 = 40.6, outside both implicit laws'
ranges) both implicit laws are worse than explicit Euler."""
import numpy as np
import pytest

from mgsta_cosim.study import discretization as D
from mgsta_cosim.study import metrics

EXPLICIT, IMPLICIT, IMPLICIT_D = 1, 2, 3


@pytest.fixture(scope="module")
def summary(models):
    cache = {}

    def get(scenario, code, step=1e-3):
        key = (scenario, code, step)
        if key not in cache:
            result = D.run_discretized(models, scenario, code, step)
            assert result.error is None, result.error
            cache[key] = metrics.summary(result.data, result.wall_time)
        return cache[key]
    return get


@pytest.mark.parametrize("scenario", ["matched", "matched-disturbed"])
def test_implicit_d_with_the_matched_nominal_is_chattering_free(summary, scenario):
    s = summary(scenario, IMPLICIT_D)
    assert s["steady sup ||s||"] <= 1e-6
    assert s["chattering index (V/s)"] <= 0.1
    explicit = summary(scenario, EXPLICIT)
    assert explicit["steady sup ||s||"] > 100 * s["steady sup ||s||"]
    assert explicit["chattering index (V/s)"] > 1000 * s["chattering index (V/s)"]


def test_implicit_without_disturbance_reaches_the_origin_and_with_it_an_order_h_floor(summary):
    assert summary("matched", IMPLICIT)["steady sup ||s||"] <= 1e-6
    floors = [summary("matched-disturbed", IMPLICIT, h)["steady sup ||s||"] for h in (1e-3, 2e-3)]
    assert floors[0] > 1e-5
    assert floors[1] / floors[0] == pytest.approx(2.0, rel=0.25)  # s = h f: linear in h


@pytest.mark.parametrize("scenario", ["paper", "disturbed"])
def test_with_the_papers_nominal_the_implicit_laws_are_worse(summary, scenario):
    explicit = summary(scenario, EXPLICIT)["steady sup ||s||"]
    for code in (IMPLICIT, IMPLICIT_D):
        assert summary(scenario, code)["steady sup ||s||"] > 1.5 * explicit


@pytest.mark.parametrize("scenario", D.SCENARIOS)
def test_every_law_reaches_in_finite_time(summary, scenario):
    for code in D.DISCRETIZATIONS:
        assert np.isfinite(summary(scenario, code)["reaching time (s)"])

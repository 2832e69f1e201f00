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


@pytest.fixture(scope="module")
def under(models):
    """The matched-disturbed loop of each discretization under a plant
    condition of D.CONDITIONS: (condition, code) -> summary."""
    cache = {}

    def get(condition, code):
        if (condition, code) not in cache:
            result = D.run_discretized(models, "matched-disturbed", code,
                                       plant=D.CONDITIONS[condition])
            assert result.error is None, result.error
            cache[condition, code] = metrics.summary(result.data, result.wall_time)
        return cache[condition, code]
    return get


@pytest.mark.slow
def test_noise_ends_implicit_d_advantage(under):
    """Issue #20: with sigma = 1e-4 on q and dq implicit-d's floor rises
    from below 1e-6 to above plain implicit's, and every law's floor is
    set by the noise (within a factor 2 of each other)."""
    noisy = f"noise sigma {D.NOISE:g}"
    assert under("ideal", IMPLICIT_D)["steady sup ||s||"] < 1e-6
    floors = {code: under(noisy, code)["steady sup ||s||"] for code in (EXPLICIT, IMPLICIT, IMPLICIT_D)}
    assert floors[IMPLICIT_D] > floors[IMPLICIT] and floors[IMPLICIT_D] > 1000 * 1e-6
    assert max(floors.values()) < 2 * min(floors.values())
    assert under(noisy, IMPLICIT_D)["chattering index (V/s)"] > 1000 * \
        under("ideal", IMPLICIT_D)["chattering index (V/s)"]


@pytest.mark.slow
def test_one_step_of_delay_makes_implicit_d_chatter_like_explicit_euler(under):
    """Issue #20: 411 V/s with one sample of delay; plain implicit keeps its floor."""
    late = under("delay 1 step", IMPLICIT_D)
    assert late["chattering index (V/s)"] > 100
    assert late["chattering index (V/s)"] > 0.5 * under("delay 1 step", EXPLICIT)["chattering index (V/s)"]
    assert under("delay 1 step", IMPLICIT)["steady sup ||s||"] == pytest.approx(
        under("ideal", IMPLICIT)["steady sup ||s||"], rel=0.05)


def test_a_table_of_conditions_has_their_column():
    row = {"scenario": "matched", "discretization": "implicit", "h": 1e-3, "reaching": 2.0412,
           "steady": 2.64e-4, "chattering": 0.0711, "condition": "delay 1 step"}
    assert D.markdown([row]).splitlines() == [
        "| scenario | plant | discretization | steady sup‖s‖ | chattering (V/s) | reaching (s) |",
        "| --- | --- | --- | --- | --- | --- |",
        "| matched | delay 1 step | implicit | 0.000264 | 0.0711 | 2.041 |"]
    assert "plant" not in D.markdown([{k: v for k, v in row.items() if k != "condition"}])

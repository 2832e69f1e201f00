"""The search (mgsta_cosim.tune.optimiser) on cheap problems with known
optima: a constrained quadratic in (k1, k2) whose optimum is the
projection onto the constraint's boundary, a choice variable, the trials
cap, the seed's determinism and the cache's replay (resume)."""
import math

import pytest

from mgsta_cosim.tune.objective import objective_value
from mgsta_cosim.tune.optimiser import Trial, best, search
from mgsta_cosim.tune.spec import Variable

K = [Variable("controller.k1", 0.0, 5.0), Variable("controller.k2", 0.0, 5.0)]
CONSTRAINTS = {"max_nu.max": {"max": 3.0}}


def quadratic(values, calls=None):
    """(k1 - 3)^2 + (k2 - 2)^2 as the objective statistic, k1 + k2 as the
    constrained one (<= 3): the optimum is the projection of (3, 2) onto
    k1 + k2 = 3, (2, 1), of objective 2."""
    if calls is not None:
        calls.append(dict(values))
    k1, k2 = values["controller.k1"], values["controller.k2"]
    stats = {"reaching_time.p95": (k1 - 3) ** 2 + (k2 - 2) ** 2, "max_nu.max": k1 + k2}
    return Trial(values=values, stats=stats, feasible=k1 + k2 <= 3,
                 objective=objective_value(stats, "reaching_time.p95", CONSTRAINTS))


def test_the_constrained_quadratic_is_solved():
    found = search(K, quadratic, trials=600, seed=1, popsize=10)
    top = best(found)
    assert top["feasible"]
    assert top["values"]["controller.k1"] == pytest.approx(2.0, abs=0.1)
    assert top["values"]["controller.k2"] == pytest.approx(1.0, abs=0.1)
    assert top["stats"]["reaching_time.p95"] == pytest.approx(2.0, abs=0.05)


def test_a_choice_is_searched_by_its_index():
    variables = [*K, Variable("controller.discretization", choices=(1, 2, 3))]

    def evaluate(values):
        trial = quadratic(values)
        trial["objective"] += 0.0 if values["controller.discretization"] == 3 else 10.0
        return trial
    found = search(variables, evaluate, trials=300, seed=2, popsize=8)
    assert {t["values"]["controller.discretization"] for t in found} == {1, 2, 3}
    assert best(found)["values"]["controller.discretization"] == 3


def test_a_log_variable_stays_in_its_range():
    variables = [Variable("controller.k1", 10.0, 1000.0, log=True)]
    found = search(variables, lambda v: Trial(values=v, stats={}, feasible=True,
                                              objective=abs(math.log10(v["controller.k1"]) - 2)),
                   trials=120, seed=3)
    assert all(10.0 <= t["values"]["controller.k1"] <= 1000.0 for t in found)
    assert best(found)["values"]["controller.k1"] == pytest.approx(100.0, rel=0.05)


def test_trials_caps_the_distinct_candidates():
    calls = []
    found = search(K, lambda v: quadratic(v, calls), trials=17, seed=4)
    assert len(found) == len(calls) == 17
    assert len({tuple(c.values()) for c in calls}) == 17


def test_the_same_seed_gives_the_same_search():
    first = search(K, quadratic, trials=40, seed=5)
    again = search(K, quadratic, trials=40, seed=5)
    other = search(K, quadratic, trials=40, seed=6)
    assert [t["values"] for t in first] == [t["values"] for t in again]
    assert [t["values"] for t in first] != [t["values"] for t in other]


def test_a_cache_replays_the_search_and_runs_only_new_candidates():
    cache, calls = {}, []
    search(K, quadratic, trials=15, seed=7, cache=cache)
    assert len(cache) == 15
    resumed = search(K, lambda v: quadratic(v, calls), trials=30, seed=7, cache=cache)
    fresh = search(K, quadratic, trials=30, seed=7)
    assert len(calls) == 15
    assert [t["values"] for t in resumed] == [t["values"] for t in fresh]

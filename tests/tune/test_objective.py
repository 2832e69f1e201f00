"""A candidate's campaign rows as statistics, and the constraints'
violation (mgsta_cosim.tune.objective), against sums done by hand."""
import math

import pytest

from mgsta_cosim.campaign import METRICS
from mgsta_cosim.tune.objective import (INFEASIBLE, MAX_VIOLATION, objective_value,
                                        statistic_problem, statistics, violation)


def rows(values, statuses=None):
    """Campaign rows whose every metric is the matching entry of `values`."""
    statuses = statuses or ["converged"] * len(values)
    return [{**{m: v for m in METRICS}, "status": s} for v, s in zip(values, statuses)]


def test_percentiles_are_values_of_the_runs():
    stats = statistics(rows([float(v) for v in range(1, 21)]))
    # 'higher': the sorted value at index ceil(q (n - 1)), n = 20
    assert stats["reaching_time.p95"] == 20.0   # ceil(0.95 * 19) = 19
    assert stats["floor_s.p50"] == 11.0         # ceil(0.5 * 19) = 10
    assert stats["max_nu.max"] == 20.0
    assert stats["chattering.mean"] == pytest.approx(10.5)
    assert stats["converged"] == 1.0


def test_a_run_without_a_value_counts_as_the_worst():
    stats = statistics(rows([1.0, 2.0, math.nan, 3.0], ["converged", "converged",
                                                        "not converged", "converged"]))
    assert stats["converged"] == 0.75
    assert stats["reaching_time.max"] == math.inf
    assert stats["reaching_time.p50"] == 3.0    # sorted 1, 2, 3, inf: index ceil(1.5) = 2


def test_the_violation_is_the_log_of_each_broken_ratio():
    constraints = {"floor_s.p95": {"max": 1e-5}, "converged": {"min": 1.0}}
    assert violation({"floor_s.p95": 1e-5, "converged": 1.0}, constraints) == 0.0
    # floor ten times its bound: log10(1 + 9) = 1; converged 0.5: log10(1 + 0.5)
    assert violation({"floor_s.p95": 1e-4, "converged": 0.5}, constraints) == \
        pytest.approx(1.0 + math.log10(1.5))
    assert violation({"floor_s.p95": math.inf, "converged": 1.0}, constraints) == MAX_VIOLATION


def test_the_objective_adds_the_weighted_violation():
    constraints = {"max_nu.max": {"max": 12.0}}
    assert objective_value({"reaching_time.p95": 2.0, "max_nu.max": 12.0},
                           "reaching_time.p95", constraints) == 2.0
    assert objective_value({"reaching_time.p95": 2.0, "max_nu.max": 120.0},
                           "reaching_time.p95", constraints) == \
        pytest.approx(2.0 + INFEASIBLE * math.log10(1 + 108 / 12))
    assert objective_value({"reaching_time.p95": math.inf, "max_nu.max": 1.0},
                           "reaching_time.p95", constraints) == INFEASIBLE


@pytest.mark.parametrize("name, ok", [("converged", True), ("floor_s.p95", True),
                                      ("floor_s.p99", False), ("speed.max", False), (3, False)])
def test_statistic_names(name, ok):
    assert (statistic_problem(name) is None) == ok

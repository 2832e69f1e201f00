"""Distributions and sampling methods (issue #11, item 2): seeded, bounds
respected, the Latin hypercube stratified, the grid full, each random
run's point its own (independent of the number of runs)."""
import numpy as np
import pytest
from scipy.stats import norm

from mgsta_cosim.campaign import Distribution, run_seed, unit_points
from mgsta_cosim.campaign.sampling import grid_size

DISTS = [Distribution("robot.m1", "uniform", 2.24, 3.36),
         Distribution("controller.k1", "normal", 30.0, 50.0, mean=40.0, sd=8.0),
         Distribution("robot.integrator", "choices", choices=(1, 2)),
         Distribution("robot.fv[1]", "uniform", 0.5e-4, 1.5e-4, levels=4)]


def values(method, runs, seed=7):
    return [[d.value(u) for d, u in zip(DISTS, point)]
            for point in unit_points(method, DISTS, runs, seed)]


def test_distribution_values_are_the_inverse_cdf():
    u = Distribution("a.x", "uniform", -2.0, 6.0)
    assert u.value(0.0) == -2.0 and u.value(0.25) == 0.0
    n = Distribution("a.x", "normal", mean=1.0, sd=2.0)
    assert n.value(0.5) == pytest.approx(1.0)
    assert n.value(norm.cdf(1.0)) == pytest.approx(3.0)  # one sd above the mean
    clipped = Distribution("a.x", "normal", 0.0, 1.5, mean=1.0, sd=2.0)
    assert clipped.value(0.999) == 1.5 and clipped.value(0.001) == 0.0
    c = Distribution("a.x", "choices", choices=(10, 20, 30))
    assert [c.value(u) for u in (0.0, 0.33, 0.34, 0.99)] == [10, 10, 20, 30]


@pytest.mark.parametrize("method", ["lhs", "random", "grid"])
def test_bounds_respected_and_seeded(method):
    first = values(method, 200)
    assert first == values(method, 200)  # the same seed, the same values
    if method != "grid":
        assert first != values(method, 200, seed=8)
    cols = list(zip(*first))
    assert 2.24 <= min(cols[0]) and max(cols[0]) <= 3.36
    assert 30.0 <= min(cols[1]) and max(cols[1]) <= 50.0
    assert set(cols[2]) <= {1, 2}
    assert 0.5e-4 <= min(cols[3]) and max(cols[3]) <= 1.5e-4


def test_latin_hypercube_is_stratified():
    runs = 50
    points = unit_points("lhs", DISTS, runs, 3)
    assert points.shape == (runs, 4)
    for column in points.T:  # every stratum [k/n, (k+1)/n) holds exactly one run
        assert sorted(np.floor(column * runs).astype(int)) == list(range(runs))


def test_random_run_points_do_not_depend_on_the_run_count():
    ten = unit_points("random", DISTS, 10, 5)
    assert np.array_equal(unit_points("random", DISTS, 4, 5), ten[:4])
    assert np.array_equal(ten[3], np.random.default_rng(run_seed(5, 3)).random(4))


def test_grid_is_the_full_product_of_levels():
    assert grid_size(DISTS) == 3 * 3 * 2 * 4
    points = unit_points("grid", DISTS, 1000, 0)
    assert len(points) == 72  # at most the grid
    assert len({tuple(p) for p in points}) == 72
    assert sorted({round(p, 12) for p in points[:, 0]}) == pytest.approx([1 / 6, 1 / 2, 5 / 6])
    assert sorted(set(points[:, 3])) == pytest.approx([1 / 8, 3 / 8, 5 / 8, 7 / 8])
    assert sorted({DISTS[2].value(u) for u in points[:, 2]}) == [1, 2]
    assert len(unit_points("grid", DISTS, 5, 0)) == 5


def test_run_seeds_are_fixed_and_distinct():
    seeds = [run_seed(11, i) for i in range(100)]
    assert seeds == [run_seed(11, i) for i in range(100)]
    assert len(set(seeds)) == 100 and all(0 <= s < 2 ** 32 for s in seeds)
    assert seeds[0] == int(np.random.SeedSequence(11, spawn_key=(0,)).generate_state(1)[0])

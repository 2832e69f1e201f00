"""The run summary when a run diverges (issue #9, item 18): the reaching
time shows as 'not reached', never nan, and `divergence` says so."""
import numpy as np

from mgsta_cosim.study import metrics


def table(s_norm):
    """A run table of len(s_norm) rows at 1 ms whose ||s|| is s_norm (s along e1)."""
    names = (["time"] + [f"controller.s[{i}]" for i in (1, 2, 3)])
    data = np.zeros(len(s_norm), dtype=[(n, "f8") for n in names])
    data["time"] = np.arange(len(s_norm)) * 1e-3
    data["controller.s[1]"] = s_norm
    return data


def test_a_reaching_time_never_reached_shows_as_not_reached():
    values = {"reaching time (s)": float("nan"), "steady sup ||s||": 2.0}
    text = metrics.format_summary(values, "Summary")
    assert "not reached" in text.splitlines()[2] and "nan" not in text
    assert text.splitlines()[3].endswith("2")


def test_a_growing_s_is_a_divergence_and_a_shrinking_one_is_not():
    growing = table(np.logspace(0, 18, 11))
    line = metrics.divergence(growing)
    assert line == "the run diverged: ||s|| went from 1 at t = 0 s to 1e+18 at t = 0.01 s"
    assert metrics.divergence(table(np.logspace(0, -6, 11))) is None
    assert metrics.divergence(table(np.array([1.0, float("nan")]))) is not None
    assert np.isnan(metrics.reaching_time(growing["time"], np.logspace(0, 18, 11)))

"""The campaign's histograms (results.histogram): a log x axis where the
metric spans decades, the values not drawn counted in the title."""
import numpy as np
from matplotlib.figure import Figure

from mgsta_cosim.campaign import results


def drawn(values) -> tuple:
    """The axes `results.histogram` drew `values` onto, and the bar heights."""
    ax = Figure().subplots()
    results.histogram(ax, np.array(values, float), "floor_s")
    return ax, np.array([p.get_height() for p in ax.patches])


def test_decades_are_drawn_on_a_log_axis_with_log_bins():
    values = [1e-6, 2e-6, 1e-3, 0.5, 0.0, float("nan")]  # 5.7 decades, a zero, a nan
    ax, heights = drawn(values)
    assert ax.get_xscale() == "log"
    edges = [p.get_x() for p in ax.patches]
    assert np.allclose(np.diff(np.log10(edges)), np.log10(0.5 / 1e-6) / 20)  # equal in log
    assert heights.sum() == 4  # the positive values, each in a bar
    assert ax.get_title() == "floor_s\n(log x, not shown: 1 <= 0, 1 nan)"


def test_a_narrow_metric_stays_linear():
    ax, heights = drawn([1.0, 2.0, 50.0, 0.0])  # 1.7 decades: linear, the zero drawn
    assert ax.get_xscale() == "linear"
    assert heights.sum() == 4
    assert ax.get_title() == "floor_s"

"""The paper's figures (issue #13, items 1 and 2) on run tables with closed
forms: ||s|| = e^-t (so the reaching time is the first grid time after
ln 100), q = q_d + e^-t·(1, 2, 3)·1e-3, nu chattering ±0.02 around sines."""
import math

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba

from mgsta_cosim.study import plots

H = 0.01
"""Step of the test tables (s)."""
NAMES = (["time"] + [f"controller.s[{i}]" for i in (1, 2, 3)]
         + [f"robot.q[{i}]" for i in (1, 2, 3)] + [f"reference.qd[{i}]" for i in (1, 2, 3)]
         + [f"controller.nu[{j}]" for j in (1, 2, 3, 4)])


def table(stop=10.0, rate=1.0, scale=1.0):
    """A run table of stop/H + 1 rows at t_k = k·H: ||s|| = scale·e^(-rate·t)."""
    data = np.zeros(int(round(stop / H)) + 1, dtype=[(n, "f8") for n in NAMES])
    t = np.arange(len(data)) * H
    data["time"] = t
    decay = scale * np.exp(-rate * t)
    data["controller.s[1]"], data["controller.s[2]"] = 0.6 * decay, -0.8 * decay
    for i, qd in enumerate((0.5 * t, 0.5 * t, np.full_like(t, math.pi / 4)), start=1):
        data[f"reference.qd[{i}]"] = qd
        data[f"robot.q[{i}]"] = qd + 1e-3 * i * np.exp(-t)
    chatter = 0.02 * (-1.0) ** np.arange(len(t))
    for j in (1, 2, 3, 4):  # a start of ±12 V, then ±0.02 V chattering around a sine
        data[f"controller.nu[{j}]"] = (-1) ** j * 12 * np.exp(-10 * t) + 0.1 * j * np.sin(t) + chatter
    return data


def vector(data, name, size):
    return np.stack([data[f"{name}[{i}]"] for i in range(1, size + 1)], axis=1)


def lines_of(ax):
    """The data lines of `ax` (without the reaching threshold)."""
    return [line for line in ax.get_lines() if len(line.get_xdata()) > 2]


def has_line(ax, x, y):
    return any(np.array_equal(line.get_xdata(), x) and np.array_equal(line.get_ydata(), y)
               for line in ax.get_lines())


@pytest.mark.slow
def test_figures_are_written_in_each_format(tmp_path):
    paths = plots.figures({"a": table(stop=1.0)}, tmp_path, "run", formats=("png", "pdf", "svg"))
    assert [p.name for p in paths] == plots.figure_names("run", ("png", "pdf", "svg"))
    assert {p.name for p in tmp_path.iterdir()} == {
        f"run_{kind}.{fmt}" for kind in ("sliding", "configuration", "voltages")
        for fmt in ("png", "pdf", "svg")}
    for path in paths:
        head = path.read_bytes()[:300]
        expected = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF"}.get(path.suffix[1:])
        assert head.startswith(expected) if expected else b"<svg" in head, path.name


@pytest.mark.slow
def test_png_files_are_print_quality(tmp_path):
    figures = plots.draw({"a": table()})
    plots.figures({"a": table()}, tmp_path, "run")
    for kind, figure in figures.items():
        png = (tmp_path / f"run_{kind}.png").read_bytes()
        width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
        inches = figure.get_size_inches()
        assert (width, height) == (round(inches[0] * 200), round(inches[1] * 200)), kind


def test_an_unknown_format_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="jpg"):
        plots.figures({"a": table()}, tmp_path, "run", formats=("png", "jpg"))
    assert list(tmp_path.iterdir()) == []


def test_an_overlay_has_every_runs_lines_in_each_figure():
    runs = {"fast": table(rate=2.0), "slow": table(rate=0.5, scale=2.0)}
    figures = plots.draw(runs)
    for label, data in runs.items():
        t = data["time"]
        sliding, norm = figures["sliding"].axes[:2]
        for i in range(3):
            assert has_line(sliding, t, data[f"controller.s[{i + 1}]"]), (label, i)
        assert has_line(norm, t, np.linalg.norm(vector(data, "controller.s", 3), axis=1))
        config = figures["configuration"].axes
        for i in range(3):
            assert has_line(config[i], t, data[f"robot.q[{i + 1}]"]), (label, i)
            assert has_line(config[i], t, data[f"reference.qd[{i + 1}]"]), (label, i)
        for j in range(4):
            assert has_line(figures["voltages"].axes[0], t, data[f"controller.nu[{j + 1}]"])


def test_with_several_runs_colours_tell_runs_apart_and_the_legend_names_them():
    runs = {"fast": table(rate=2.0), "slow": table(rate=0.5)}
    sliding = plots.draw(runs)["sliding"].axes[0]
    colours = [{to_rgba(line.get_color()) for line in lines_of(sliding) for i in (1, 2)
                if np.array_equal(line.get_ydata(), data[f"controller.s[{i}]"])}
               for data in runs.values()]
    assert all(len(c) == 1 for c in colours) and colours[0] != colours[1]
    styles = {line.get_linestyle() for line in lines_of(sliding)}
    assert len(styles) == 3  # one per component
    texts = [t.get_text() for t in sliding.get_legend().get_texts()]
    assert {"fast", "slow"} <= set(texts) and {"$s_1$ (m/s)", "$s_3$ (rad/s)"} <= set(texts)


def test_voltage_line_styles_keep_nu1_nu3_and_nu2_nu4_apart():
    data = table()
    ax = plots.draw({"a": data})["voltages"].axes[0]
    style = {}
    for line in ax.get_lines():
        for j in (1, 2, 3, 4):
            if np.array_equal(line.get_ydata(), data[f"controller.nu[{j}]"]):
                style[j] = (line.get_linestyle(), to_rgba(line.get_color()))
    assert len(style) == 4
    assert style[1][0] != style[3][0] and style[2][0] != style[4][0]
    assert len(set(style.values())) == 4


def test_the_window_restricts_the_plotted_data():
    data = table()
    figures = plots.draw({"a": data, "b": table(rate=0.5)}, window=(2.0, 4.0))
    t = data["time"]
    inside = t[(t >= 2.0) & (t <= 4.0)]
    for kind, figure in figures.items():
        for ax in figure.axes:
            for line in lines_of(ax):
                x = line.get_xdata()
                assert x.min() >= 2.0 and x.max() <= 4.0, kind
    sliding = figures["sliding"].axes[0]
    assert has_line(sliding, inside, data["controller.s[1]"][(t >= 2.0) & (t <= 4.0)])


def test_the_zoom_panel_starts_at_the_reaching_time():
    # ||s|| = e^-t falls below 1e-2 for good at the first grid time after ln(100)
    reaching = math.ceil(math.log(100) / H) * H
    data = table()
    zoom = plots.draw({"a": data})["voltages"].axes[1]
    assert zoom.get_xlim()[0] == pytest.approx(reaching, abs=1e-12)
    first = min(line.get_xdata()[0] for line in lines_of(zoom))
    assert reaching <= first < reaching + H
    assert f"{reaching:.3f}" in zoom.get_title(loc="left")
    # the zoom shows the steady state: within the chattering band around nu's sine
    t = data["time"]
    for line in lines_of(zoom):
        x, y = line.get_xdata(), line.get_ydata()
        assert np.all(x >= reaching)
        j = [k for k in (1, 2, 3, 4) for edge in (-0.02, 0.0, 0.02)
             if np.allclose(y, 0.1 * k * np.sin(x) + edge, atol=2.5e-3)]  # 2e-3 a step
        assert len(j) == 1, "a zoom line is not the two-step mean of one nu, nor a band's edge"
    # the zoom's y range is the steady state, not the ±12 V start
    low, high = zoom.get_ylim()
    assert high - low < 1.0 and t[-1] == 10.0


def test_the_zoom_of_several_runs_starts_at_the_earliest_reaching_time():
    fast, slow = table(rate=2.0), table(rate=0.5)
    zoom = plots.draw({"fast": fast, "slow": slow})["voltages"].axes[1]
    assert zoom.get_xlim()[0] == pytest.approx(math.ceil(math.log(100) / 2 / H) * H, abs=1e-12)
    starts = sorted({round(line.get_xdata()[0], 9) for line in lines_of(zoom)})
    for start, rate in zip(starts, (2.0, 0.5)):
        assert math.ceil(math.log(100) / rate / H) * H <= start < math.ceil(
            math.log(100) / rate / H) * H + H


def test_a_run_that_never_reaches_has_no_zoom_lines_and_says_so():
    diverged = table(rate=-1.0)  # ||s|| = e^t
    zoom = plots.draw({"a": diverged})["voltages"].axes[1]
    assert lines_of(zoom) == []
    assert any("no steady state" in text.get_text() for text in zoom.texts)


def test_the_tracking_error_panel_is_q_minus_qd_on_a_log_scale():
    data = table()
    error = plots.draw({"a": data})["configuration"].axes[3]
    assert error.get_yscale() == "log"
    assert "q_d" in error.get_ylabel()
    expected = np.abs(vector(data, "robot.q", 3) - vector(data, "reference.qd", 3))
    for i in range(3):
        assert has_line(error, data["time"], expected[:, i]), i
    np.testing.assert_allclose(expected, np.exp(-data["time"])[:, None] * [1e-3, 2e-3, 3e-3],
                               rtol=1e-6)


def test_sliding_variables_have_units_and_norm_below_not_over_the_data():
    figure = plots.draw({"a": table(rate=-1.0)})["sliding"]  # a diverged run
    sliding, norm = figure.axes
    assert "m/s" in sliding.get_ylabel() and "rad/s" in sliding.get_ylabel()
    assert norm.get_yscale() == "log" and "\\|s\\|" in norm.get_ylabel()
    assert sliding.child_axes == [] and norm.child_axes == []  # no inset


@pytest.mark.slow
def test_legends_and_panels_never_cover_the_data():
    runs = {"paper": table(), "diverged": table(rate=-1.0)}
    for several in (False, True):
        shown = runs if several else {"paper": runs["paper"]}
        for kind, figure in plots.draw(shown, title="scenario: paper").items():
            canvas = FigureCanvasAgg(figure)
            canvas.draw()
            renderer = canvas.get_renderer()
            boxes = [ax.get_window_extent(renderer) for ax in figure.axes]
            for ax in figure.axes:
                legend = ax.get_legend()
                if legend is None:
                    continue
                box = legend.get_window_extent(renderer)
                assert not any(box.overlaps(other) for other in boxes), (kind, several)
            for a, b in zip(boxes, boxes[1:]):
                assert not a.overlaps(b), kind


def test_titles_name_the_scenario_as_a_scenario():
    figures = plots.draw({"paper": table()}, title="scenario: paper")
    heads = {kind: figure.get_suptitle() for kind, figure in figures.items()}
    assert heads == {"sliding": "Sliding variables — scenario: paper",
                     "configuration": "Configuration variables — scenario: paper",
                     "voltages": "Armature voltages — scenario: paper"}
    assert "(paper)" not in " ".join(heads.values())


def test_missing_columns_are_named():
    data = table()
    names = [n for n in data.dtype.names if n not in ("controller.s[2]", "robot.q[3]")]
    partial = np.zeros(3, dtype=[(n, "f8") for n in names])
    assert plots.missing_columns(partial) == ["controller.s[2]", "robot.q[3]"]
    assert plots.missing_columns(data) == []
    with pytest.raises(ValueError, match=r"'x' lacks the columns controller.s\[2\], robot.q\[3\]"):
        plots.draw({"x": partial})


def test_in_window_keeps_the_rows_between_t0_and_t1():
    data = table()
    kept = plots.in_window(data, (1.005, 2.0))
    assert kept["time"][0] == pytest.approx(1.01) and kept["time"][-1] == pytest.approx(2.0)
    assert len(kept) == 100
    assert plots.in_window(data, None) is data


def test_the_steady_state_bands_of_nu_have_distinct_colours_and_edges():
    """Each nu_j's band: its edges are the min and max of each two steps (at
    their midpoints), drawn in nu_j's colour and line style, the mean between;
    the four colours differ and the zoom's legend names them."""
    data = table()
    zoom = plots.draw({"a": data})["voltages"].axes[1]
    t = data["time"]
    after = t >= math.ceil(math.log(100) / H) * H
    mid = (t[after][:-1] + t[after][1:]) / 2
    looks = {}
    for j in (1, 2, 3, 4):
        nu = data[f"controller.nu[{j}]"][after]
        wanted = [np.minimum(nu[:-1], nu[1:]), np.maximum(nu[:-1], nu[1:]), (nu[:-1] + nu[1:]) / 2]
        found = [line for line in lines_of(zoom) for y in wanted
                 if np.array_equal(line.get_xdata(), mid) and np.array_equal(line.get_ydata(), y)]
        assert len(found) == 3, j
        assert len({(to_rgba(line.get_color()), line.get_linestyle()) for line in found}) == 1
        looks[j] = (to_rgba(found[0].get_color()), found[0].get_linestyle())
    assert len({colour for colour, _ in looks.values()}) == 4
    legend = zoom.get_legend()
    names = [text.get_text() for text in legend.get_texts()]
    assert names == [f"$\\nu_{j}$" for j in (1, 2, 3, 4)]
    assert [to_rgba(h.get_color()) for h in legend.legend_handles] == [c for c, _ in looks.values()]


@pytest.mark.parametrize("reached, says", [
    ({"a": 2.5}, "no steady state within the window: $\\|s\\|$ stays below 0.01 from $t_r$ = "
                 "2.500 s on"),
    ({"a": float("nan")}, "no steady state: $\\|s\\|$ does not stay below 0.01 by the end of "
                          "the run"),
    ({"a": 2.5, "b": float("nan")}, "only from $t_r$ on (a 2.500 s; the others never)")])
def test_a_window_that_ends_before_the_reaching_time_says_so(reached, says):
    """The reaching time is the whole run's (metrics.reaching_time): after the
    window it is named, nan (never below at the end) is said as such."""
    runs = {label: table() for label in reached}
    zoom = plots.draw(runs, window=(0.0, 1.0), reached=reached)["voltages"].axes[1]
    assert lines_of(zoom) == []
    assert len(zoom.texts) == 1 and says in zoom.texts[0].get_text()

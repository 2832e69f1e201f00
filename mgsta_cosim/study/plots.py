"""The paper's three figures (sliding variables, configuration variables
against the reference, armature voltages) of one run or of several
overlaid, as matplotlib Figures (`draw`) or files (`figures`).

A run is a table: a NumPy structured array with the run CSV's columns
(`time`, `controller.s[1]`, ...), as `mgsta_cosim.cosim.read_csv` returns.
Runs are given as a mapping label -> table. With one run, colours and line
styles both tell the components apart; with several, colours tell the runs
apart and line styles the components, and two legends say which is which.
Legends sit outside the axes, so they never cover a curve. matplotlib is
imported when a figure is drawn, not with this module.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

from .closed_loop import vectors
from .metrics import REACHED, reaching_time, sliding_norm

__all__ = ["FIGURES", "FORMATS", "DPI", "COLUMNS", "PALETTE", "figure_names", "missing_columns",
           "in_window", "draw", "figures"]

FIGURES = ("sliding", "configuration", "voltages")
"""The figures, in the order `draw` and `figures` make them."""
FORMATS = ("png", "pdf", "svg")
"""The file formats `figures` writes."""
DPI = 200
"""Resolution of the PNG files (dots per inch): print quality."""


def _names(qualified: str, size: int) -> list[str]:
    """The columns `qualified`[1..size].

    Parameters
    ----------
    qualified : the vector's name
    size : its length
    """
    return [f"{qualified}[{i}]" for i in range(1, size + 1)]


COLUMNS = {
    "sliding": ["time", *_names("controller.s", 3)],
    "configuration": ["time", *_names("robot.q", 3), *_names("reference.qd", 3)],
    "voltages": ["time", *_names("controller.nu", 4), *_names("controller.s", 3)],
}
"""The columns each figure needs (the voltages' zoom starts at the reaching
time, which needs s)."""

_STYLES = ("-", "--", ":", "-.")
"""Line style of component 1, 2, ... of a quantity."""
_VOLTAGE_STYLES = ("-", "-.", "--", ":")
"""nu_1..nu_4: nu_1/nu_3 and nu_2/nu_4 run close, so each pair is solid
against dashed, dash-dot against dotted."""
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
           "#F0E442")
"""The colours of components (one run) or runs (several), in turn: Okabe and
Ito's colourblind-safe palette, the four first far apart."""
_PANEL = {"sliding": (8.0, 6.0), "configuration": (8.0, 9.0), "voltages": (8.0, 6.0)}
"""Figure sizes (inches) without the legend column."""
_HEADINGS = {"sliding": "Sliding variables", "configuration": "Configuration variables",
             "voltages": "Armature voltages"}
"""Each figure's own title, before the caller's."""
_LEGEND_WIDTH = 1.6
"""Extra width (inches) for the legends to the right of the axes, one run;
more runs add width for their labels."""


def figure_names(name: str, formats: Sequence[str] = ("png",)) -> list[str]:
    """The file names `figures` writes: `<name>_<kind>.<format>`, figure by figure.

    Parameters
    ----------
    name : the base name
    formats : a sequence of FORMATS, default ("png",)
    """
    return [_file_name(name, kind, fmt) for kind in FIGURES for fmt in formats]


def _file_name(name: str, kind: str, fmt: str) -> str:
    """The file of one figure.

    Parameters
    ----------
    name : the base name
    kind : the figure (FIGURES)
    fmt : the format
    """
    return f"{name}_{kind}.{fmt}"


def missing_columns(data: np.ndarray) -> list[str]:
    """The columns the figures need (COLUMNS) that run table `data` lacks,
    in COLUMNS's order; empty if it can be drawn."""
    have = set(data.dtype.names or ())
    needed = dict.fromkeys(c for columns in COLUMNS.values() for c in columns)
    return [c for c in needed if c not in have]


def in_window(data: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    """The rows of run table `data` with window[0] <= time <= window[1].

    Parameters
    ----------
    data : the run table
    window : (T0, T1), times in s; None: all rows
    """
    if window is None:
        return data
    t = data["time"]
    return data[(t >= window[0]) & (t <= window[1])]


def draw(runs: Mapping[str, np.ndarray], title: str = "",
         window: tuple[float, float] | None = None,
         reached: Mapping[str, float] | None = None) -> dict[str, Figure]:
    """The three figures of `runs`, each overlaying every run.

    Parameters
    ----------
    runs : label -> run table
    title : e.g. "scenario: paper", follows each figure's own title
    window : the time (T0, T1) in s the figures are restricted to, if given
    reached : label -> reaching time (s) where the tables are decimated
        (default: from the tables)

    Returns
    -------
    kind (FIGURES) -> matplotlib Figure

    Raises
    ------
    ValueError
        if a run lacks columns (see missing_columns) or there is no run
    """
    if not runs:
        raise ValueError("no run to draw")
    for label, data in runs.items():
        if missing_columns(data):
            raise ValueError(f"run '{label}' lacks the columns {', '.join(missing_columns(data))}")
    if reached is None:
        reached = {label: reaching_time(data["time"], sliding_norm(data))
                   for label, data in runs.items()}
    shown = {label: in_window(data, window) for label, data in runs.items()}
    looks = _Looks(list(runs))
    return {"sliding": _sliding(shown, looks, title),
            "configuration": _configuration(shown, looks, title),
            "voltages": _voltages(shown, reached, looks, title)}


def figures(runs: Mapping[str, np.ndarray], out: Path | str, name: str,
            formats: Sequence[str] = ("png",), window: tuple[float, float] | None = None,
            title: str = "", reached: Mapping[str, float] | None = None) -> list[Path]:
    """Draw `runs` and write each figure into folder `out`.

    Parameters
    ----------
    runs : label -> run table (see draw)
    out : the folder
    name : the base name: `<name>_<kind>.<format>`
    formats : every format written (FORMATS; PNG at DPI), default ("png",)
    window : see draw, s
    title : see draw
    reached : see draw

    Returns
    -------
    the paths written, in figure_names's order
    """
    unknown = [fmt for fmt in formats if fmt not in FORMATS]
    if unknown:
        raise ValueError(f"unknown figure format {unknown[0]!r} (one of {', '.join(FORMATS)})")
    drawn = draw(runs, title, window, reached)
    paths = []
    for kind in FIGURES:
        for fmt in formats:
            paths.append(Path(out) / _file_name(name, kind, fmt))
            drawn[kind].savefig(paths[-1], format=fmt, dpi=DPI)
    return paths


class _Looks:
    """Colour and line style of each (run, component), and the legends."""

    def __init__(self, labels: list[str]):
        self.labels = labels
        self.single = len(labels) == 1

    def colour(self, run: int, component: int) -> str:
        """Colour of one component of one run.

        Parameters
        ----------
        run : the run's index
        component : the component's index
        """
        return PALETTE[(component if self.single else run) % len(PALETTE)]

    def lw(self, run: int, base: float) -> float:
        """Line width of a run: with several runs the first is drawn widest, the last
        at `base`, so runs that coincide show as a thin line inside a wider one.

        Parameters
        ----------
        run : the run's index
        base : the base width, points
        """
        n = len(self.labels)
        return base if n == 1 else base * (1.0 + 1.2 * (n - 1 - run) / (n - 1))

    def width(self) -> float:
        """Figure width (inches) to add for the legends."""
        longest = max(map(len, self.labels))
        return _LEGEND_WIDTH + (0.0 if self.single else 0.07 * max(0, longest - 8))

    def legends(self, ax, components: list[str], styles: Sequence[str]) -> None:
        """Legends to the right of `ax`: the components, and with several runs the
        runs (their colours).

        Parameters
        ----------
        ax : the axes
        components : the components' labels
        styles : their line styles
        """
        from matplotlib.lines import Line2D
        if self.single:
            handles = [Line2D([], [], color=self.colour(0, i), ls=styles[i])
                       for i in range(len(components))]
            ax.legend(handles, components, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                      fontsize=8, title=self.labels[0], title_fontsize=8)
            return
        blank = Line2D([], [], color="none")
        handles = [blank, *(Line2D([], [], color="k", ls=styles[i]) for i in range(len(components))),
                   blank, *(Line2D([], [], color=self.colour(k, 0), lw=2)
                            for k in range(len(self.labels)))]
        names = ["line: component", *components, "colour: run", *self.labels]
        ax.legend(handles, names, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
                  handlelength=2.5)


def _figure(kind: str, looks: _Looks, ratios: list[float], title: str, shared: bool = True):
    """A figure of panels one above the other.

    Parameters
    ----------
    kind : the figure, in its title
    looks : the _Looks
    ratios : the panels' relative heights
    title : follows the figure's own title
    shared : share the time axis, default True

    Returns
    -------
    (figure, axes)
    """
    from matplotlib.figure import Figure
    width, height = _PANEL[kind]
    fig = Figure(figsize=(width + looks.width(), height), layout="constrained")
    axes = fig.subplots(len(ratios), 1, sharex=shared, height_ratios=ratios, squeeze=False)[:, 0]
    fig.suptitle(f"{_HEADINGS[kind]} — {title}" if title else _HEADINGS[kind])
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    return fig, axes


def _sliding(runs: dict, looks: _Looks, title: str) -> Figure:
    """s_1, s_2, s_3 of `runs`, and ||s|| on a log scale below.

    Parameters
    ----------
    runs : label -> run table
    looks : the _Looks
    title : see `draw`
    """
    fig, (ax, below) = _figure("sliding", looks, [2, 1], title)
    for k, data in enumerate(runs.values()):
        t, s = data["time"], vectors(data, "controller.s", 3)
        for i in range(3):
            ax.plot(t, s[:, i], ls=_STYLES[i], color=looks.colour(k, i), lw=looks.lw(k, 1.0))
        below.plot(t, sliding_norm(data), color="k" if looks.single else looks.colour(k, 0),
                   lw=looks.lw(k, 0.9))
    below.set_yscale("log", nonpositive="mask")
    threshold = below.axhline(REACHED, color="0.5", ls=":", lw=1.0)
    below.legend([threshold], [f"reaching\nthreshold {REACHED:g}"], loc="upper left",
                 bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_ylabel("$s_1$, $s_2$ (m/s); $s_3$ (rad/s)")
    below.set_ylabel("$\\|s\\|$ (m/s, rad/s)")
    looks.legends(ax, ["$s_1$ (m/s)", "$s_2$ (m/s)", "$s_3$ (rad/s)"], _STYLES)
    return fig


def _configuration(runs: dict, looks: _Looks, title: str) -> Figure:
    """x, y, theta against x_d, y_d, theta_d of `runs`, one panel each, and
    the tracking error |q - q_d| on a log scale below.

    Parameters
    ----------
    runs : label -> run table
    looks : the _Looks
    title : see `draw`
    """
    fig, axes = _figure("configuration", looks, [1, 1, 1, 1.3], title)
    names, units = ("x", "y", "\\theta"), ("m", "m", "rad")
    for k, data in enumerate(runs.values()):
        t = data["time"]
        q, qd = vectors(data, "robot.q", 3), vectors(data, "reference.qd", 3)
        for i, ax in enumerate(axes[:3]):
            ax.plot(t, q[:, i], ls=_STYLES[0], color=looks.colour(k, 0), lw=looks.lw(k, 1.2))
            ax.plot(t, qd[:, i], ls=_STYLES[1], color=looks.colour(k, 1), lw=looks.lw(k, 1.0))
            axes[3].plot(t, np.abs(q[:, i] - qd[:, i]), ls=_STYLES[i], color=looks.colour(k, i),
                         lw=looks.lw(k, 0.9))
    for i, ax in enumerate(axes[:3]):
        ax.set_ylabel(f"${names[i]}$ ({units[i]})")
    axes[3].set_yscale("log", nonpositive="mask")
    axes[3].set_ylabel("$|q - q_d|$ (m, rad)")
    axes[3].set_title("tracking error", fontsize=9, loc="left")
    looks.legends(axes[0], ["$q$ (robot)", "$q_d$ (reference)"], _STYLES)
    looks.legends(axes[3], [f"$|{n} - {n}_d|$ ({u})" for n, u in zip(names, units)], _STYLES)
    return fig


def _voltages(runs: dict, reached: dict, looks: _Looks, title: str) -> Figure:
    """nu_1..nu_4 of `runs` over the whole run, and below a zoom on the
    steady state: each run from its reaching time on, as the band the values
    span step by step and their mean over two steps (the explicit-Euler
    chattering has period 2).

    Parameters
    ----------
    runs : label -> run table
    reached : label -> reaching time, s, nan if never reached
    looks : the _Looks
    title : see `draw`
    """
    fig, (ax, zoom) = _figure("voltages", looks, [1, 1], title, shared=False)
    steady, starts, ends = [], [], []
    for k, (label, data) in enumerate(runs.items()):
        t, nu = data["time"], vectors(data, "controller.nu", 4)
        for j in range(4):
            ax.plot(t, nu[:, j], ls=_VOLTAGE_STYLES[j], color=looks.colour(k, j),
                    lw=looks.lw(k, 1.0))
        after = t >= reached[label]
        if after.sum() < 2:
            continue
        steady.append(label)
        starts.append(t[after][0])
        ends.append(t[after][-1])
        for j in range(4):
            _band(zoom, t[after], nu[after, j], ls=_VOLTAGE_STYLES[j], color=looks.colour(k, j),
                  lw=looks.lw(k, 1.0))
    ax.set_ylabel("$\\nu$ (V)")
    zoom.set_ylabel("$\\nu$ (V), steady state")
    zoom.set_title(_zoom_title(reached, steady, looks.single), fontsize=9, loc="left")
    components = [f"$\\nu_{j}$" for j in range(1, 5)]
    if starts:
        zoom.set_xlim(min(starts), max(ends))
        looks.legends(zoom, components, _VOLTAGE_STYLES)
    else:
        zoom.text(0.5, 0.5, _no_steady_state(reached, looks.single),
                  transform=zoom.transAxes, ha="center", va="center", color="0.4")
        zoom.set_yticks([])
        zoom.set_xlim(ax.get_xlim())
    looks.legends(ax, components, _VOLTAGE_STYLES)
    return fig


def _band(ax, t: np.ndarray, values: np.ndarray, ls: str, color: str, lw: float) -> None:
    """Onto `ax`: the band the values span over each two consecutive steps,
    lightly shaded between its edges drawn as thin lines in `ls` (bands that
    coincide stay told apart, as the lines are), and their two-step mean as a
    line, all at the steps' midpoints.

    Parameters
    ----------
    ax : the axes
    t : the times, s
    values : the values
    ls : line style
    color : colour
    lw : line width, points
    """
    mid = (t[:-1] + t[1:]) / 2
    low, high = np.minimum(values[:-1], values[1:]), np.maximum(values[:-1], values[1:])
    ax.fill_between(mid, low, high, color=color, alpha=0.06, lw=0)
    for edge in (low, high):
        ax.plot(mid, edge, ls=ls, color=color, lw=0.7 * lw)
    ax.plot(mid, (values[:-1] + values[1:]) / 2, ls=ls, color=color, lw=lw)


def _no_steady_state(reached: dict, single: bool) -> str:
    """What the zoom panel says when no run shown has a steady state: each
    reaching time (of the whole run, metrics.reaching_time) lies after the
    drawn time, or there is none (||s|| is not below REACHED at the run's end).

    Parameters
    ----------
    reached : label -> reaching time, s, nan if never reached
    single : one run only
    """
    never = f"no steady state: $\\|s\\|$ does not stay below {REACHED:g} by the end of the run"
    later = {label: t for label, t in reached.items() if np.isfinite(t)}
    if not later:
        return never + ("" if single else "s")
    if single:
        return (f"no steady state within the window: $\\|s\\|$ stays below {REACHED:g} "
                f"from $t_r$ = {next(iter(later.values())):.3f} s on")
    times = ", ".join(f"{label} {t:.3f} s" for label, t in later.items())
    others = "; the others never" if len(later) < len(reached) else ""
    return (f"no steady state within the window: $\\|s\\|$ stays below {REACHED:g} "
            f"only from $t_r$ on ({times}{others})")


def _zoom_title(reached: dict, steady: list[str], single: bool) -> str:
    """The zoom panel's title: from which reaching time it starts, naming the
    runs without a steady state in the drawn time.

    Parameters
    ----------
    reached : label -> reaching time, s
    steady : the runs with a steady state in the drawn time
    single : one run only
    """
    how = "; band: the values step by step, middle line: their mean over 2 steps"
    if single:
        t_r = next(iter(reached.values()))
        return (f"from the reaching time $t_r$ = {t_r:.3f} s on{how}" if steady
                else "no steady state in the time shown")
    text = "each run from its reaching time on" + how
    absent = [label for label in reached if label not in steady]
    return text + (f" (not reached: {', '.join(absent)})" if absent else "")

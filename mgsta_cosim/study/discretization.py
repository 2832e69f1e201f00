"""Explicit against implicit discretizations of the MGSTA on the robot:
runs, the comparison table and figure of docs/discretization.md (the
command that writes them: `python -m mgsta_cosim.cli.discretization`).

For the paper's nominal (`paper`, `disturbed`: kappa = 0.84, 0.84, 40.6)
and the matched one (`matched`, `matched-disturbed`: kappa = 1), each
discretization of the controller (1 explicit Euler, 2 implicit, 3
implicit-d) at h = 1 ms, the floor's scaling over h = 0.5, 1, 2 ms, and
each under the plant's sensor noise, a measurement delay and a voltage
limit (CONDITIONS).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..equations import implicit
from . import metrics
from .plots import PALETTE
from .runner import StudyRun, run

__all__ = ["DISCRETIZATIONS", "LOOKS", "MARKERS", "CONDITIONS", "run_discretized", "comparison",
           "scaling", "conditions", "figure", "draw", "markdown"]

DISCRETIZATIONS = {implicit.EXPLICIT: "explicit", implicit.IMPLICIT: "implicit",
                   implicit.IMPLICIT_D: "implicit-d"}
"""Codes of the controller's `discretization` parameter."""
LOOKS = {implicit.EXPLICIT: {"color": PALETTE[0], "ls": "-", "lw": 0.8, "zorder": 2},
         implicit.IMPLICIT: {"color": PALETTE[1], "ls": "-", "lw": 2.4, "zorder": 1},
         implicit.IMPLICIT_D: {"color": PALETTE[2], "ls": "--", "lw": 1.0, "zorder": 3}}
"""The figure's line of each discretization: implicit wide and below, so
where implicit-d (dashed, on top) coincides with it both show."""
MARKERS = {implicit.EXPLICIT: ".", implicit.IMPLICIT: "o", implicit.IMPLICIT_D: "x"}
"""The zoom's marker of each discretization (implicit's hollow and larger)."""
SCENARIOS = ("paper", "disturbed", "matched", "matched-disturbed")
STEPS = (5e-4, 1e-3, 2e-3)
NOISE = 1e-4
"""The noise's standard deviation of CONDITIONS, on every q (m, m, rad) and dq (m/s, m/s, rad/s)."""
CONDITIONS = {
    "ideal": {},
    f"noise sigma {NOISE:g}": {f"robot.{v}[{i}]": NOISE for v in ("noise_q", "noise_dq")
                               for i in (1, 2, 3)},
    "delay 1 step": {"robot.delay_steps": 1},
    "nu_max 12 V": {"robot.nu_max": 12.0},
}
"""The plant's actuators and sensors of the `conditions` table: name -> start values."""


def run_discretized(models: Path, scenario: str, code: int, step: float = 1e-3,
                    stop_time: float = 10.0, plant: dict | None = None) -> StudyRun:
    """The all-native closed loop of the FMUs in folder `models` for one scenario
    and discretization.

    Parameters
    ----------
    models : the folder of the FMUs
    scenario : the scenario
    code : the controller's `discretization`
    step : communication step, s, also the controller's h; default 1e-3
    stop_time : s, default 10
    plant : more start values (the plant's sensors and actuators), default none

    Returns
    -------
    the StudyRun
    """
    return run(models, scenario, stop_time, step, fmus="native",
               start_values={"controller.discretization": code, "controller.h": step,
                             **(plant or {})})


def _row(result: StudyRun, scenario: str, code: int, step: float) -> dict:
    """The table row of one run (reaching, steady sup||s||, chattering, error).

    Parameters
    ----------
    result : the StudyRun
    scenario : its scenario
    code : its discretization code
    step : its step h, s
    """
    values = metrics.summary(result.data, result.wall_time)
    return {"scenario": scenario, "discretization": DISCRETIZATIONS[code], "h": step,
            "reaching": values["reaching time (s)"], "steady": values["steady sup ||s||"],
            "chattering": values["chattering index (V/s)"], "error": result.error}


def comparison(models: Path, stop_time: float = 10.0) -> tuple[list[dict], dict]:
    """Every scenario of SCENARIOS with every discretization at h = 1 ms.

    Parameters
    ----------
    models : the folder of the FMUs
    stop_time : s, default 10

    Returns
    -------
    (table rows, {(scenario, code): StudyRun})
    """
    rows, runs = [], {}
    for scenario in SCENARIOS:
        for code in DISCRETIZATIONS:
            result = run_discretized(models, scenario, code, 1e-3, stop_time)
            runs[scenario, code] = result
            rows.append(_row(result, scenario, code, 1e-3))
    return rows, runs


def scaling(models: Path, scenarios=("matched", "matched-disturbed", "paper"),
            stop_time: float = 10.0) -> list[dict]:
    """Steady sup||s|| of each discretization over the steps STEPS (s).

    Parameters
    ----------
    models : the folder of the FMUs
    scenarios : the scenarios, default matched, matched-disturbed and paper
    stop_time : of each run, s, default 10

    Returns
    -------
    table rows
    """
    return [_row(run_discretized(models, scenario, code, step, stop_time), scenario, code, step)
            for scenario in scenarios for code in DISCRETIZATIONS for step in STEPS]


def conditions(models: Path, scenarios=("matched-disturbed", "disturbed"),
               stop_time: float = 10.0) -> list[dict]:
    """Each discretization at h = 1 ms under each of CONDITIONS.

    Parameters
    ----------
    models : the folder of the FMUs
    scenarios : the scenarios, default matched-disturbed and disturbed
    stop_time : of each run, s, default 10

    Returns
    -------
    table rows, each with its "condition"
    """
    return [{**_row(run_discretized(models, scenario, code, 1e-3, stop_time, plant), scenario,
                    code, 1e-3), "condition": name}
            for scenario in scenarios for name, plant in CONDITIONS.items()
            for code in DISCRETIZATIONS]


def figure(runs: dict, path: Path) -> Path:
    """Write `draw`'s figure of `runs` (from `comparison`) into `path` (PNG, 130 dpi).

    Parameters
    ----------
    runs : the runs from `comparison`
    path : the figure file written

    Returns
    -------
    path
    """
    draw(runs).savefig(path, dpi=130)
    return path


def draw(runs: dict):
    """||s|| (log scale) and a steady-state zoom of nu_1 (t in [8, 8.03] s),
    explicit vs implicit vs implicit-d (LOOKS, MARKERS), for the disturbed
    scenario with the paper's and with the matched nominal.

    Parameters
    ----------
    runs : {(scenario, code): StudyRun}, as `comparison` gives them

    Returns
    -------
    the matplotlib Figure (no pyplot)
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7), layout="tight")
    axes = fig.subplots(2, 2)
    for row, (scenario, title) in enumerate((("matched-disturbed", "matched nominal (kappa = 1)"),
                                             ("disturbed", "paper's nominal (kappa_3 = 40.6)"))):
        left, right = axes[row]
        for code, name in DISCRETIZATIONS.items():
            data = runs[scenario, code].data
            t = data["time"]
            s = metrics.sliding_norm(data)
            look = dict(LOOKS[code], label=name)
            left.semilogy(t, np.maximum(s, 1e-16), **look)
            zoom = (t >= 8.0) & (t <= 8.03)
            right.plot(t[zoom], data["controller.nu[1]"][zoom], marker=MARKERS[code], ms=3.5,
                       mfc="none" if code == implicit.IMPLICIT else None, **look)
        left.set(xlabel="time (s)", ylabel="$\\|s\\|$ (m/s, rad/s)", title=f"{scenario}: {title}")
        right.set(xlabel="time (s)", ylabel="$\\nu_1$ (V)", title="steady state, 30 ms")
        for ax in (left, right):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    return fig


def markdown(rows: list[dict], with_step: bool = False) -> str:
    """`rows` as a Markdown table (steady sup||s||, chattering, reaching).

    Parameters
    ----------
    rows : the table rows
    with_step : add a column of the step h, default False

    Rows with a "condition" (`conditions`') have a column of it.
    """
    condition = bool(rows) and "condition" in rows[0]
    head = "| scenario |" + (" plant |" if condition else "") + " discretization |" + \
        (" h (ms) |" if with_step else "") + " steady sup‖s‖ | chattering (V/s) | reaching (s) |"
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for r in rows:
        reach = "not reached" if not np.isfinite(r["reaching"]) else f"{r['reaching']:.3f}"
        step = f" {r['h'] * 1e3:g} |" if with_step else ""
        plant = f" {r['condition']} |" if condition else ""
        lines.append(f"| {r['scenario']} |{plant} {r['discretization']} |{step} {r['steady']:.3g} | "
                     f"{r['chattering']:.3g} | {reach} |")
    return "\n".join(lines)


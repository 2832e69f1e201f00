"""Running the paper's scenarios: one call from models folder to table."""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..cosim import CoSimulationError, System, read_events, simulate_system
from ..cosim.instance import flat_variables, read_description
from ..cosim.names import NameProblem, split_name
from ..cosim.options import RunOptions, run_options
from ..equations import implicit, mgsta
from .closed_loop import SCENARIOS, system
from .options import PAPER_STEP
from .plots import COLUMNS
from .verdict import event_ends, plant_events

__all__ = ["PAPER_STEP", "STUDY_OPTIONS", "STUDY_COLUMNS", "StudyRun", "run", "recorded",
           "sampling_problem",
           "record_problems"]

STUDY_OPTIONS = RunOptions(stop_time=10.0, step=PAPER_STEP)
"""The study's run settings where none are given: 10 s at PAPER_STEP."""
STUDY_COLUMNS = list(dict.fromkeys(c for names in COLUMNS.values() for c in names if c != "time"))
"""The columns the study's figures, summary and verdict read: controller.s[1..3],
robot.q[1..3], reference.qd[1..3], controller.nu[1..4]."""


def recorded(names) -> list[str]:
    """What a run records for `names`: each of them once, in order, then
    the STUDY_COLUMNS not among them.

    Parameters
    ----------
    names : "instance.variable" names to record

    Returns
    -------
    the recorded names
    """
    chosen = list(dict.fromkeys(names))
    return [*chosen, *(c for c in STUDY_COLUMNS if c not in chosen)]


def sampling_problem(scenario: str, start_values: dict, step: float) -> str | None:
    """Why a run's controller would refuse its first step, known before
    anything is built: in the implicit modes (discretization 2, 3) the
    communication step times sample_steps must be h (mgsta.off_period; the
    FMUs' defaults: explicit, h = mgsta.H_DEFAULT, sample_steps = 1).

    Parameters
    ----------
    scenario : the scenario (its values under `start_values`)
    start_values : "instance.variable" -> value of the run
    step : the communication step, s

    Returns
    -------
    the line, or None (values of a wrong type are left to the FMU's checks)
    """
    values = {**SCENARIOS.get(scenario, {}), **start_values}
    mode = values.get("controller.discretization", implicit.EXPLICIT)
    n = values.get("controller.sample_steps", 1)
    h = values.get("controller.h", mgsta.H_DEFAULT)
    if mode not in (implicit.IMPLICIT, implicit.IMPLICIT_D) or not isinstance(n, int) \
            or isinstance(h, bool) or not isinstance(h, (int, float)) or not (n >= 1 and h > 0):
        return None
    if not mgsta.off_period(n, step, h):
        return None
    return (f"--step {step:g} s with controller.discretization = {mode} (implicit): the "
            f"implicit modes need the step times controller.sample_steps ({n}) to be "
            f"controller.h ({h:g} s); use --step {h / n:g} or --set controller.h={n * step:g}")


def record_problems(closed_loop: System, names) -> list[str]:
    """The names of `names` that the closed loop has no variable for (read from
    its FMUs' modelDescription, nothing loaded), one line each.

    Parameters
    ----------
    closed_loop : the System (closed_loop.system's)
    names : "instance.variable" names

    Returns
    -------
    one "record: ..." line per problem, empty if every name is known
    """
    fmus = {c.name: c.fmu for c in closed_loop.components}
    variables = {}
    problems = []
    for name in names:
        try:
            instance, variable = split_name(name)
        except NameProblem as exc:
            problems.append(f"record: {exc}")
            continue
        if instance not in fmus:
            problems.append(f"record: unknown instance '{instance}' (one of {', '.join(fmus)})")
            continue
        if instance not in variables:
            md = read_description(fmus[instance])
            variables[instance] = ({v.name for v in flat_variables(md)}, md.modelName)
        known, model = variables[instance]
        if variable not in known:
            problems.append(f"record: no variable '{variable}' in {instance} ({model})")
    return problems


@dataclass
class StudyRun:
    """A finished (or partial) run.

    Parameters
    ----------
    scenario : its scenario
    data : the recorded table
    wall_time : s
    events : the plant's event times, s (verdict.plant_events of its start
        values, and verdict.event_ends of its timed events)
    error : why it stopped early (None if it did not)
    failure : the exception that stopped it (None if none did)
    """

    scenario: str
    data: np.ndarray
    wall_time: float
    events: list
    error: str | None = None
    failure: CoSimulationError | None = None


def run(models: Path, scenario: str = "paper", stop_time: float | None = None,
        step: float | None = None, start_values: dict | None = None, *,
        controller: str | None = None, plant: str | None = None, fmus: str = "python",
        options: RunOptions | None = None, **settings) -> StudyRun:
    """Co-simulate a scenario of the closed loop.

    Parameters
    ----------
    models : the folder of the built FMUs
    scenario : a key of SCENARIOS (the run's parameter_set)
    stop_time, step : in s (None: those of `options`, default 10 s and PAPER_STEP)
    start_values : "instance.variable" -> value on top of the scenario's
    controller, plant : the implementation of the controller, of the robot,
        "python" or "native", overriding fmus when given (see closed_loop.system)
    fmus : the implementation of all three FMUs, "python" or "native"
    options : a RunOptions, the run's settings (None: STUDY_OPTIONS)
    settings : RunOptions fields by keyword, over `options`: e.g.
        progress(k, n), output_file (a CSV the rows stream to),
        on_complete(rows) (called once that file holds every row and is
        closed, before it is read back; it returns the file's new path if
        it moved it)

    Returns a StudyRun; on an FMU failure the partial table is kept and the
    reason is in `error`.
    """
    if scenario not in SCENARIOS:
        raise CoSimulationError(f"unknown scenario '{scenario}' (choose from {', '.join(SCENARIOS)})")
    chosen = run_options(options or STUDY_OPTIONS,
                         {"stop_time": stop_time, "step": step, "start_values": start_values},
                         {**settings, "parameter_set": scenario})
    closed_loop = system(models, controller, plant, fmus)
    events = plant_events({**closed_loop.parameter_sets[scenario], **(start_values or {})})
    timed = chosen.events
    events += event_ends(read_events(timed) if isinstance(timed, (str, Path)) else timed)
    start = time.perf_counter()
    try:
        data = simulate_system(closed_loop, options=chosen)
    except CoSimulationError as exc:
        if exc.result is None:
            raise
        return StudyRun(scenario, exc.result, time.perf_counter() - start, events, str(exc), exc)
    return StudyRun(scenario, data, time.perf_counter() - start, events)

"""The paper's robot tracking study as a three-FMU system.

Instances `robot` (OmniRobot.fmu), `controller` (MGSTAController.fmu) and
`reference` (Reference.fmu), coupled as in the paper's closed loop:
robot q, dq and reference qd, dqd feed the controller, whose armature
voltages nu drive the robot. Scenarios (paper section "Examples"):

- `paper`: Table I plant, the paper's gains, q_d(t) = [0.5t, 0.5t, pi/4],
  explicit Euler with one substep at h = 1 ms, q(0) = dq(0) = 0, w = 0;
- `disturbed`: the same plus w(t) = [0.5 sin t, 0.5 cos t, 0.05 sin 2t]
  (N, N, N m) through the robot's built-in disturbance profile.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .master import Component, Connection, CoSimulationError
from .system import System, simulate_system

CONTROLLER_FMUS = {"python": "MGSTAController.fmu", "native": "MGSTAControllerNative.fmu"}
"""FMU file of each controller implementation, in the models folder."""

SCENARIOS: dict[str, dict] = {
    "paper": {},
    "disturbed": {
        "robot.w_amp[1]": 0.5, "robot.w_freq[1]": 1.0,
        "robot.w_amp[2]": 0.5, "robot.w_freq[2]": 1.0, "robot.w_phase[2]": math.pi / 2,
        "robot.w_amp[3]": 0.05, "robot.w_freq[3]": 2.0,
    },
}
"""Parameter values (instance.variable -> value) on top of the FMU defaults (the paper's)."""

INSTANCES = ("robot", "controller", "reference")


def connections() -> list[Connection]:
    """The closed loop of the paper's study."""
    links = []
    for i in range(1, 4):
        links += [Connection(f"robot.q[{i}]", f"controller.q[{i}]"),
                  Connection(f"robot.dq[{i}]", f"controller.dq[{i}]"),
                  Connection(f"reference.qd[{i}]", f"controller.qd[{i}]"),
                  Connection(f"reference.dqd[{i}]", f"controller.dqd[{i}]")]
    links += [Connection(f"controller.nu[{j}]", f"robot.nu[{j}]") for j in range(1, 5)]
    return links


def system(models: Path, controller: str = "python") -> System:
    """The closed loop as a System (the content of ClosedLoop.ssp): parameter
    set `paper` holds every parameter's start value in the FMUs (the paper's
    values), each other scenario's set those plus the scenario's values."""
    from fmpy import read_model_description

    if controller not in CONTROLLER_FMUS:
        raise CoSimulationError(f"unknown controller '{controller}' "
                                f"(choose from {', '.join(CONTROLLER_FMUS)})")
    files = {"robot": "OmniRobot.fmu", "controller": CONTROLLER_FMUS[controller],
             "reference": "Reference.fmu"}
    comps = [Component(name, Path(models) / files[name]) for name in INSTANCES]
    paper = {}
    for comp in comps:
        if Path(comp.fmu).is_file():  # a missing FMU is reported by the run
            paper.update({f"{comp.name}.{v.name}": _start_value(v)
                          for v in read_model_description(str(comp.fmu)).modelVariables
                          if v.causality == "parameter" and v.start is not None})
    sets = {name: {**paper, **values} for name, values in SCENARIOS.items()}
    return System("ClosedLoop", comps, connections(), sets, 0.0, 10.0)


def write_closed_loop(models: Path, force: bool = True, log=print) -> Path:
    """Write models/ClosedLoop.ssp (Python controller; parameter sets `paper`
    and `disturbed`) if `force`, missing, or older than one of its FMUs."""
    from .ssp import write_ssp

    closed_loop = system(models)
    target = Path(models) / "ClosedLoop.ssp"
    if force or not target.is_file() or any(
            target.stat().st_mtime < Path(c.fmu).stat().st_mtime for c in closed_loop.components):
        log(f"writing {target}")
        write_ssp(closed_loop, target)
    return target


def _start_value(var):
    if var.type == "Real":
        return float(var.start)
    if var.type in ("Integer", "Enumeration"):
        return int(var.start)
    if var.type == "Boolean":
        return var.start in ("true", "1", True)
    return var.start


@dataclass
class StudyRun:
    """A finished (or partial) run: the recorded table and its wall time (s)."""

    scenario: str
    data: np.ndarray
    wall_time: float
    error: str | None = None


def run(models: Path, scenario: str = "paper", stop_time: float = 10.0, step: float = 1e-3,
        overrides: dict | None = None, controller: str = "python", progress=None,
        output_file: Path | None = None) -> StudyRun:
    """Co-simulate a scenario (rows streamed to `output_file` if given). On
    an FMU failure the partial table is kept and the reason is in `error`."""
    import time

    if scenario not in SCENARIOS:
        raise CoSimulationError(f"unknown scenario '{scenario}' (choose from {', '.join(SCENARIOS)})")
    closed_loop = system(models, controller)
    start = time.perf_counter()
    try:
        data = simulate_system(closed_loop, stop_time, step, parameter_set=scenario,
                               parameters=overrides, output_file=output_file, progress=progress)
        error = None
    except CoSimulationError as exc:
        if exc.result is None:
            raise
        data, error = exc.result, str(exc)
    return StudyRun(scenario, data, time.perf_counter() - start, error)


def vectors(data: np.ndarray, qualified: str, size: int) -> np.ndarray:
    """Columns `qualified[1..size]` as an (N, size) array."""
    return np.stack([data[f"{qualified}[{i}]"] for i in range(1, size + 1)], axis=1)

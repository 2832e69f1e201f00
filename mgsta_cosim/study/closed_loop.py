"""The paper's robot tracking study as a three-FMU system.

Instances `robot` (OmniRobot.fmu), `controller` (MGSTAController.fmu) and
`reference` (Reference.fmu), or their native C twins (OmniRobotNative.fmu,
MGSTAControllerNative.fmu, ReferenceNative.fmu; chosen per instance, see
`implementations`), coupled as in the paper's closed loop:
the robot's measured qm, dqm (its sensors' report; the true q, dq at the
robot's defaults, bit for bit) and reference qd, dqd feed the controller,
whose armature voltages nu drive the robot. Scenarios (paper section "Examples"):

- `paper`: Table I plant, the paper's gains, q_d(t) = [0.5t, 0.5t, pi/4],
  explicit Euler with one substep at h = 1 ms, q(0) = dq(0) = 0, w = 0;
- `disturbed`: the same plus w(t) = [0.5 sin t, 0.5 cos t, 0.05 sin 2t]
  (N, N, N m) through the robot's built-in disturbance profile;
- `matched`, `matched-disturbed`: `paper` and `disturbed` with the true
  plant as the controller's nominal model (kappa = 1 in every channel).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..cosim import Component, Connection, CoSimulationError, System, write_ssp
from ..cosim.instance import flat_variables, read_description
from ..equations import mgsta
from ..equations.robot import RobotParameters
from ..fmus import (CONTROLLER, CONTROLLER_FMI3, CONTROLLER_NATIVE, REFERENCE, REFERENCE_FMI3,
                    REFERENCE_NATIVE, ROBOT, ROBOT_FMI3, ROBOT_NATIVE, build_all)
from .options import FMI3, FMI_VERSIONS, IMPLEMENTATIONS, INSTANCES, PAPER_STEP

__all__ = ["SCENARIOS", "DISTURBANCE", "matched_nominal", "INSTANCES", "IMPLEMENTATIONS", "FMU_FILES", "CONTROLLER_FMUS",
           "SSP_FILES", "connections", "default_fmus", "implementations", "system", "write_closed_loop",
           "build_models", "vectors"]

FMU_FILES = {
    "robot": {"python": f"{ROBOT}.fmu", "native": f"{ROBOT_NATIVE}.fmu",
              FMI3: f"{ROBOT_FMI3}.fmu"},
    "controller": {"python": f"{CONTROLLER}.fmu", "native": f"{CONTROLLER_NATIVE}.fmu",
                   FMI3: f"{CONTROLLER_FMI3}.fmu"},
    "reference": {"python": f"{REFERENCE}.fmu", "native": f"{REFERENCE_NATIVE}.fmu",
                  FMI3: f"{REFERENCE_FMI3}.fmu"},
}
"""instance -> implementation -> FMU file, in the models folder (FMI3: the
native twin's FMI 3.0 build)."""
CONTROLLER_FMUS = FMU_FILES["controller"]
"""FMU file of each controller implementation, in the models folder."""
SSP_FILES = {"python": "ClosedLoop.ssp", "native": "ClosedLoopNative.ssp",
             FMI3: "ClosedLoopFMI3.ssp"}
"""The closed loop of all-pythonfmu, all-native and all-native FMI 3.0
FMUs, in the models folder."""

DISTURBANCE = {
    "robot.w_amp[1]": 0.5, "robot.w_freq[1]": 1.0,
    "robot.w_amp[2]": 0.5, "robot.w_freq[2]": 1.0, "robot.w_phase[2]": math.pi / 2,
    "robot.w_amp[3]": 0.05, "robot.w_freq[3]": 2.0,
}
"""w(t) = [0.5 sin t, 0.5 cos t, 0.05 sin 2t] (N, N, N m) of `disturbed`."""


def matched_nominal(plant: RobotParameters = RobotParameters()) -> dict:
    """The controller's nominal model set to the true `plant`: M_n = the
    diagonal of its inertia matrix M (Table I: diag(9.4027, 9.4027,
    0.19391), kg, kg, kg m^2) and the true motor constants k_an = k_a,
    r_an = r_a, r_en = r_e, so that kappa = 1 in every channel."""
    matched = mgsta.matched_parameters(plant)
    values = {f"controller.Mn[{i + 1}]": m for i, m in enumerate(matched.Mn)}
    values.update({"controller.kan": matched.kan, "controller.ran": matched.ran,
                   "controller.ren": matched.ren})
    return values


SCENARIOS: dict[str, dict] = {
    "paper": {},
    "disturbed": DISTURBANCE,
    "matched": matched_nominal(),
    "matched-disturbed": {**matched_nominal(), **DISTURBANCE},
}
"""Parameter values (instance.variable -> value) on top of the FMU defaults
(the paper's). `matched` and `matched-disturbed` put the true plant into
the controller's nominal model (`matched_nominal`), to compare the
discretizations like with like (docs/discretization.md)."""


def connections() -> list[Connection]:
    """The closed loop of the paper's study, as a Connection list.

    The controller sees what the robot's sensors report (robot.qm, robot.dqm,
    equal to robot.q, robot.dq at the sensors' defaults); robot.q and
    robot.dq stay the true state for the metrics and plots."""
    links = []
    for i in range(1, 4):
        links += [Connection(f"robot.qm[{i}]", f"controller.q[{i}]"),
                  Connection(f"robot.dqm[{i}]", f"controller.dq[{i}]"),
                  Connection(f"reference.qd[{i}]", f"controller.qd[{i}]"),
                  Connection(f"reference.dqd[{i}]", f"controller.dqd[{i}]")]
    links += [Connection(f"controller.nu[{j}]", f"robot.nu[{j}]") for j in range(1, 5)]
    return links


def default_fmus(models: Path) -> str:
    """The implementation of a run that chooses none: "native" when the
    native twins of all three FMUs are in the folder `models`, else "python"."""
    native = [Path(models) / files["native"] for files in FMU_FILES.values()]
    return "native" if all(path.is_file() for path in native) else "python"


def implementations(fmus: str = "python", controller: str | None = None,
                    plant: str | None = None, fmi: int = 2) -> dict[str, str]:
    """The implementation ("native", "python" or FMI3) of each instance; the
    reference follows `fmus`.

    Parameters
    ----------
    fmus : the implementation of all three, default "python"
    controller : overrides `fmus` for the controller when given
    plant : overrides `fmus` for the plant (the robot) when given
    fmi : the FMI version, 2 (default) or 3: every instance's native twin
        built for FMI 3.0 (FMI3; only the native twins have one)

    Raises
    ------
    CoSimulationError
        (one line) for an unknown implementation or FMI version, or a
        pythonfmu FMU chosen with fmi 3
    """
    chosen = {"robot": plant or fmus, "controller": controller or fmus, "reference": fmus}
    for what, choice in (("fmus", fmus), ("controller", controller or fmus),
                         ("plant", plant or fmus)):
        if choice not in (*IMPLEMENTATIONS, FMI3):
            raise CoSimulationError(f"unknown {what} implementation '{choice}' "
                                    f"(choose from {', '.join(IMPLEMENTATIONS)})")
    if fmi not in FMI_VERSIONS:
        raise CoSimulationError(f"unknown FMI version {fmi!r} "
                                f"(choose from {', '.join(map(str, FMI_VERSIONS))})")
    if fmi == 3:
        python = [name for name, choice in chosen.items() if choice == "python"]
        if python:
            raise CoSimulationError(f"--fmi 3 runs the native FMUs' FMI 3.0 builds; the "
                                    f"{' and '.join(python)} would be a pythonfmu FMU, which "
                                    f"is FMI 2.0 only (choose native for it, or --fmi 2)")
        chosen = dict.fromkeys(chosen, FMI3)
    return chosen


def system(models: Path, controller: str | None = None, plant: str | None = None,
           fmus: str = "python") -> System:
    """The closed loop of the FMUs in folder `models` as a System (the
    content of ClosedLoop.ssp, or of ClosedLoopNative.ssp when all three
    are native, ClosedLoopFMI3.ssp when all three are FMI3).

    Parameter set `paper` holds every parameter's start value in the FMUs (the
    paper's values, the same in both implementations), each other scenario's
    set those plus the scenario's values.

    Parameters
    ----------
    models : the folder of the FMUs
    controller, plant : "python", "native" or FMI3, overriding `fmus` for
        one (see `implementations`)
    fmus : the implementation of all three, default "python"

    Raises
    ------
    CoSimulationError
        (one line) for an unknown implementation or an FMU that is there but
        cannot be loaded
    """
    chosen = implementations(fmus, controller, plant)
    comps = [Component(name, Path(models) / FMU_FILES[name][chosen[name]]) for name in INSTANCES]
    paper = {}
    for comp in comps:
        if Path(comp.fmu).is_file():  # a missing FMU is reported by the run
            paper.update({f"{comp.name}.{v.name}": _start_value(v)
                          for v in flat_variables(_description(comp))
                          if v.causality == "parameter" and v.start is not None})
    sets = {name: {**paper, **values} for name, values in SCENARIOS.items()}
    kinds = set(chosen.values())
    name = Path(SSP_FILES[kinds.pop() if len(kinds) == 1 else "python"]).stem
    return System(name, comps, connections(), sets, 0.0, 10.0)


def _description(comp: Component):
    """The checked model description of `comp`'s FMU (read_description);
    CoSimulationError naming the instance and the file if it cannot be loaded."""
    try:
        return read_description(comp.fmu)
    except CoSimulationError as exc:
        raise CoSimulationError(f"{comp.name}: cannot load {Path(comp.fmu).name}: {exc}") from None


def write_closed_loop(models: Path, force: bool = True, log=print, fmus: str = "python") -> Path:
    """Write `models`/ClosedLoop.ssp if `force`, missing, or older than one of its FMUs.

    SystemStructure.ssd is scenario `paper`; each other scenario is the
    variant `<scenario>.ssd` (write_ssp), each .ssd with the OSP step
    annotation of PAPER_STEP.

    Parameters
    ----------
    models : the folder of the FMUs
    force : write it even if up to date, default True
    log : `log(text)` says so, default print
    fmus : "python": ClosedLoop.ssp, the pythonfmu FMUs; "native":
        ClosedLoopNative.ssp, the native ones; FMI3: ClosedLoopFMI3.ssp,
        their FMI 3.0 builds

    Returns
    -------
    the SSP's path
    """
    target = Path(models) / SSP_FILES[fmus]
    fmu_files = [Path(models) / FMU_FILES[name][fmus] for name in INSTANCES]
    if force or not target.is_file() or any(
            target.stat().st_mtime < path.stat().st_mtime for path in fmu_files):
        log(f"writing {target}")
        write_ssp(system(models, fmus=fmus), target, step=PAPER_STEP)
    return target


def build_models(models: Path | str | None = None, force: bool = True, log=print,
                 platforms=None) -> dict:
    """Build every FMU (fmus.build_all), ClosedLoop.ssp, ClosedLoopNative.ssp
    and ClosedLoopFMI3.ssp.

    Parameters
    ----------
    models : the folder, default: ./models at call time
    force : rebuild existing ones too; without it they are skipped unless built
        from other sources (fmus.stamp); default True
    log : `log(text)` reports each file, default print
    platforms : the native FMUs' binaries/ folders, default None: this
        machine's (fmus.build_all)

    Returns
    -------
    name -> path
    """
    models = Path("models") if models is None else Path(models)
    built = build_all(models, force, log, platforms)
    for fmus, ssp in SSP_FILES.items():
        built[Path(ssp).stem] = write_closed_loop(models, force, log, fmus)
    return built


def _start_value(var):
    if var.type == "Real":
        return float(var.start)
    if var.type in ("Integer", "Enumeration"):
        return int(var.start)
    if var.type == "Boolean":
        return var.start in ("true", "1", True)
    return var.start


def vectors(data: np.ndarray, qualified: str, size: int) -> np.ndarray:
    """Columns `qualified`[1..size] of a structured array as an (N, size) array.

    Parameters
    ----------
    data : the structured array
    qualified : the vector's name, e.g. "robot.q"
    size : its length, e.g. 3
    """
    return np.stack([data[f"{qualified}[{i}]"] for i in range(1, size + 1)], axis=1)

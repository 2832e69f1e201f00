"""The campaign spec (TOML) and its checks.

    scenario = "disturbed"        # a key of study.SCENARIOS (default "paper")
    stop_time = 10.0              # s
    step = 1e-3                   # communication step, s
    fmus = "native"               # all three FMUs: "native" or "python"
    # controller = "python"       # optional, overrides fmus for one instance
    # plant = "python"            #   (the robot)
    runs = 1000
    method = "lhs"                # "lhs", "random" or "grid"
    seed = 11

    [parameters]                  # "instance.variable" or "instance.variable[i]"
    "robot.m1" = {percent = 20}                  # uniform on nominal -+ 20 %
    "robot.payload_time" = {uniform = [0, 10]}   # uniform on [low, high]
    "controller.k1" = {normal = [40, 4], clip = [30, 50]}   # mean, sd; clip optional
    "robot.integrator" = {choices = [1, 2]}
    # levels = 5: grid points of a continuous parameter (method "grid", default 3)

    [criteria]                    # a run passes if every metric is within bounds
    steady_s = {max = 0.05}
    reaching_time = {max = 3.0}

The nominal of a `percent` parameter is its value in the scenario's
parameter set (the FMU's start value unless the scenario sets it). Every
problem is reported on a line of its own (SpecError).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..cosim import CoSimulationError
from ..textfiles import read_toml
from ..study import IMPLEMENTATIONS, SCENARIOS
from .sampling import METHODS, Distribution

__all__ = ["METRICS", "SpecError", "Spec", "load_spec", "parse_spec", "distributions"]

METRICS = {
    "reaching_time": "reaching time (s)",
    "steady_s": "steady sup ||s||",
    "tracking_error": "max |q - q_d| last half",
    "max_nu": "max |nu| (V)",
    "chattering": "chattering index (V/s)",
}
"""Metric column of runs.csv -> its name in study.metrics.summary."""
KINDS = ("uniform", "percent", "normal", "choices")
KEYS = {"scenario", "stop_time", "step", "fmus", "controller", "plant", "runs", "method", "seed",
        "parameters", "criteria"}


class SpecError(CoSimulationError):
    """A bad campaign spec: one line per problem."""


@dataclass
class Spec:
    """A checked campaign spec: `scenario` (a study scenario), `stop_time`
    and `step` (s), `fmus`, `controller`, `plant` (implementations, see
    study.implementations), `runs`, `method` (sampling.METHODS), `seed`,
    `parameters` ("instance.variable" -> its TOML table, checked), and
    `criteria` (metric -> {"max": bound, "min": bound})."""

    scenario: str = "paper"
    stop_time: float = 10.0
    step: float = 1e-3
    fmus: str = "native"
    controller: str | None = None
    plant: str | None = None
    runs: int = 100
    method: str = "lhs"
    seed: int = 0
    parameters: dict = field(default_factory=dict)
    criteria: dict = field(default_factory=dict)


def load_spec(path: Path | str) -> Spec:
    """The checked Spec of the TOML file `path`. Raises SpecError (one line
    per problem) for a file that cannot be read, is no TOML, or breaks a
    rule."""
    path = Path(path)
    return parse_spec(read_toml(path, "the campaign spec", SpecError), str(path))


def parse_spec(data: dict, source: str = "spec") -> Spec:
    """The checked Spec of the TOML table `data` (read from `source`, the
    name the problems start with). Raises SpecError, one line per problem."""
    problems = [f"unknown key '{k}' (known: {', '.join(sorted(KEYS))})" for k in data if k not in KEYS]
    spec = Spec()
    for key, check in (("scenario", _scenario), ("stop_time", _positive), ("step", _positive),
                       ("fmus", _implementation), ("controller", _implementation),
                       ("plant", _implementation), ("runs", _count), ("method", _method),
                       ("seed", _seed)):
        if key in data:
            problem = check(data[key])
            if problem:
                problems.append(f"{key}: {problem}")
            else:
                setattr(spec, key, data[key])
    for table, check in (("parameters", _parameter), ("criteria", _criterion)):
        entries = data.get(table, {})
        if not isinstance(entries, dict):
            problems.append(f"{table}: must be a table")
            continue
        problems += [f"{table}.{name}: {p}" for name, entry in entries.items()
                     for p in [check(name, entry)] if p]
        setattr(spec, table, entries)
    if problems:
        raise SpecError("\n".join(f"{source}: {p}" for p in problems))
    return spec


def distributions(spec: Spec, nominal: dict) -> list[Distribution]:
    """The Distribution of every parameter of `spec`, in spec order;
    `nominal` ("instance.variable[i]" -> value), the scenario's values, gives
    the centre of a `percent` one. Raises SpecError (one line per problem)
    for a `percent` parameter without a numeric nominal."""
    found, problems = [], []
    for name, entry in spec.parameters.items():
        levels = entry.get("levels", 3)
        if "uniform" in entry:
            low, high = entry["uniform"]
            found.append(Distribution(name, "uniform", low, high, levels=levels))
        elif "percent" in entry:
            centre = nominal.get(name)
            if not isinstance(centre, (int, float)) or isinstance(centre, bool):
                problems.append(f"parameters.{name}: no numeric nominal value in scenario "
                                f"'{spec.scenario}' (is the name right?)")
                continue
            half = abs(centre) * entry["percent"] / 100
            found.append(Distribution(name, "uniform", centre - half, centre + half, levels=levels))
        elif "normal" in entry:
            mean, sd = entry["normal"]
            low, high = entry.get("clip", (-math.inf, math.inf))
            found.append(Distribution(name, "normal", low, high, mean, sd, levels=levels))
        else:
            found.append(Distribution(name, "choices", choices=tuple(entry["choices"])))
    if problems:
        raise SpecError("\n".join(problems))
    return found


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _scenario(x):
    return None if x in SCENARIOS else f"unknown scenario {x!r} (choose from {', '.join(SCENARIOS)})"


def _positive(x):
    return None if _number(x) and x > 0 else f"must be a positive number of seconds, not {x!r}"


def _implementation(x):
    return None if x in IMPLEMENTATIONS else f"must be one of {', '.join(IMPLEMENTATIONS)}, not {x!r}"


def _count(x):
    return None if isinstance(x, int) and not isinstance(x, bool) and x > 0 \
        else f"must be a positive whole number, not {x!r}"


def _method(x):
    return None if x in METHODS else f"unknown method {x!r} (choose from {', '.join(METHODS)})"


def _seed(x):
    return None if isinstance(x, int) and not isinstance(x, bool) and 0 <= x < 2 ** 63 \
        else f"must be a whole number in [0, 2^63), not {x!r}"


def _pair(x) -> bool:
    return isinstance(x, list) and len(x) == 2 and all(map(_number, x))


def _parameter(name: str, entry) -> str | None:
    """The problem of parameter `name`'s table `entry`, or None."""
    instance, dot, variable = name.partition(".")
    if not dot or not instance or not variable:
        return "must be named instance.variable (e.g. robot.m1, robot.fv[1])"
    if not isinstance(entry, dict):
        return f"must be a table such as {{uniform = [low, high]}}, not {entry!r}"
    kinds = [k for k in KINDS if k in entry]
    extra = set(entry) - set(KINDS) - {"clip", "levels"}
    if len(kinds) != 1 or extra:
        return f"needs exactly one of {', '.join(KINDS)} (and optionally clip, levels)"
    value, kind = entry[kinds[0]], kinds[0]
    levels = entry.get("levels", 3)
    if not isinstance(levels, int) or isinstance(levels, bool) or levels < 1:
        return f"levels must be a positive whole number, not {levels!r}"
    if "clip" in entry and (kind != "normal" or not _pair(entry["clip"])
                            or entry["clip"][0] > entry["clip"][1]):
        return "clip = [low, high] (low <= high) is for a normal distribution only"
    return _distribution_problem(kind, value)


def _distribution_problem(kind: str, value) -> str | None:
    """The problem of the value of distribution `kind`, or None."""
    if kind == "uniform" and not (_pair(value) and value[0] <= value[1]):
        return f"uniform = [low, high] with finite low <= high, not {value!r}"
    if kind == "percent" and not (_number(value) and value >= 0):
        return f"percent must be a finite number >= 0, not {value!r}"
    if kind == "normal" and not (_pair(value) and value[1] > 0):
        return f"normal = [mean, sd] with finite mean and sd > 0, not {value!r}"
    if kind == "choices" and not (isinstance(value, list) and value
                                  and all(_number(v) or isinstance(v, bool) for v in value)):
        return f"choices must be a non-empty list of numbers, not {value!r}"
    return None


def _criterion(name: str, entry) -> str | None:
    """The problem of criterion `name`'s table `entry`, or None."""
    if name not in METRICS:
        return f"unknown metric (choose from {', '.join(METRICS)})"
    if not isinstance(entry, dict) or not entry or set(entry) - {"max", "min"} \
            or not all(map(_number, entry.values())):
        return f"must be a table such as {{max = 0.05}} (max, min: finite numbers), not {entry!r}"
    return None

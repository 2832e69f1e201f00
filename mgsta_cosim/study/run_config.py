"""A run from a file (`mgsta-cosim run --config FILE.toml`) and how the
settings of the command line, the file and the defaults combine.

The file (TOML; every key optional; see examples/k1_40.toml):

    scenario = "paper"          # a key of study.SCENARIOS
    stop_time = 10.0            # s
    step = 1e-3                 # communication step, s
    fmus = "native"             # all three FMUs: "native" or "python"
    controller = "python"       # overrides fmus for the controller
    plant = "python"            #   and for the robot
    name = "paper_k1_40"        # base name of the output files (default: the scenario)
    gains = "design.json"       # `design robot --json` output, relative to this file

    [set]                       # start values, as --set: "instance.variable" = number
    "controller.k1" = 40

Precedence: an option given on the command line wins over the file, the
file over the defaults. Start values, from the lowest to the highest: the
file's gains, its [set], the command line's --gains, its --set; a later one
replaces an earlier one of the same variable. A bad file is one line
(ConfigError) naming the file and what is wrong.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from ..cosim import CoSimulationError
from ..cosim.errors import shown
from .outputs import OutputError, check_base_name
from .textfiles import read_toml
from .closed_loop import IMPLEMENTATIONS, INSTANCES, SCENARIOS
from .gains import load_design, nominal_warning

__all__ = ["SETTINGS", "KEYS", "ConfigError", "Override", "RunConfig", "RunSettings",
           "load_config", "parse_config", "resolve"]

SETTINGS = ("scenario", "stop_time", "step", "fmus", "controller", "plant", "name", "gains")
"""The settings a file and the command line both give (command-line option
--stop-time is stop_time)."""
KEYS = (*SETTINGS, "set")
"""The top-level keys of a run file."""


class ConfigError(CoSimulationError):
    """A run file that cannot be used: one line naming it and what is wrong."""


@dataclass(frozen=True)
class Override:
    """A start value on top of the scenario's: `name` "instance.variable",
    its `value` (a number) and its `source`, where it came from ("--set",
    "--config FILE", "--gains FILE", "gains FILE of --config FILE")."""

    name: str
    value: int | float
    source: str


@dataclass(frozen=True)
class RunConfig:
    """A checked run file: its `path`, the `settings` it gives (a key of
    SETTINGS -> value; gains as a Path resolved against the file's folder)
    and its `start_values` ("instance.variable" -> number, from [set])."""

    path: Path
    settings: dict = field(default_factory=dict)
    start_values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class RunSettings:
    """What a run does: `scenario`, `stop_time` and `step` (s), the
    implementations `fmus`, `controller`, `plant` (None: not chosen), the
    base `name` of its files and its `overrides` (Override, lowest
    precedence first)."""

    scenario: str
    stop_time: float
    step: float
    fmus: str | None
    controller: str | None
    plant: str | None
    name: str
    overrides: tuple = ()

    def used(self) -> list[Override]:
        """The overrides that take effect (the last of each variable), in
        the order the variables first appear."""
        return list({o.name: o for o in self.overrides}.values())

    def start_values(self) -> dict:
        """"instance.variable" -> value of the overrides that take effect."""
        return {o.name: o.value for o in self.used()}


def load_config(path: Path | str) -> RunConfig:
    """The checked RunConfig of the TOML file `path`. Raises ConfigError
    (one line) for a file that cannot be read, is no TOML (the message
    gives the line) or breaks a rule of the format."""
    path = Path(path)
    return parse_config(read_toml(path, "the run file", ConfigError), path)


def parse_config(data: dict, path: Path | str) -> RunConfig:
    """The checked RunConfig of the TOML table `data` read from the file
    `path` (named in the error; a relative gains file is taken from its
    folder). Raises ConfigError, one line with every problem."""
    path = Path(path)
    problems = [f"unknown key '{key}' (allowed: {', '.join(KEYS)})" for key in data
                if key not in KEYS]
    settings = {}
    for key in SETTINGS:
        if key in data:
            problem = _CHECKS[key](data[key])
            if problem:
                problems.append(f"{key}: {problem}")
            else:
                settings[key] = data[key]
    for key in ("stop_time", "step"):
        if key in settings:
            settings[key] = float(settings[key])   # as the command line's
    if "gains" in settings:
        settings["gains"] = path.parent / settings["gains"]
    table = data.get("set", {})
    if not isinstance(table, dict):
        problems.append("set: must be a table of \"instance.variable\" = number")
        table = {}
    problems += [f"set: {p}" for name, value in table.items() for p in [_start_value(name, value)] if p]
    if problems:
        raise ConfigError(shown(f"{path}: " + "; ".join(problems)))  # one line, whatever the keys
    return RunConfig(path, settings, dict(table))


def resolve(command_line: dict, sets, config: RunConfig | None, defaults: dict) -> RunSettings:
    """The RunSettings of a run: each setting of SETTINGS from
    `command_line` (setting -> value, None where not given) if given, else
    from `config` (a RunConfig, or None), else from `defaults` (setting ->
    value; the name defaults to the scenario). `sets` are the command
    line's --set (name, value) pairs, in order. Reads the gains files
    (GainsError for a bad one; a warning for gains designed for another
    nominal model than the scenario's)."""
    given = config.settings if config else {}
    chosen = {key: command_line.get(key) if command_line.get(key) is not None
              else given.get(key, defaults.get(key)) for key in SETTINGS}
    overrides = []
    if command_line.get("gains") is None and "gains" in given:
        overrides += _gains(given["gains"], f"gains {given['gains']} of --config {config.path}",
                            chosen["scenario"])
    if config:
        overrides += [Override(n, v, f"--config {config.path}") for n, v in config.start_values.items()]
    if command_line.get("gains") is not None:
        overrides += _gains(command_line["gains"], f"--gains {command_line['gains']}",
                            chosen["scenario"])
    overrides += [Override(name, value, "--set") for name, value in sets]
    return RunSettings(chosen["scenario"], chosen["stop_time"], chosen["step"], chosen["fmus"],
                       chosen["controller"], chosen["plant"], chosen["name"] or chosen["scenario"],
                       tuple(overrides))


def _gains(path: Path, source: str, scenario: str) -> list[Override]:
    """The Overrides of the design gains file `path`, from `source`, for a
    run of `scenario` (warns if the design's nominal model is not the
    scenario's)."""
    gains, nominal = load_design(path)
    overrides = [Override(name, value, source) for name, value in gains.items()]
    mismatch = nominal_warning(nominal, scenario, str(path))
    if mismatch:
        warnings.warn(mismatch, stacklevel=2)
    return overrides


def _scenario(value) -> str | None:
    if value not in SCENARIOS:
        return f"unknown scenario {value!r} (choose from {', '.join(SCENARIOS)})"
    return None


def _positive(value) -> str | None:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (number and math.isfinite(value) and value > 0):
        return f"must be a positive number (s), not {value!r}"
    return None


def _implementation(value) -> str | None:
    if value not in IMPLEMENTATIONS:
        return f"unknown implementation {value!r} (choose from {', '.join(IMPLEMENTATIONS)})"
    return None


def _name(value) -> str | None:
    if not isinstance(value, str):
        return f"must be a string, not {value!r}"
    try:
        check_base_name(value)
    except OutputError as exc:
        return str(exc)
    return None


def _file(value) -> str | None:
    if not isinstance(value, str) or not value:
        return f"must be the path of a design JSON file, not {value!r}"
    return None


def _start_value(name: str, value) -> str | None:
    """The problem of the [set] entry `name` = `value`, None if none."""
    instance, dot, variable = name.partition(".")
    if not dot or not variable.strip() or not instance:
        return f"'{name}' is not instance.variable"
    if instance not in INSTANCES:
        return f"'{name}': instance must be one of {', '.join(INSTANCES)}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"'{name}': value {value!r} is not a number"
    return None


_CHECKS = {"scenario": _scenario, "stop_time": _positive, "step": _positive,
           "fmus": _implementation, "controller": _implementation, "plant": _implementation,
           "name": _name, "gains": _file}
"""Setting -> its check: the problem of a value as text, None if it is fine."""

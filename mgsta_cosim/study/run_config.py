"""A run from a file (`mgsta-cosim run --config FILE.toml`) and how the
settings of the command line, the file and the defaults combine.

The file (TOML; every key optional; see examples/k1_40.toml) holds the
settings of study.settings (scenario, stop_time, step, fmus, controller,
plant, fmi, name, gains) and a [set] table of start values, checked there.

Precedence: an option given on the command line wins over the file, the
file over the defaults (settings.DEFAULTS). Start values, from the lowest
to the highest: the file's gains, its [set], the command line's --gains,
its --set; a later one replaces an earlier one of the same variable. A
bad file is one line (ConfigError) naming the file and every problem.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .gains import gain_values
from .settings import DEFAULTS, SETTINGS, SettingsError, check_settings, check_start_values, one_line
from .textfiles import read_toml

__all__ = ["SETTINGS", "KEYS", "ConfigError", "Override", "RunConfig", "RunSettings",
           "load_config", "parse_config", "resolve"]

KEYS = (*SETTINGS, "set")
"""The top-level keys of a run file."""


class ConfigError(SettingsError):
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
    base `name` of its files, its `overrides` (Override, lowest precedence
    first) and the FMI version `fmi` of its FMUs (2 or 3)."""

    scenario: str
    stop_time: float
    step: float
    fmus: str | None
    controller: str | None
    plant: str | None
    name: str
    overrides: tuple = ()
    fmi: int = 2

    def used(self) -> list[Override]:
        """The overrides that take effect (the last of each variable), in
        the order the variables first appear."""
        return list({o.name: o for o in self.overrides}.values())

    def start_values(self) -> dict:
        """"instance.variable" -> value of the overrides that take effect."""
        return {o.name: o.value for o in self.used()}


def load_config(path: Path | str) -> RunConfig:
    """The checked RunConfig of the TOML file `path`.

    Raises
    ------
    ConfigError
        (one line) for a file that cannot be read, is no TOML (the message
        gives the line) or breaks a rule of the format
    """
    path = Path(path)
    return parse_config(read_toml(path, "the run file", ConfigError), path)


def parse_config(data: dict, path: Path | str) -> RunConfig:
    """The checked RunConfig of a TOML table.

    Parameters
    ----------
    data : the TOML table
    path : the file it was read from (named in the error; a relative gains file
        is taken from its folder)

    Raises
    ------
    ConfigError
        one line with every problem
    """
    path = Path(path)
    problems = [f"unknown key '{key}' (allowed: {', '.join(KEYS)})" for key in data
                if key not in KEYS]
    settings, found = check_settings(data, path.parent)
    start_values, wrong = check_start_values(data.get("set", {}))
    if problems + found + wrong:
        raise ConfigError(one_line(path, problems + found + wrong))
    return RunConfig(path, settings, start_values)


def resolve(command_line: dict, sets, config: RunConfig | None) -> RunSettings:
    """The RunSettings of a run.

    Parameters
    ----------
    command_line : setting of SETTINGS -> value, None where not given
    sets : the command line's --set (name, value) pairs, in order
    config : the RunConfig of --config, or None

    Each setting is the command line's if given, else the file's, else
    settings.DEFAULTS' (the name defaults to the scenario). Reads the
    gains files: GainsError for a bad one, a warning for gains designed
    for another nominal model than the scenario's.
    """
    given = config.settings if config else {}
    chosen = {key: command_line.get(key) if command_line.get(key) is not None
              else given.get(key, DEFAULTS[key]) for key in SETTINGS}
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
                       tuple(overrides), chosen["fmi"])


def _gains(path: Path, source: str, scenario: str) -> list[Override]:
    """The Overrides of a design gains file for a run (gains.gain_values).

    Parameters
    ----------
    path : the design gains file
    source : where it was named, the Overrides' source
    scenario : the scenario run
    """
    return [Override(name, value, source) for name, value in gain_values(path, scenario).items()]

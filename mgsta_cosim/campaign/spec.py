"""The campaign spec (TOML) and its checks.

    scenario = "disturbed"        # the run settings of study.settings, as a run file's:
    stop_time = 10.0              #   scenario, stop_time, step, fmus, controller,
    step = 1e-3                   #   plant, name (the results folder's default),
    fmus = "native"               #   gains (a design JSON, relative to the spec)
    runs = 1000
    method = "lhs"                # "lhs", "random" or "grid"
    seed = 11

    [parameters]                  # "instance.variable" or "instance.variable[i]"
    "robot.m1" = {percent = 20}                  # uniform on nominal -+ 20 %
    "robot.payload_time" = {uniform = [0, 10]}   # uniform on [low, high]
    "controller.k1" = {normal = [40, 4], clip = [30, 50]}   # mean, sd; clip optional
    "robot.integrator" = {choices = [1, 2]}
    # levels = 5: grid points of a continuous parameter (method "grid", default 3)

    [set]                         # fixed start values of every run, as a run file's
    "controller.k1" = 60

    [criteria]                    # a run passes if every metric is within bounds
    steady_s = {max = 0.05}
    reaching_time = {max = 3.0}

The nominal of a `percent` parameter is its value in the scenario's
parameter set (the FMU's start value unless the scenario sets it). Start
values, from the lowest to the highest: the scenario's, the gains file's,
[set], the sampled ones; a variable is either fixed or sampled, not both.
A bad spec is one line naming the file and every problem (SpecError).

A campaign over any SSP system names its file instead of a scenario, and
its own metrics (campaign.expressions) over the columns it records:

    system = "Plant.ssp"          # relative to the spec; variant, algorithm optional
    stop_time = 2.0               # default: the system's DefaultExperiment
    step = 1e-3
    runs = 50
    [set]
    "gain.u" = 1.0
    [parameters]
    "integrator.x0" = {uniform = [0, 1]}
    [metrics]                     # name = "expression"
    final_x = "final(integrator.x)"
    settle = "settle_time(integrator.x, 2.0, 0.05)"
    [criteria]                    # bounds on these metrics, as above
    final_x = {max = 3.0}
    # pass = "final_x < 3 and settle < 1"   (a boolean over the metrics)

A run passes if it ran to the end and meets the criteria and `pass`.

Either kind may give timed events (campaign.events): `events = "FILE"`
and [[event]] tables whose time, ramp and values are fixed or sampled.
"""
from __future__ import annotations

import keyword
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..cosim.instance import SETTABLE, flat_variables, read_description, value_type
from ..cosim.names import split_name
from ..cosim.values import INT32, is_int32
from ..study.gains import gain_values
from ..study.settings import (DEFAULTS, SETTINGS, SYSTEM_SETTINGS, SettingsError, brief,
                              check_settings, check_start_values, check_system_settings,
                              finite_number, one_line)
from ..study.textfiles import read_toml
from .events import event_columns, event_problems_in, parse_events
from .expressions import ExpressionError, parse_condition, parse_metric
from .sampling import METHODS, Distribution

__all__ = ["METRICS", "MAX_RUNS", "KEYS", "SYSTEM_KEYS", "SpecError", "Spec", "load_spec",
           "parse_spec", "distributions", "check_against", "check_columns"]

METRICS = {
    "reaching_time": "reaching time (s)",
    "steady_s": "steady sup ||s||",
    "floor_s": "floor sup ||s||",
    "tracking_error": "max |q - q_d| last half",
    "max_nu": "max |nu| (V)",
    "chattering": "chattering index (V/s)",
}
"""Metric column of runs.csv -> its name in study.metrics.summary."""
MAX_RUNS = 10**7
"""The most runs of a campaign (a spec's runs, --runs, a grid's points)."""
KINDS = ("uniform", "percent", "normal", "choices")
KEYS = (*SETTINGS, "set", "runs", "method", "seed", "parameters", "criteria", "events", "event")
"""The top-level keys of a campaign spec."""
SYSTEM_KEYS = (*SYSTEM_SETTINGS, "stop_time", "step", "name", "set", "runs", "method", "seed",
               "parameters", "metrics", "pass", "criteria", "events", "event")
"""The top-level keys of a campaign spec over any SSP system."""
ROBOT_KEYS = ("scenario", "fmus", "controller", "plant", "fmi", "gains")
"""The settings of the closed loop that a system campaign does not take."""
COLUMNS = ("id", "seed", "pass", "status", "message")
"""The columns of runs.csv a metric may not be named after."""


class SpecError(SettingsError):
    """A bad campaign spec: one line naming it and every problem."""


@dataclass
class Spec:
    """A checked campaign spec: the run settings of study.settings
    (`scenario`, `stop_time` and `step` in s, the implementations `fmus`,
    `controller`, `plant`, None: as a run chooses them; the FMI version
    `fmi`, 2 or 3; `name`, None: the
    spec's file name), `start_values` ("instance.variable" -> number fixed
    in every run: the gains file's, then [set]), `runs`, `method`
    (sampling.METHODS), `seed`, `parameters` ("instance.variable" -> its
    TOML table, checked), and `criteria` (metric -> {"max": bound, "min": bound}).
    A campaign over any SSP system has `system` (its path; None: the closed
    loop's campaign), `variant` (None: SystemStructure.ssd), `algorithm`,
    `metrics` (name -> expressions.Expression), `condition` (the `pass`
    Expression, None: none) and `stop_time` None for the system's own.
    Either has `events` (the events file's Events, None: none) and
    `event_tables` (its [[event]] tables, campaign.events.EventTable), and
    `source` (its file's name, for messages)."""

    scenario: str = DEFAULTS["scenario"]
    stop_time: float = DEFAULTS["stop_time"]
    step: float = DEFAULTS["step"]
    fmus: str | None = DEFAULTS["fmus"]
    controller: str | None = DEFAULTS["controller"]
    plant: str | None = DEFAULTS["plant"]
    fmi: int = DEFAULTS["fmi"]
    name: str | None = DEFAULTS["name"]
    start_values: dict = field(default_factory=dict)
    runs: int = 100
    method: str = "lhs"
    seed: int = 0
    parameters: dict = field(default_factory=dict)
    criteria: dict = field(default_factory=dict)
    system: Path | None = None
    variant: str | None = None
    algorithm: str = "gauss-seidel"
    metrics: dict = field(default_factory=dict)
    condition: object = None
    events: object = None
    event_tables: list = field(default_factory=list)
    source: str = "spec"

    @property
    def sampled(self) -> dict:
        """Every sampled column of runs.csv -> its distribution table: the
        parameters, then the events' sampled fields (campaign.events)."""
        return {**self.parameters, **event_columns(self.event_tables)}


def load_spec(path: Path | str) -> Spec:
    """The checked Spec of the TOML file `path`.

    Raises
    ------
    SpecError
        (one line per problem) for a file that cannot be read, is no TOML, or
        breaks a rule
    """
    path = Path(path)
    return parse_spec(read_toml(path, "the campaign spec", SpecError), str(path))


def parse_spec(data: dict, source: str = "spec") -> Spec:
    """The checked Spec of a TOML table; reads the gains file, if any.

    Parameters
    ----------
    data : the TOML table
    source : the file it was read from (named in the error; a relative gains
        file is taken from its folder), default "spec"

    Raises
    ------
    GainsError
        for a bad gains file
    SpecError
        one line with every problem
    """
    if "system" in data:
        return _system_spec(data, source)
    problems = [f"unknown key '{k}' (allowed: {', '.join(KEYS)})" for k in data if k not in KEYS]
    settings, found = check_settings(data, Path(source).parent)
    fixed, wrong = check_start_values(data.get("set", {}))
    problems += found + wrong
    gains = settings.pop("gains", None)
    spec = Spec(**settings, source=source)
    problems += _sampling(data, spec, _criterion, Path(source).parent)
    if not problems and spec.step > spec.stop_time:
        problems.append(f"step: {spec.step:g} s is longer than stop_time {spec.stop_time:g} s")
    if problems:
        raise SpecError(one_line(source, problems))
    spec.start_values = {**(gain_values(gains, spec.scenario) if gains else {}), **fixed}
    both = [name for name in spec.parameters if name in spec.start_values]
    if both:
        raise SpecError(one_line(source, [f"parameters.{name}: also fixed (by [set] or gains); "
                                          f"sample it or fix it, not both" for name in both]))
    return spec


def _sampling(data: dict, spec: Spec, criterion, folder: Path) -> list[str]:
    """Check and set on `spec` the sampling of `data`: runs, method, seed,
    [parameters], [criteria] and the events (events, [[event]]); the problems.

    Parameters
    ----------
    data : the TOML table
    spec : the Spec being filled
    criterion : the check of a criterion, (name, entry) -> problem or None
    folder : the spec's folder (of a relative events file)
    """
    problems = []
    for key, check in (("runs", _count), ("method", _method), ("seed", _seed)):
        if key in data:
            problem = check(data[key])
            if problem:
                problems.append(f"{key}: {problem}")
            else:
                setattr(spec, key, data[key])
    for table, check in (("parameters", _parameter), ("criteria", criterion)):
        entries = data.get(table, {})
        if not isinstance(entries, dict):
            problems.append(f"{table}: must be a table")
            continue
        problems += [f"{table}.{name}: {p}" for name, entry in entries.items()
                     for p in [check(name, entry)] if p]
        setattr(spec, table, entries)
    spec.events, spec.event_tables, found = parse_events(data, folder, _entry)
    problems += found
    clash = [name for name in event_columns(spec.event_tables) if name in spec.parameters]
    problems += [f"parameters.{name}: named like a column of an event's sampled field"
                 for name in clash]
    return problems


def _system_spec(data: dict, source: str) -> Spec:
    """The checked Spec of a campaign over any SSP system.

    Parameters
    ----------
    data : the TOML table, with `system`
    source : the file it was read from

    Raises
    ------
    SpecError
        one line with every problem
    """
    problems = [f"{k}: is a setting of the closed loop's campaign, not of one over a system"
                if k in ROBOT_KEYS else f"unknown key '{k}' (allowed: {', '.join(SYSTEM_KEYS)})"
                for k in data if k not in SYSTEM_KEYS]
    folder = Path(source).parent
    settings, found = check_settings({k: data[k] for k in ("stop_time", "step", "name")
                                      if k in data}, folder)
    chosen, wrong = check_system_settings(data, folder)
    fixed, bad = check_start_values(data.get("set", {}), any_instance=True)
    problems += found + wrong + bad
    spec = Spec(**{"stop_time": None, **settings, **chosen}, start_values=fixed, source=source)
    sampled = data["parameters"] if isinstance(data.get("parameters"), dict) else {}
    metrics, found = _metrics(data.get("metrics"), list(sampled))
    problems += found
    spec.metrics = metrics
    named = list(data["metrics"]) if isinstance(data.get("metrics"), dict) else []
    # a metric refused is its own problem, not also of the criteria and pass that name it
    problems += _sampling(data, spec, lambda name, entry: _criterion(name, entry, named), folder)
    if "pass" in data:
        try:
            spec.condition = parse_condition(data["pass"], named)
        except ExpressionError as exc:
            problems.append(f"pass: {exc}")
    if not problems and spec.stop_time is not None and spec.step > spec.stop_time:
        problems.append(f"step: {spec.step:g} s is longer than stop_time {spec.stop_time:g} s")
    if problems:
        raise SpecError(one_line(source, problems))
    both = [f"parameters.{name}: also fixed by [set]; sample it or fix it, not both"
            for name in spec.parameters if name in spec.start_values]
    if both:
        raise SpecError(one_line(source, both))
    return spec


def _metrics(table, parameters: list[str]) -> tuple[dict, list[str]]:
    """The [metrics] table of a system campaign, each parsed: (name ->
    Expression, problems).

    Parameters
    ----------
    table : the table (None: missing)
    parameters : the sampled parameters (no metric takes their names)
    """
    if not isinstance(table, dict) or not table:
        return {}, ['metrics: a campaign over a system needs a [metrics] table of '
                    'name = "expression" (e.g. final_x = "final(integrator.x)")']
    metrics, problems = {}, []
    for name, text in table.items():
        if not name.isidentifier() or keyword.iskeyword(name) or name in COLUMNS \
                or name in parameters:
            problems.append(f"metrics.{name}: a metric is named like a Python variable "
                            f"(letters, digits, _), not {', '.join(COLUMNS)} or a parameter")
            continue
        try:
            metrics[name] = parse_metric(text)
        except ExpressionError as exc:
            problems.append(f"metrics.{name}: {exc}")
    return metrics, problems


def distributions(spec: Spec, nominal: dict) -> list[Distribution]:
    """The Distribution of every sampled column of `spec` (Spec.sampled), in order.

    Parameters
    ----------
    spec : the Spec
    nominal : "instance.variable[i]" -> value, the scenario's values; gives the
        centre of a `percent` one

    Raises
    ------
    SpecError
        (one line per problem) for a `percent` parameter without a numeric nominal
    """
    found, problems = [], []
    for name, entry in spec.sampled.items():
        levels = entry.get("levels", 3)
        if "uniform" in entry:
            low, high = entry["uniform"]
            found.append(Distribution(name, "uniform", low, high, levels=levels))
        elif "percent" in entry:
            centre = nominal.get(name)
            if not isinstance(centre, (int, float)) or isinstance(centre, bool):
                where = f"scenario '{spec.scenario}'" if spec.system is None else "the system"
                problems.append(f"parameters.{name}: no numeric nominal value in {where} "
                                f"(is the name right?)")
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
        raise SpecError("; ".join(problems))
    return found


def _count(x):
    return None if isinstance(x, int) and not isinstance(x, bool) and 0 < x <= MAX_RUNS \
        else f"must be a positive whole number (at most {MAX_RUNS:.0e}), not {brief(x)}"


def _method(x):
    return None if isinstance(x, str) and x in METHODS \
        else f"unknown method {brief(x)} (choose from {', '.join(METHODS)})"


def _seed(x):
    return None if isinstance(x, int) and not isinstance(x, bool) and 0 <= x < 2 ** 63 \
        else f"must be a whole number in [0, 2^63), not {brief(x)}"


def _pair(x) -> bool:
    return isinstance(x, list) and len(x) == 2 and all(map(finite_number, x))


def _parameter(name: str, entry) -> str | None:
    """The problem of a parameter's table, or None.

    Parameters
    ----------
    name : the parameter
    entry : its table
    """
    try:
        split_name(name)
    except ValueError:
        return "must be named instance.variable (e.g. robot.m1, robot.fv[1])"
    return _entry(entry)


def _entry(entry) -> str | None:
    """The problem of a distribution table (of a parameter or an event's
    field), or None.

    Parameters
    ----------
    entry : the table
    """
    if not isinstance(entry, dict):
        return f"must be a table such as {{uniform = [low, high]}}, not {brief(entry)}"
    kinds = [k for k in KINDS if k in entry]
    extra = set(entry) - set(KINDS) - {"clip", "levels"}
    if len(kinds) != 1 or extra:
        return f"needs exactly one of {', '.join(KINDS)} (and optionally clip, levels)"
    value, kind = entry[kinds[0]], kinds[0]
    levels = entry.get("levels", 3)
    if not isinstance(levels, int) or isinstance(levels, bool) or not 0 < levels <= MAX_RUNS:
        return f"levels must be a positive whole number (at most {MAX_RUNS:.0e}), not {brief(levels)}"
    if "clip" in entry and (kind != "normal" or not _pair(entry["clip"])
                            or entry["clip"][0] > entry["clip"][1]):
        return "clip = [low, high] (low <= high) is for a normal distribution only"
    return _distribution_problem(kind, value)


def _distribution_problem(kind: str, value) -> str | None:
    """The problem of the value of a distribution, or None.

    Parameters
    ----------
    kind : the distribution
    value : its value
    """
    if kind == "uniform" and not (_pair(value) and value[0] <= value[1]):
        return f"uniform = [low, high] with finite low <= high, not {brief(value)}"
    if kind == "percent" and not (finite_number(value) and value >= 0):
        return f"percent must be a finite number >= 0, not {brief(value)}"
    if kind == "normal" and not (_pair(value) and value[1] > 0):
        return f"normal = [mean, sd] with finite mean and sd > 0, not {brief(value)}"
    if kind == "choices" and not (isinstance(value, list) and value
                                  and all(finite_number(v) or isinstance(v, bool) for v in value)):
        return f"choices must be a non-empty list of numbers, not {brief(value)}"
    return None


def _criterion(name: str, entry, metrics=METRICS) -> str | None:
    """The problem of a criterion's table, or None.

    Parameters
    ----------
    name : the criterion
    entry : its table
    metrics : the metrics a criterion may bound (default METRICS)
    """
    if name not in metrics:
        return f"unknown metric (choose from {', '.join(metrics)})"
    if not isinstance(entry, dict) or not entry or set(entry) - {"max", "min"} \
            or not all(map(finite_number, entry.values())):
        return f"must be a table such as {{max = 0.05}} (max, min: finite numbers), not {brief(entry)}"
    return None


def check_against(spec: Spec, loop) -> None:
    """Check the sampled parameters and the fixed start values of `spec` before
    any run: each must be a parameter (or an unconnected input) of an
    instance, an Integer or Boolean sampled by choices, or fixed to a value,
    that fits it; and its events (campaign.events.event_problems_in).

    Parameters
    ----------
    spec : the Spec
    loop : the System, the closed loop or spec.system's (its FMUs' model descriptions)

    Raises
    ------
    SpecError
        one line naming the spec's file, with every problem
    """
    variables = _variables(loop)
    fed = {c.target: c.source for c in loop.connections}
    problems = []
    where = "the closed loop" if spec.system is None else "the system"
    for name, entry in spec.parameters.items():
        instance, variable = split_name(name)
        problem = _settable(name, entry, variables.get(instance), variable, fed, where)
        if problem:
            problems.append(f"parameters.{name}: {problem}")
    for name, value in spec.start_values.items():
        instance, variable = split_name(name)
        problem = _settable(name, {"choices": [value]}, variables.get(instance), variable, fed,
                            where)
        if problem:
            problems.append(f"set.{name}: {problem.replace('choice ', 'value ')}")
    problems += event_problems_in(spec.events, spec.event_tables, variables, fed, where)
    if problems:
        raise SpecError(one_line(spec.source, problems))


def _variables(system) -> dict:
    """Instance -> its variables by name, of the System `system`."""
    return {comp.name: {v.name: v for v in flat_variables(read_description(comp.fmu))}
            for comp in system.components}


def check_columns(spec: Spec, system) -> None:
    """Check, before any run, that every column the metrics of `spec` read
    is a Real, Integer or Boolean variable of an instance of `system`.

    Parameters
    ----------
    spec : the Spec of a campaign over a system
    system : its System

    Raises
    ------
    SpecError
        one line with every problem
    """
    variables, problems = _variables(system), []
    for metric, expression in spec.metrics.items():
        for column in expression.names:
            instance, dot, variable = column.partition(".")
            var = variables.get(instance, {}).get(variable) if dot else None
            if var is None:
                problem = f"no column '{column}' in the system (instance.variable of " \
                          f"{', '.join(variables)})"
            elif value_type(var) not in ("Real", "Integer", "Boolean"):
                problem = f"column '{column}' is {value_type(var)}: only numbers are recorded"
            else:
                continue
            problems.append(f"metrics.{metric}: '{expression.text}': {problem}")
    if problems:
        raise SpecError("; ".join(problems))


def _settable(name: str, entry: dict, variables: dict | None, variable: str, fed: dict,
              where: str = "the closed loop"):
    """The problem of sampling a parameter of an instance, or None.

    Parameters
    ----------
    name : the parameter, "instance.variable"
    entry : its table
    variables : the instance's variables by name; None: no such instance
    variable : the variable's name
    fed : input name -> the output connected to it
    where : the system, as the message names it
    """
    if variables is None:
        return f"no such instance in {where}"
    var = variables.get(variable)
    if var is None:
        return f"no variable '{variable}' in {name.partition('.')[0]}"
    if var.causality not in SETTABLE or var.variability == "constant":
        what = "a constant" if var.variability == "constant" else f"{var.causality}"
        return f"is {what}, not a parameter: its value cannot be set"
    if name in fed:
        return f"is connected to {fed[name]}: its value comes from there and cannot be set"
    kind = value_type(var)
    if kind == "String":
        return "is a String: only numbers are sampled"
    if kind == "Real":
        return None
    if "choices" not in entry:
        return f"is {kind}: sample it with choices = [...] (a sampled number is not whole)"
    fits = is_int32 if kind == "Integer" else (lambda v: v in (0, 1))
    bad = [v for v in entry["choices"] if not fits(v)]
    need = f"a whole number in [{INT32[0]}, {INT32[1]}]" if kind == "Integer" else "0 or 1"
    return f"is {kind}: choice {brief(bad[0])} is not {need}" if bad else None

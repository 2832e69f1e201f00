"""The tuning spec (TOML) of `mgsta-cosim tune` and its checks.

    trials = 24                   # candidate campaigns at most (--trials)
    seed = 26                     # the optimiser's seed: same seed, same search
    popsize = 4                   # differential evolution's population per variable

    [campaign]                    # the campaign a candidate is judged on: a
    scenario = "disturbed"        #   campaign spec (campaign.spec) whose seed
    runs = 16                     #   and runs are the training set's
    seed = 11
    [campaign.set] ...
    [campaign.parameters] ...

    [holdout]                     # the held-out plants: the same box, another seed
    seed = 1011
    runs = 1000

    [variables]                   # "controller.NAME" -> its range
    "controller.k1" = {range = [20, 400], log = true}
    "controller.discretization" = {choices = [1, 3]}

    [objective]                   # what the search makes small: a statistic
    minimize = "reaching_time.p95"

    [constraints]                 # bounds on statistics, as the campaign's criteria
    converged = {min = 1.0}
    "floor_s.p95" = {max = 1e-5}

A statistic is `converged` (the fraction of runs converged) or
METRIC.STAT, METRIC a column of campaign.METRICS, STAT one of
objective.STATS. The paper's design (the scenario's controller) is the
reference the held-out campaign compares with. A bad spec is one line
naming the file and every problem (TuneSpecError).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..campaign.spec import Spec, parse_spec
from ..cosim.names import split_name
from ..study.settings import SettingsError, brief, finite_number, one_line
from ..study.textfiles import read_toml
from .objective import statistic_problem

__all__ = ["KEYS", "TuneSpec", "TuneSpecError", "Variable", "load_tune_spec", "parse_tune_spec"]

KEYS = ("trials", "seed", "popsize", "campaign", "holdout", "variables", "objective", "constraints")
"""The top-level keys of a tuning spec."""
MAX_TRIALS = 100_000
"""The most candidate campaigns of a tune."""


class TuneSpecError(SettingsError):
    """A bad tuning spec: one line naming it and every problem."""


@dataclass(frozen=True)
class Variable:
    """A design variable: the controller start value `name`
    ("controller.k1"), continuous on [low, high] (on a log scale if `log`),
    or one of `choices` (an Integer such as discretization)."""

    name: str
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    choices: tuple = ()


@dataclass
class TuneSpec:
    """A checked tuning spec: the training campaign `campaign` (a
    campaign.Spec, its seed and runs the training set's), the held-out
    `holdout_seed` and `holdout_runs`, the design `variables`, the
    `objective` statistic minimised, the `constraints` (statistic ->
    {"max": bound, "min": bound}), the number of candidates `trials`, the
    optimiser's `seed` and `popsize`, and `source` (the file's name)."""

    campaign: Spec
    holdout_seed: int
    holdout_runs: int
    variables: list = field(default_factory=list)
    objective: str = "reaching_time.p95"
    constraints: dict = field(default_factory=dict)
    trials: int = 24
    seed: int = 0
    popsize: int = 4
    source: str = "spec"

    def holdout(self, runs: int | None = None) -> Spec:
        """The held-out campaign: the training campaign on the held-out seed.

        Parameters
        ----------
        runs : its runs (default holdout_runs)
        """
        return replace(self.campaign, seed=self.holdout_seed, runs=runs or self.holdout_runs)


def load_tune_spec(path: Path | str) -> TuneSpec:
    """The checked TuneSpec of the TOML file `path`.

    Raises
    ------
    TuneSpecError
        (one line naming the file, every problem) for a file that cannot be
        read, is no TOML, or breaks a rule
    """
    path = Path(path)
    return parse_tune_spec(read_toml(path, "the tuning spec", TuneSpecError), str(path))


def parse_tune_spec(data: dict, source: str = "spec") -> TuneSpec:
    """The checked TuneSpec of a TOML table.

    Parameters
    ----------
    data : the TOML table
    source : the file it was read from (named in the error; the campaign's
        relative files are taken from its folder)

    Raises
    ------
    TuneSpecError
        one line with every problem (the campaign's own included)
    """
    problems = [f"unknown key '{k}' (allowed: {', '.join(KEYS)})" for k in data if k not in KEYS]
    for key, low, high in (("trials", 1, MAX_TRIALS), ("seed", 0, 2 ** 32 - 1), ("popsize", 1, 1000)):
        if key in data and not _whole(data[key], low, high):
            problems.append(f"{key}: must be a whole number in [{low}, {high}], not {brief(data[key])}")
    campaign = None
    if not isinstance(data.get("campaign"), dict):
        problems.append("campaign: needs a [campaign] table (a campaign spec, as "
                        "campaigns/robustness.toml)")
    elif "system" in data["campaign"]:
        problems.append("campaign: a tune is of the closed loop's campaign, not one over a system")
    else:
        try:
            campaign = parse_spec(data["campaign"], source)
        except SettingsError as exc:
            problems.append("campaign: " + str(exc).removeprefix(f"{source}: "))
    holdout = data.get("holdout")
    if not isinstance(holdout, dict) or set(holdout) - {"seed", "runs"} \
            or not _whole(holdout.get("seed"), 0, 2 ** 63 - 1) \
            or not _whole(holdout.get("runs", 1), 1, 10 ** 7):
        problems.append(f"holdout: must be a table {{seed = whole number, runs = whole "
                        f"number}}, not {brief(holdout)}")
    elif campaign is not None and holdout["seed"] == campaign.seed:
        problems.append(f"holdout.seed: {holdout['seed']} is the training campaign's seed; the "
                        f"held-out plants need another")
    variables = _variables(data.get("variables"), campaign, problems)
    objective = data.get("objective")
    if not isinstance(objective, dict) or set(objective) != {"minimize"}:
        problems.append(f"objective: must be a table {{minimize = \"METRIC.STAT\"}}, not "
                        f"{brief(objective)}")
    else:
        problem = statistic_problem(objective["minimize"])
        if problem:
            problems.append(f"objective.minimize: {problem}")
    constraints = data.get("constraints", {})
    if not isinstance(constraints, dict):
        problems.append("constraints: must be a table")
        constraints = {}
    for name, entry in constraints.items():
        problem = statistic_problem(name) or _bounds_problem(entry)
        if problem:
            problems.append(f"constraints.{name}: {problem}")
    if problems:
        raise TuneSpecError(one_line(source, problems))
    return TuneSpec(campaign=campaign, holdout_seed=holdout["seed"],
                    holdout_runs=holdout.get("runs", campaign.runs), variables=variables,
                    objective=objective["minimize"], constraints=constraints,
                    trials=data.get("trials", 24), seed=data.get("seed", 0),
                    popsize=data.get("popsize", 4), source=source)


def _variables(table, campaign: Spec | None, problems: list[str]) -> list[Variable]:
    """The design variables of the [variables] table; adds to `problems`.

    Parameters
    ----------
    table : the table (None: missing)
    campaign : the training campaign (a variable may be neither fixed nor sampled there), or None
    problems : the list of problems found so far
    """
    if not isinstance(table, dict) or not table:
        problems.append('variables: needs a [variables] table such as "controller.k1" = '
                        '{range = [20, 400]}')
        return []
    found = []
    for name, entry in table.items():
        where = f"variables.{name}"
        try:
            instance, _ = split_name(name)
        except ValueError:
            instance = None
        if instance != "controller":
            problems.append(f"{where}: a design variable is a controller's (controller.NAME)")
            continue
        if campaign is not None and (name in campaign.start_values or name in campaign.parameters):
            problems.append(f"{where}: also fixed or sampled by the campaign; tune it or fix it")
            continue
        variable = _variable(name, entry)
        if isinstance(variable, str):
            problems.append(f"{where}: {variable}")
        else:
            found.append(variable)
    return found


def _variable(name: str, entry) -> Variable | str:
    """The Variable of a [variables] entry, or its problem.

    Parameters
    ----------
    name : the variable, "controller.NAME"
    entry : its table
    """
    usage = "must be {range = [low, high]} (log = true optional) or {choices = [...]}"
    if not isinstance(entry, dict) or not entry:
        return f"{usage}, not {brief(entry)}"
    if set(entry) <= {"range", "log"} and "range" in entry:
        pair, log = entry["range"], entry.get("log", False)
        if not (isinstance(pair, list) and len(pair) == 2 and all(map(finite_number, pair))
                and pair[0] < pair[1]) or not isinstance(log, bool) or (log and pair[0] <= 0):
            return f"range = [low, high] with finite low < high (low > 0 with log), not " \
                   f"{brief(entry)}"
        return Variable(name, float(pair[0]), float(pair[1]), log)
    if set(entry) == {"choices"}:
        choices = entry["choices"]
        if not (isinstance(choices, list) and choices and all(map(finite_number, choices))
                and len(set(choices)) == len(choices)):
            return f"choices must be a list of distinct numbers, not {brief(choices)}"
        return Variable(name, choices=tuple(choices))
    return f"{usage}, not {brief(entry)}"


def _bounds_problem(entry) -> str | None:
    """The problem of a constraint's bounds table, or None.

    Parameters
    ----------
    entry : the table
    """
    if not isinstance(entry, dict) or not entry or set(entry) - {"max", "min"} \
            or not all(map(finite_number, entry.values())):
        return f"must be a table such as {{max = 1e-5}} (max, min: finite numbers), not {brief(entry)}"
    return None


def _whole(x, low: int, high: int) -> bool:
    """Whether `x` is a whole number (not a bool) in [low, high].

    Parameters
    ----------
    x : the value
    low, high : the bounds
    """
    return isinstance(x, int) and not isinstance(x, bool) and low <= x <= high


"""`tune`: from a tuning spec to its results folder.

The search (optimiser.search) evaluates each candidate as the training
campaign (the spec's seed) with the candidate's values fixed; every
candidate's statistics go to trials.csv as it finishes. Only after the
search, the held-out campaign (holdout.seed, plants the optimiser never
saw) runs twice, once with the paper's design and once with the best
candidate's, and only its numbers are reported (report).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from .. import campaign as campaigns
from ..campaign.results import ENVELOPE, RUNS
from ..cosim import CoSimulationError
from ..study.outputs import OutputFiles
from .objective import objective_value, statistics, violation
from .optimiser import Trial, best, search
from .report import DESIGNS, HOLDOUT, TRIALS, read_trials, trial_appender, write_report
from .spec import TuneSpec, load_tune_spec

__all__ = ["STAMP", "TuneResult", "tune"]

STAMP = "tuned_design.json"
"""The file of a held-out campaign's folder that records its design, seed
and runs (a resumed tune completes that campaign only if they are the same)."""


@dataclass
class TuneResult:
    """What a tune found: `trials` (every candidate, in the search's order),
    `best` (the Trial of the smallest objective), `holdout` (design name in
    report.DESIGNS -> its held-out statistics), `evaluated` (the candidates
    run by this call, not read back from trials.csv) and `out` (the folder)."""

    trials: list
    best: Trial
    holdout: dict
    evaluated: int
    out: Path


def tune(spec: TuneSpec | Path | str, trials: int | None = None, runs: int | None = None,
         holdout_runs: int | None = None, workers: int | None = None,
         scheduler: str | None = None, out: Path | str = "tune", resume: bool = False,
         progress: Callable[[int, int, int], None] | None = None,
         models: Path | str = "models",
         run_campaign: Callable = campaigns.campaign) -> TuneResult:
    """Tune the controller's design on the training campaign, then judge
    the best one and the paper's on the held-out campaign.

    Ctrl-C (KeyboardInterrupt) keeps every finished candidate in
    out/trials.csv; `resume` replays the same search from there. The
    folder is locked (out/trials.csv.lock) until the report is written.

    Parameters
    ----------
    spec : the TuneSpec or the path of its TOML file
    trials : the most candidate campaigns (default the spec's)
    runs : the training campaign's runs (default the spec's campaign's)
    holdout_runs : the held-out campaign's runs (default the spec's)
    workers, scheduler : as campaign.campaign's (parallel runs; Dask)
    out : the results folder (trials.csv, holdout/, the report)
    resume : continue the tune in `out` (trials.csv, held-out campaigns)
    progress : progress(done, infeasible, total) after every candidate
    models : the FMU folder
    run_campaign : the campaign runner, campaign.campaign's signature (a
        test gives one of its own)

    Returns
    -------
    the TuneResult

    Raises
    ------
    TuneSpecError, SpecError, CoSimulationError
        (one line) for a bad spec, a trials.csv of another tune, or a
        results folder that exists without `resume`
    OutputError
        for a results folder in use or that cannot be written
    """
    spec = spec if isinstance(spec, TuneSpec) else load_tune_spec(spec)
    out = Path(out)
    budget = trials or spec.trials
    training = replace(spec.campaign, runs=runs or spec.campaign.runs)
    holdout = spec.holdout(holdout_runs)
    out.mkdir(parents=True, exist_ok=True)
    names = [v.name for v in spec.variables]
    with OutputFiles(out / TRIALS, ()):
        if (out / TRIALS).exists() and not resume:
            raise CoSimulationError(f"{out / TRIALS} exists: use --resume to continue that tune, "
                                    f"or another --out")
        cache = read_trials(out / TRIALS, names, training) if resume else {}
        append = trial_appender(out / TRIALS, names, training)
        new = []

        def evaluate(values: dict) -> Trial:
            """The training campaign of a candidate's `values`, as a Trial.

            Parameters
            ----------
            values : variable -> value
            """
            rows = run_campaign(_with(training, values), None, workers, scheduler, None,
                                False, None, models)
            stats = statistics(rows)
            return Trial(values=values, stats=stats, objective=objective_value(
                stats, spec.objective, spec.constraints),
                feasible=violation(stats, spec.constraints) == 0)

        def done(trial: Trial) -> None:
            """Write down a newly evaluated Trial and move the progress.

            Parameters
            ----------
            trial : the Trial
            """
            append(trial)
            new.append(trial)
            if progress:
                progress(min(len(cache), budget),
                         sum(not t["feasible"] for t in cache.values()), budget)

        found = search(spec.variables, evaluate, budget, spec.seed, spec.popsize, cache, done)
        chosen = best(found)
        results = {}
        for design, values in zip(DESIGNS, ({}, chosen["values"])):
            folder = out / HOLDOUT / design
            again = _same_design(folder, values, holdout)
            rows = run_campaign(_with(holdout, values), None, workers, scheduler, folder, again,
                                None, models)
            folder.mkdir(parents=True, exist_ok=True)
            (folder / STAMP).write_text(json.dumps(_stamp(values, holdout)) + "\n")
            results[design] = statistics(rows)
        write_report(out, spec, training, found, chosen, results, holdout)
    return TuneResult(found, chosen, results, len(new), out)


def _stamp(values: dict, holdout: campaigns.Spec) -> dict:
    """What a held-out campaign's folder records of what it ran (STAMP).

    Parameters
    ----------
    values : the design's values
    holdout : the held-out campaign
    """
    return {"values": values, "seed": holdout.seed, "runs": holdout.runs}


def _same_design(folder: Path, values: dict, holdout: campaigns.Spec) -> bool:
    """Whether the held-out campaign in `folder` is of this design, seed
    and runs (its STAMP says so, and it has rows): then it is completed
    (resumed); else its rows, another design's, are removed and it runs anew.

    Parameters
    ----------
    folder : the held-out campaign's folder
    values : the design's values
    holdout : the held-out campaign
    """
    stamp = folder / STAMP
    try:
        same = json.loads(stamp.read_text()) == _stamp(values, holdout)
    except (OSError, ValueError):
        same = False
    if not same:
        for name in (RUNS, ENVELOPE):
            (folder / name).unlink(missing_ok=True)
    return same and (folder / RUNS).exists()


def _with(campaign: campaigns.Spec, values: dict) -> campaigns.Spec:
    """The campaign `campaign` with the design's `values` fixed in every run.

    Parameters
    ----------
    campaign : the campaign Spec
    values : "controller.NAME" -> value
    """
    return replace(campaign, start_values={**campaign.start_values, **values})


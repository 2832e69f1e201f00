"""`tune`: from a tuning spec to its results folder.

The search (optimiser.search) evaluates each candidate as the training
campaign (the spec's seed) with the candidate's values fixed; every
candidate's statistics go to trials.csv as it finishes. Only after the
search, the held-out campaign (holdout.seed, plants the optimiser never
saw) runs twice, once with the paper's design and once with the best
candidate's, and only its numbers are reported (report).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from .. import campaign as campaigns
from ..cosim import CoSimulationError
from ..study.outputs import OutputFiles
from .objective import objective_value, statistics, violation
from .optimiser import Trial, best, search
from .report import DESIGNS, HOLDOUT, TRIALS, read_trials, trial_appender, write_report
from .spec import TuneSpec, load_tune_spec

__all__ = ["TuneResult", "tune"]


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
    out/trials.csv; `resume` replays the same search from there.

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
        rows = run_campaign(_with(holdout, values), None, workers, scheduler, folder,
                            resume and (folder / campaigns.results.RUNS).exists(), None, models)
        results[design] = statistics(rows)
    write_report(out, spec, training, found, chosen, results, holdout)
    return TuneResult(found, chosen, results, len(new), out)


def _with(campaign: campaigns.Spec, values: dict) -> campaigns.Spec:
    """The campaign `campaign` with the design's `values` fixed in every run.

    Parameters
    ----------
    campaign : the campaign Spec
    values : "controller.NAME" -> value
    """
    return replace(campaign, start_values={**campaign.start_values, **values})


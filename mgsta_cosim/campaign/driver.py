"""`campaign`: a campaign from its spec to its results folder: the closed
loop's robustness campaign, or one over any SSP system with its own metrics."""
from __future__ import annotations

import contextlib
import math
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..cosim import CoSimulationError, open_ssp, write_csv, write_ssp
from ..cosim.instance import flat_variables, read_description, value_type
from ..design.certificate import case_from_values, certify as certify_case, verdict
from ..study import build_models, default_fmus, implementations, plots, run, system
from ..study.outputs import OutputError, OutputFiles
from .events import run_events
from .region import REGION
from .results import (ENVELOPE, FIGURES, RUNS, RUNS_PARQUET, SUMMARY, SYSTEM_STATUSES, Table,
                      passes, summary_text, worst_run, write_figures, write_histograms,
                      write_runs_parquet)
from .runner import (COMPLETED, Closed, Job, RunResult, dask_runs, default_workers, helper_pool,
                     local_runs)
from .sampling import grid_size, run_seed, unit_points
from .spec import (MAX_RUNS, METRICS, Spec, SpecError, check_against, check_columns, distributions,
                   load_spec)
from ..study.settings import brief
from ..study.verdict import CONVERGED, DIVERGED

__all__ = ["campaign", "sampled_values", "WORST"]

BAD = ("failed", DIVERGED)
"""The statuses the progress counts as failures."""
WORST = "worst"
"""The folder (in the results folder) of the worst run re-run in full."""


def sampled_values(spec: Spec, nominal: dict, runs: int | None = None) -> list[dict]:
    """The start values ("instance.variable" -> value) of every run of
    `spec` (run id = list index), sampled with spec.method and spec.seed.

    Parameters
    ----------
    spec : the Spec
    nominal : the scenario's values (the centres of the `percent` parameters)
    runs : the number of runs (default spec.runs; for method "grid" at most
        the grid's size, default all of it)

    Raises
    ------
    SpecError
        (one line per problem)
    """
    dists = distributions(spec, nominal)
    count = runs or spec.runs
    if spec.method == "grid":
        count = min(runs or grid_size(dists), grid_size(dists))
    if count > MAX_RUNS:
        what = f"the grid has {brief(count)} points" if count != (runs or spec.runs) \
            else f"{brief(count)} runs"
        raise SpecError(f"{what}, more than the most a campaign runs ({MAX_RUNS:.0e}): "
                        f"fewer runs or levels")
    points = unit_points(spec.method, dists, count, spec.seed)
    return [{d.name: _plain(d.value(u)) for d, u in zip(dists, point)} for point in points]


def campaign(spec: Spec | Path | str, runs: int | None = None, workers: int | None = None,
             scheduler: str | None = None, out: Path | str | None = None, resume: bool = False,
             progress: Callable[[int, int, int], None] | None = None,
             models: Path | str = "models", certify: bool = False,
             parquet: bool = False) -> list[dict]:
    """Run a campaign.

    A run that fails or diverges is a row, never an exception; Ctrl-C
    (KeyboardInterrupt) keeps every finished row in out/runs.csv. The
    folder is locked (out/runs.csv.lock, as `run` does) while the campaign
    writes there.

    Parameters
    ----------
    spec : the campaign, a Spec or the path of its TOML file
    runs : the number of runs (default the spec's, at most MAX_RUNS)
    workers : parallel runs (default: the cores; at most one per run)
    scheduler : None (local processes), "local-dask" (a Dask LocalCluster
        started here) or the address of a Dask scheduler (tcp://host:port)
    out : the results folder (None: write nothing, return the table only)
    resume : skip the run ids already in out/runs.csv (which must hold the
        same sampled values)
    progress : progress(done, failed, total), called after every run
        (failed: runs that failed or diverged)
    models : the FMU folder (built there if missing or stale; for a
        campaign over a system, if the system's file is in it)
    certify : add each plant's Theorem-1 certificate (the (eq:FeasibCond)
        margin) and verdict (certified / not certified / falsified) as the
        columns `certificate` and `verdict` (design.certificate)
    parquet : also write runs.csv's table as out/runs.parquet at the end
        (results.write_runs_parquet; needs pyarrow)

    Returns
    -------
    the table: one dict per run, sorted by id, with the columns of runs.csv
    (id, seed, each sampled value, the metrics of spec.METRICS, pass,
    status, with `certify` certificate and verdict, message; a campaign
    over a system: its own metrics, status COMPLETED or failed)

    Raises
    ------
    SpecError, CoSimulationError
        (one line each) for a bad spec, a bad runs.csv to resume or a
        scheduler out of reach
    OutputError
        for a results folder in use, in the way, holding symbolic links, or
        that cannot be written
    """
    spec = spec if isinstance(spec, Spec) else load_spec(spec)
    if spec.system is not None:
        if certify:
            raise SpecError(f"{spec.system}: --certify is for the closed loop's campaigns "
                            f"(Theorem 1), not one over a system")
        if Path(spec.system).resolve().parent == Path(models).resolve():
            build_models(Path(models), force=False, log=lambda *_: None)  # e.g. ClosedLoop.ssp
        with open_ssp(spec.system) as read:
            return _system_campaign(spec, read, runs, workers, scheduler, out, resume, progress,
                                    parquet)
    if certify and (spec.events is not None or spec.event_tables):
        raise SpecError("--certify: the certificate (Theorem 1) is of the plant's fixed "
                        "values, it does not cover timed events (run it without events)")
    build_models(Path(models), force=False, log=lambda *_: None)
    spec = replace(spec, fmus=spec.fmus or ("native" if spec.fmi == 3
                                            else default_fmus(Path(models))))
    chosen = implementations(spec.fmus, spec.controller, spec.plant, spec.fmi)
    loop = system(Path(models), chosen["controller"], chosen["robot"], chosen["reference"])
    values = sampled_values(spec, {**loop.parameter_sets[spec.scenario], **spec.start_values}, runs)
    check_against(spec, loop)
    names = list(spec.sampled)
    with _results_folder(out, names, parquet, certify=certify) as table:
        base = {**loop.parameter_sets[spec.scenario], **spec.start_values} if certify else None
        return _run(spec, loop, values, names, table, resume, workers, scheduler,
                    progress, Path(models), base)


def _system_campaign(spec: Spec, system, runs: int | None, workers: int | None,
                     scheduler: str | None, out, resume: bool, progress,
                     parquet: bool = False) -> list[dict]:
    """`campaign` over spec.system.

    Parameters
    ----------
    spec : the Spec of a campaign over a system
    system : its System, read
    runs, workers, scheduler, out, resume, progress, parquet : `campaign`'s

    Raises
    ------
    SpecError, CoSimulationError, OutputError
        as `campaign`
    """
    if spec.variant is not None and spec.variant not in system.parameter_sets:
        raise SpecError(f"variant: {spec.system} has no variant '{spec.variant}' (it has: "
                        f"{', '.join(system.parameter_sets) or 'none'})")
    if spec.stop_time is None and system.stop_time is None:
        raise SpecError(f"stop_time: needed, {spec.system} has no DefaultExperiment stop time")
    stop = system.stop_time if spec.stop_time is None else spec.stop_time
    if spec.step > stop:
        raise SpecError(f"step: {spec.step:g} s is longer than stop_time {stop:g} s")
    spec = replace(spec, stop_time=stop)
    chosen = spec.variant or next(iter(system.parameter_sets), None)
    nominal = {**_start_values(system), **system.parameter_sets.get(chosen, {}), **spec.start_values}
    values = sampled_values(spec, nominal, runs)
    check_against(spec, system)
    check_columns(spec, system)
    names = list(spec.sampled)
    with _results_folder(out, names, parquet, metrics=spec.metrics,
                         statuses=SYSTEM_STATUSES) as table:
        return _run(spec, system, values, names, table, resume, workers, scheduler,
                    progress, None)


@contextlib.contextmanager
def _results_folder(out, names: list[str], parquet: bool, **kinds):
    """The results folder of a campaign, checked and locked, and its Table
    (None, and nothing written, if `out` is None); a write that fails is an
    OutputError saying the finished runs are kept.

    Parameters
    ----------
    out : the results folder, or None
    names : the sampled columns
    parquet : also runs.parquet
    kinds : Table's keywords (certify, or a system's metrics and statuses)
    """
    if out is None:
        yield None
        return
    extra = (RUNS_PARQUET,) if parquet else ()
    with OutputFiles(Path(out) / RUNS, (ENVELOPE, SUMMARY, *FIGURES, REGION, *extra)):
        table = Table(Path(out), names, parquet=parquet, **kinds)
        table.check_links(WORST)
        try:
            yield table
        except OSError as exc:
            raise OutputError(f"cannot write in {out}: {exc.strerror or exc}; the finished runs "
                              f"are kept (--resume completes the campaign)") from None


def _start_values(system) -> dict:
    """"instance.variable" -> the FMU's start value of every Real variable of
    `system` that has one: the nominal of a `percent` parameter that no
    variant sets."""
    found = {}
    for comp in system.components:
        for var in flat_variables(read_description(comp.fmu)):
            if value_type(var) == "Real" and var.start is not None:
                try:
                    found[f"{comp.name}.{var.name}"] = float(var.start)
                except ValueError:
                    continue
    return found


def _run(spec: Spec, loop, values: list[dict], names: list[str], table: Table | None,
         resume: bool, workers: int | None, scheduler: str | None, progress, models: Path,
         base: dict | None = None):
    """The body of `campaign`, with the results folder's lock held.

    Parameters
    ----------
    spec : the Spec
    loop : its System, the closed loop
    values : the sampled start values of every run (run id = list index)
    names : the sampled columns (parameters, then the events' fields)
    table : the results folder's Table, None: write nothing
    resume, workers, scheduler, progress : `campaign`'s
    models : the FMU folder
    base : the scenario's and the spec's fixed values, to certify each plant
        (None: no certificate)
    """
    done, envelope = _previous(table, values, resume, spec.system is None)
    jobs = [_job(spec, i, v) for i, v in enumerate(values) if i not in done]
    if spec.system is None and -1 not in envelope:
        jobs.insert(0, _job(spec, -1, {}))
    workers = max(1, min(workers or default_workers(), len(jobs)))  # no idle processes
    results = _results(_closed(loop, spec.system), jobs, workers, scheduler)
    failed = sum(r["status"] in BAD for r in done.values())
    with contextlib.closing(results), _synced(table):
        for result in results:
            if result.status == "interrupted":
                continue
            if result.run_id < 0:
                envelope[-1] = result.s_norm
                if table:
                    table.append_envelope(-1, result.s_norm)
                continue
            row = _row(spec, result, values[result.run_id], names, base)
            done[row["id"]] = row
            envelope[row["id"]] = result.s_norm
            failed += row["status"] in BAD
            if table:
                table.append(row, result.s_norm)
            if progress:
                progress(len(done), failed, len(values))
    rows = [done[i] for i in sorted(done)]
    if table and spec.system is not None:
        table.rewrite(rows)
        if table.parquet:
            write_runs_parquet(table.out / RUNS_PARQUET, table.header, rows)
        (table.out / SUMMARY).write_text(summary_text(
            rows, names, spec.criteria, list(spec.metrics),
            spec.condition.text if spec.condition else None))
        with np.errstate(all="ignore"):
            write_histograms(table.out, rows, list(spec.metrics))
    elif table:
        table.check_links(WORST)
        _write_results(table, rows, envelope, spec, models)
    return rows


@contextlib.contextmanager
def _synced(table: Table | None):
    """The rows appended to `table` in this block on the disk when it ends,
    however it ends (Table.sync; nothing for None).

    Parameters
    ----------
    table : the results folder's Table, None: none
    """
    try:
        yield
    finally:
        if table:
            table.sync()


def _plain(value):
    """A NumPy scalar as the Python number it holds."""
    return value.item() if hasattr(value, "item") else value


def _job(spec: Spec, run_id: int, values: dict) -> Job:
    """The Job of a run: its sampled parameters on top of the spec's fixed
    start values, its events with their sampled fields.

    Parameters
    ----------
    spec : the Spec
    run_id : the run's id
    values : its sampled values (column -> value)
    """
    start = {**spec.start_values, **{k: v for k, v in values.items() if k in spec.parameters}}
    events = _events(spec, values)
    if spec.system is not None:
        return Job(run_id, start, spec.variant, spec.stop_time, spec.step,
                   tuple((name, e.text) for name, e in spec.metrics.items()), spec.algorithm,
                   events)
    return Job(run_id, start, spec.scenario, spec.stop_time, spec.step, events=events)


def _events(spec: Spec, values: dict):
    """The Events of a run of `spec` with the sampled values `values` (None: none).

    Parameters
    ----------
    spec : the Spec
    values : the run's sampled values (column -> value; {}: the nominal run's)
    """
    return run_events(spec.events, spec.event_tables, values, spec.source)


def _closed(loop, archive: Path | None = None) -> Closed:
    """The System `loop` as SSP bytes to ship to the workers.

    Parameters
    ----------
    loop : the System
    archive : the SSP file it was read from, shipped as it is (None, or a
        folder: `loop` written as an archive)
    """
    if archive is not None and archive.is_file():
        return Closed(archive.read_bytes())
    with tempfile.TemporaryDirectory(prefix="mgsta-campaign-") as folder:
        return Closed(write_ssp(loop, Path(folder) / "closed_loop.ssp").read_bytes())


def _results(closed: Closed, jobs: list[Job], workers: int, scheduler: str | None):
    """The RunResults of `jobs` as they finish, on local processes or Dask.

    Parameters
    ----------
    closed : the closed loop
    jobs : the runs
    workers : parallel runs
    scheduler : None (local processes), else `dask_runs`'
    """
    if scheduler is None:
        return local_runs(closed, jobs, workers)
    return dask_runs(closed, jobs, scheduler, workers)


def _previous(table: Table | None, values: list[dict], resume: bool, sampled: bool = True):
    """The rows (by id) and envelope samples already in `table` if
    `resume`: a run is done only if all its records are there (its row,
    and its envelope sample unless it failed or `sampled` is False); the
    files are rewritten to hold just those.

    Parameters
    ----------
    table : the results folder's Table, None: none
    values : the sampled start values of every run
    resume : whether to complete the runs there
    sampled : whether a run that ran has an envelope sample (False: a
        campaign over a system)

    Raises
    ------
    CoSimulationError
        if its runs.csv is there without `resume`, is not a table of this
        campaign, or holds other sampled values than `values`
    """
    if table is None:
        return {}, {}
    if not resume:
        if table.runs.exists():
            raise CoSimulationError(f"{table.runs} exists: use --resume to complete it, "
                                    f"or another --out")
        table.envelope.unlink(missing_ok=True)
        return {}, {}
    rows, envelope = table.rows(len(values))
    for i, row in rows.items():
        for name, value in values[i].items():
            if row[name] != value:
                raise CoSimulationError(f"{table.runs}: run {i} has {name} = {row[name]!r}, "
                                        f"this spec samples {value!r} (another spec, seed or "
                                        f"--runs?); use another --out")
    rows = {i: row for i, row in rows.items()
            if i in envelope or row["status"] == "failed" or not sampled}
    envelope = {i: s for i, s in envelope.items() if i in rows or i == -1}
    table.keep(rows, envelope)
    return rows, envelope


def _row(spec: Spec, result: RunResult, values: dict, names: list[str],
         base: dict | None = None) -> dict:
    """The runs.csv row of a run.

    Parameters
    ----------
    spec : the Spec
    result : the run's RunResult
    values : its sampled values
    names : the sampled columns (parameters, then the events' fields)
    base : the fixed values under `values`, to certify the plant (None: no certificate)
    """
    row = {"id": result.run_id, "seed": run_seed(spec.seed, result.run_id)}
    row.update({name: values[name] for name in names})
    if spec.system is not None:
        found = {name: float(result.metrics.get(name, math.nan)) for name in spec.metrics}
        ok = result.status == COMPLETED and passes(found, spec.criteria) \
            and (spec.condition is None or bool(spec.condition.value(found)))
        return {**row, **found, "pass": ok, "status": result.status, "message": result.message}
    row.update({name: float(result.metrics[name]) for name in METRICS})
    row.update({"pass": result.status == CONVERGED and passes(result.metrics, spec.criteria),
                "status": result.status, "message": result.message})
    if base is not None:
        cert = certify_case(case_from_values({**base, **values}))
        row.update({"certificate": cert.margin, "verdict": verdict(cert, result.status)})
    return row


def _write_results(table: Table, rows: list[dict], envelope: dict, spec: Spec, models: Path) -> None:
    """Rewrite runs.csv sorted, write summary.txt, the figures and worst/
    (a diverged run's infinities are numbers here, not warnings).

    Parameters
    ----------
    table : the results folder's Table
    rows : the campaign table
    envelope : run id -> ||s|| samples
    spec : the Spec
    models : the FMU folder (of the worst run's re-run)
    """
    with np.errstate(all="ignore"):
        _write_all(table, rows, envelope, spec, models)


def _write_all(table: Table, rows: list[dict], envelope: dict, spec: Spec, models: Path) -> None:
    """The body of _write_results: the worst run is re-run and drawn in a
    process of its own (runner.helper_pool) while this one draws the
    campaign's figures.

    Parameters
    ----------
    table, rows, envelope, spec, models : _write_results'
    """
    names = list(spec.sampled)
    table.rewrite(rows)
    if table.parquet:
        write_runs_parquet(table.out / RUNS_PARQUET, table.header, rows)
    (table.out / SUMMARY).write_text(summary_text(rows, names, spec.criteria))
    worst = worst_run(rows)
    with contextlib.ExitStack() as stack:
        pending = None
        if worst is not None:
            folder = table.out / WORST
            folder.mkdir(exist_ok=True)
            pool = stack.enter_context(helper_pool())
            pending = pool.submit(_write_worst, models, spec,
                                  {name: worst[name] for name in names}, folder)
        write_figures(table.out, rows, envelope, names)
        if pending is not None:
            pending.result()


def _write_worst(models: Path, spec: Spec, values: dict, folder: Path) -> None:
    """Re-run the worst run in full: its CSV and figures into `folder`.

    Parameters
    ----------
    models : the FMU folder
    spec : the Spec
    values : the worst run's sampled values (column -> value)
    folder : the WORST folder
    """
    chosen = implementations(spec.fmus, spec.controller, spec.plant, spec.fmi)
    with np.errstate(all="ignore"):
        again = run(models, spec.scenario, spec.stop_time, spec.step,
                    {**spec.start_values, **{name: values[name] for name in spec.parameters}},
                    controller=chosen["controller"], plant=chosen["robot"],
                    fmus=chosen["reference"], events=_events(spec, values))
        write_csv(again.data, folder / f"{WORST}.csv")
        if len(again.data) > 1:
            plots.figures({WORST: again.data}, folder, WORST,
                          title=f"worst run of the campaign, scenario: {spec.scenario}")

"""`mgsta-cosim run`: the paper's robot study, CSV + figures + summary."""
from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from .. import cosim, study
from ..cosim import CoSimulationError
from ..study.options import FMI_VERSIONS, IMPLEMENTATIONS, SCENARIO_NAMES
from ..study.outputs import OutputFiles
from ..study.settings import DEFAULTS, SETTINGS
from .argtypes import assignment, recorded_name, setting_type
from .common import (add_engine_options, add_format_option, add_results_option, engine_settings,
                     exit_code, pacing_text, result_names, stage_results, stopped_after_run)
from .progress import step_progress

__all__ = ["cmd_run", "register", "CONFIGURABLE", "DIVERGED_EXIT"]

DIVERGED_EXIT = 3
"""The exit code of a run that reached its stop time and diverged (its
files are written as for any other verdict, which exits 0)."""
CONFIGURABLE = ("scenario", "stop_time", "step")
"""Options with a default that a --config file can set too: their parsed
value is None when not given (run_config.resolve applies settings.DEFAULTS)."""


def cmd_run(args) -> int:
    """`run` with parsed `args`: CSV, record, figures and summary into
    --out; the exit code."""
    started, clock = datetime.now(timezone.utc), time.perf_counter()
    settings = _settings(args)   # a bad run file or gains file: one line, nothing written
    name = settings.name
    figures = study.plots.figure_names(name, args.format)
    csv = Path(args.out) / f"{name}.csv"
    results = result_names(csv, args.results)
    others = [file for fmt, file in results.items() if fmt != "csv"]
    pacing: list[dict] = []
    engine = engine_settings(args, pacing.append)   # a bad events file: one line, nothing written
    files = OutputFiles(csv, [*others, f"{name}.json", *figures, f"{name}_summary.txt"],
                        csv_kept="csv" in results)
    with files:  # checked and locked before anything is built or loaded
        return _run_study(args, settings, files, (started, clock), results, (engine, pacing))


def _after(header: list[str], progress):
    """`progress`, printing `header` first at its first call: once the run
    is initialized (its start values taken), so that a run refused before
    (a bad --set) prints only its error.

    Parameters
    ----------
    header : the lines, emptied once printed
    progress : a progress(k, n) callback
    """
    def update(k: int, n: int):
        """Print the header if not yet printed, then report step k.

        Parameters
        ----------
        k : the step done
        n : the run's steps
        """
        if header:
            print("\n".join(header), flush=True)
            header.clear()
        progress(k, n)
    return update


def _settings(args) -> study.run_config.RunSettings:
    """The RunSettings of parsed `args`: the command line over --config's
    file over the defaults (settings.DEFAULTS)."""
    run_config = study.run_config
    config = run_config.load_config(args.config) if args.config is not None else None
    given = {key: getattr(args, key) for key in SETTINGS}
    return run_config.resolve(given, args.set or [], config)


def _run_study(args, settings: study.run_config.RunSettings, files: OutputFiles, start,
               results: dict[str, str], engine: tuple[dict, list]) -> int:
    """`run` of `settings` into `files`.

    The CSV and record are moved into place as soon as the last row is
    written, the MAT and Parquet files once written from the table read back,
    the figures and summary once made (an interruption or MemoryError after
    the CSV is in place keeps the CSV and record, see _not_drawn); a run that
    stopped early moves its rows (in every format) and record in; one that
    stopped before its first row leaves the output folder as it was. Without
    csv among the formats nothing is moved in before the table is read back.

    Parameters
    ----------
    args : the parsed args
    settings : the RunSettings
    files : the OutputFiles, checked and locked
    start : when the run began: (UTC datetime, perf_counter s)
    results : format -> file name of the chosen result formats
    engine : (the RunOptions fields of the engine's options, the list the
        pacing report is appended to)
    """
    cosim.validate.check_span(0.0, settings.stop_time, settings.step)  # before building
    problem = study.runner.sampling_problem(settings.scenario, settings.start_values(),
                                            settings.step)
    if problem:
        raise CoSimulationError(problem)
    if settings.fmi == 3:   # a pythonfmu FMU chosen with it: refused before building
        study.implementations(settings.fmus or "native", settings.controller, settings.plant, 3)
    study.build_models(args.models, force=False)
    fmus = settings.fmus or ("native" if settings.fmi == 3 else study.default_fmus(args.models))
    chosen = study.implementations(fmus, settings.controller, settings.plant, settings.fmi)
    record = None
    if args.record:
        loop = study.system(args.models, chosen["controller"], chosen["robot"],
                            chosen["reference"])
        problems = study.runner.record_problems(loop, args.record)
        if problems:   # before anything is loaded or printed
            raise CoSimulationError("\n".join(problems))
        record = study.runner.recorded(args.record)
    title = study.provenance.describe(settings.scenario, settings.used(), settings.step)
    header = [f"run: {title}", *(f"{instance}: {choice} ({study.FMU_FILES[instance][choice]})"
                                 for instance, choice in chosen.items())]
    json_name = f"{settings.name}.json"
    used = study.provenance.fmus_used(args.models, chosen)
    data_files = set(results.values())

    def run_record(error, judged, values, rows):
        """The run record (study.provenance.run_record) of the run so far.

        Parameters
        ----------
        error : the error the run stopped with, or None
        judged : the run's Verdict, or None if it was not judged
        values : the summary (metrics.summary's), or None
        rows : the rows written
        """
        return study.provenance.run_record(
            settings, args.argv, used, *study.provenance.run_status(error, judged), values,
            rows, start[0], time.perf_counter() - start[1], engine=_engine_record(
                engine, settings))

    kept = []  # the CSV and record of a complete run, once in place

    def keep(rows: int) -> Path | None:
        if "csv" not in results:
            return None   # the stream stays staged: the other formats are made from it
        recorded = _recorded(files, json_name, run_record(None, None, None, rows))
        _print_written(files.commit([files.csv.name, *recorded]), data_files, f"({rows} rows)")
        kept.extend([files.csv.name, *recorded])
        return files.csv

    try:
        result = study.run(args.models, settings.scenario, settings.stop_time, settings.step,
                           settings.start_values(), controller=chosen["controller"],
                           progress=_after(header, step_progress()), output_file=files.staged_csv,
                           plant=chosen["robot"], fmus=chosen["reference"], on_complete=keep,
                           record=record,
                           **engine[0])
        if result.error and len(result.data) == 0:
            raise CoSimulationError(result.error)
        rows = f"({len(result.data)} rows)"
        if result.error:
            error = files.public(result.error)
            written = [files.csv.name, *_staged_results(result.data, files, results),
                       *_recorded(files, json_name,
                                  run_record(error, None, None, len(result.data)))]
            _print_written(files.commit(written), data_files, rows)
            print(f"error: the run stopped early: {error}", file=sys.stderr)
            return exit_code(result.failure)
        judged = study.metrics.run_verdict(result.data)
        if judged.status != study.verdict.CONVERGED:
            print(f"warning: the run's verdict is {judged.status}: {judged.reason}", file=sys.stderr)
        values = study.metrics.summary(result.data, result.wall_time, result.events)
        written = [files.csv.name]
        try:
            written += stage_results(result.data, files, results)
            if kept:   # the CSV is in place: the other formats join it now
                _print_written(files.commit(written[1:]), data_files, rows)
                kept.extend(written[1:])
            study.provenance.write_record(files.staged(json_name),
                                          run_record(None, judged, values, len(result.data)))
            if json_name in kept:    # the verdict in place before the figures are drawn
                files.commit([json_name])
            table = _figures_and_summary(result, values, judged, files, settings.name, title,
                                         args.format, engine[1])
        except OSError as exc:
            late = [name for name in (*written, json_name)  # no hook: an FMU ended the run
                    if name not in kept and files.staged(name).exists()]
            _print_written(files.commit(late), data_files, rows)
            where = (files.final(exc.filename) if exc.filename
                     else f"the figures and summary in {files.folder}")
            placed = "the CSV is" if "csv" in results else "the results written are"
            print(f"error: cannot write {where}: {exc.strerror or exc} "
                  f"({placed} in place, without figures and summary)", file=sys.stderr)
            return 1
    except (KeyboardInterrupt, MemoryError) as exc:
        if not kept:
            raise
        return _not_drawn(exc, files.folder, kept)
    _print_written([p for p in files.commit() if p.name not in kept], data_files, rows)
    print(table)
    return DIVERGED_EXIT if judged.status == study.verdict.DIVERGED else 0


def _not_drawn(exc: BaseException, folder: Path, kept: list[str]) -> int:
    """Say in one line that the run's files are in place but its figures and
    summary were not made.

    Parameters
    ----------
    exc : why: KeyboardInterrupt or MemoryError
    folder : the output folder
    kept : the names of the files in place in `folder`

    Returns
    -------
    the exit code (common.stopped_after_run)
    """
    why, code = stopped_after_run(exc)
    csv = folder / kept[0]
    print(f"error: {why} after the run: {', '.join(str(folder / n) for n in kept)} in place, "
          f"the figures and summary not made (draw the figures with `mgsta-cosim plot {csv}`)",
          file=sys.stderr)
    return code


def _recorded(files: OutputFiles, name: str, record: dict) -> list[str]:
    """Write `record` as the file `name` in the staging folder of `files`.

    Parameters
    ----------
    files : the OutputFiles
    name : the file's name
    record : the run record

    Returns
    -------
    [name], or [] with a warning line if it cannot be written (the partial CSV
    of a stopped run is kept all the same)
    """
    try:
        study.provenance.write_record(files.staged(name), record)
    except OSError as exc:
        print(f"warning: cannot write {files.folder / name}: {exc.strerror or exc}", file=sys.stderr)
        return []
    return [name]


def _print_written(paths: list[Path], data_files: set[str], rows: str) -> None:
    """Say which files were moved into place.

    Parameters
    ----------
    paths : the files moved into place
    data_files : the names of the result files (CSV, MAT, Parquet), said with their rows
    rows : "(N rows)"
    """
    for path in paths:
        print(f"wrote {path}" + (f" {rows}" if path.name in data_files else ""))


def _staged_results(data, files: OutputFiles, results: dict[str, str]) -> list[str]:
    """stage_results of a run that stopped early: the names written, none
    (with a warning line) if one cannot be written (its CSV is kept all the same).

    Parameters
    ----------
    data : the partial table
    files : the OutputFiles
    results : format -> file name
    """
    try:
        return stage_results(data, files, results)
    except OSError as exc:
        print(f"warning: cannot write {files.final(exc.filename or files.folder)}: "
              f"{exc.strerror or exc}", file=sys.stderr)
        return []


def _engine_record(engine: tuple[dict, list], settings) -> dict:
    """The run record's entries of the engine's options that were used: the
    events (each with the point it applied at), the rates, record_every, the
    real-time report.

    Parameters
    ----------
    engine : `_run_study`'s
    settings : the RunSettings (the step and stop time)
    """
    chosen, pacing = engine
    entries = {}
    if chosen["events"] is not None:
        n_steps = round(settings.stop_time / settings.step)
        entries["events"] = chosen["events"].record(0.0, settings.step, n_steps)
    if chosen["rates"]:
        entries["rates"] = dict(chosen["rates"])
    if chosen["record_every"] != 1:
        entries["record_every"] = chosen["record_every"]
    if pacing:
        entries["real_time"] = pacing[0]
    return entries


def _figures_and_summary(result: study.StudyRun, values: dict, judged, files: OutputFiles,
                         name: str, title: str, formats, pacing: list) -> str:
    """Write a finished run's figures and summary into the staging folder.

    Parameters
    ----------
    result : the finished StudyRun
    values : its summary (metrics.summary's)
    judged : its Verdict
    files : the OutputFiles, checked and locked
    name : the base name of the <name>_... files and the figures' label
    title : the figures' and the summary's title
    formats : the figures' file formats
    pacing : the real-time report, if the run was paced ([] if not)

    Returns
    -------
    the summary table
    """
    study.plots.figures({name: result.data}, files.staging, name, formats, title=title)
    table = study.metrics.format_summary(values, f"Summary: {title}", judged)
    if pacing:
        table += "\n" + pacing_text(pacing[0])
    files.staged(f"{name}_summary.txt").write_text(table + "\n")
    return table


def register(sub) -> argparse.ArgumentParser:
    """Add the `run` subcommand to subparsers `sub`; returns its parser."""
    r = sub.add_parser("run", help="co-simulate the paper's robot study",
                       description="co-simulate the paper's robot study: CSV, figures and "
                                   "summary into --out")
    r.add_argument("--scenario", choices=sorted(SCENARIO_NAMES), default=DEFAULTS["scenario"],
                   help="parameter set: paper, disturbed (with w(t)), matched or "
                        "matched-disturbed (the true plant as nominal) (default: paper)")
    r.add_argument("--stop-time", type=setting_type("stop_time"), default=DEFAULTS["stop_time"],
                   help=f"stop time, s (default: {DEFAULTS['stop_time']:g})")
    r.add_argument("--step", type=setting_type("step"), default=DEFAULTS["step"],
                   help=f"communication step, s (default: {DEFAULTS['step']:g})")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    add_format_option(r)
    r.add_argument("--models", type=Path, default=Path("models"),
                   help="FMU folder, built there if missing or built from other sources (default: models)")
    r.add_argument("--set", type=assignment, action="append", metavar="INSTANCE.VAR=VALUE",
                   help="set a start value, e.g. controller.k1=40 (instances: robot, controller, "
                        "reference); repeatable (default: the scenario's values)")
    r.add_argument("--record", nargs="+", type=recorded_name, metavar="INSTANCE.VAR",
                   help="variables to record, any the FMUs have (inputs, outputs, parameters, "
                        "locals), beside the columns the figures, summary and verdict read: "
                        "controller.s, controller.nu, robot.q, reference.qd (default: every "
                        "input and output)")
    add_results_option(r, what=" (.mat: MAT v5 with a name map, .parquet: needs pyarrow)")
    add_engine_options(r)
    r.add_argument("--fmus", choices=IMPLEMENTATIONS, default=None,
                   help="implementation of all three FMUs: native (C) or python (pythonfmu) "
                        "(default: native when the three native FMUs are built, else python)")
    r.add_argument("--controller", choices=IMPLEMENTATIONS, default=None,
                   help="MGSTA controller FMU: native or python (default: as --fmus)")
    r.add_argument("--plant", choices=IMPLEMENTATIONS, default=None,
                   help="robot plant FMU: native or python (default: as --fmus)")
    r.add_argument("--fmi", type=int, choices=FMI_VERSIONS, default=None,
                   help="FMI version of the FMUs: 2, or 3 for the native twins' FMI 3.0 builds "
                        "(models/*FMI3.fmu; not with python FMUs) (default: 2)")
    r.add_argument("--name", type=setting_type("name"), default=None,
                   help="base name of the output files NAME.csv, NAME.json (the run's record), "
                        "NAME_summary.txt and the figures NAME_*.png (default: the scenario)")
    r.add_argument("--config", type=Path, default=None, metavar="FILE.toml",
                   help="take the settings from a TOML run file (format: examples/k1_40.toml); "
                        "an option given on the command line wins over the file (default: none)")
    r.add_argument("--gains", type=Path, default=None, metavar="DESIGN.json",
                   help="set controller.k1 and k2 to the gains of the JSON of "
                        "`mgsta-cosim design robot --json`; --set wins over it "
                        "(default: none, the scenario's gains)")
    r.set_defaults(func=cmd_run, **dict.fromkeys(CONFIGURABLE))

    return r

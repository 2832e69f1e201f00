"""`mgsta-cosim run`: the paper's robot study, CSV + figures + summary."""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from .. import study
from ..argtypes import positive
from ..cosim import CoSimulationError
from ..cosim.validate import step_count
from ..outputs import OutputFiles
from ..study import metrics, plots
from .common import add_format_option, assignment, exit_code, step_progress

__all__ = ["cmd_run", "register"]


def cmd_run(args) -> int:
    """`run` with parsed `args`: CSV, figures and summary into --out; the exit code."""
    out = Path(args.out)
    files = OutputFiles(out / f"{args.scenario}.csv",
                        [*plots.figure_names(args.scenario, args.format), f"{args.scenario}_summary.txt"])
    with files:  # checked and locked before anything is built or loaded
        return _run_study(args, files)


def _run_study(args, files: OutputFiles) -> int:
    """`run` into `files` (checked and locked): the CSV, figures and summary
    are written in the staging folder and moved into place together; a run
    that stopped before its first row leaves the output folder as it was."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the run itself warns about the step
        n_steps = step_count(0.0, args.stop_time, args.step)
    study.build_models(args.models, force=False)
    start_values = dict(args.set or [])
    fmus = args.fmus or _default_fmus(args.models)
    chosen = study.implementations(fmus, args.controller, args.plant)
    for instance, choice in chosen.items():
        print(f"{instance}: {choice} ({study.FMU_FILES[instance][choice]})")
    result = study.run(args.models, args.scenario, args.stop_time, args.step, start_values,
                       controller=chosen["controller"], progress=step_progress(n_steps),
                       output_file=files.staged_csv, plant=chosen["robot"], fmus=fmus)
    if result.error and len(result.data) == 0:
        raise CoSimulationError(result.error)
    rows = f"({len(result.data)} rows)"
    if result.error:
        files.commit([files.csv.name])
        print(f"wrote {files.csv} {rows}")
        print(f"error: the run stopped early: {files.public(result.error)}", file=sys.stderr)
        return exit_code(result.failure)
    diverged = metrics.divergence(result.data)
    if diverged:
        print(f"warning: {diverged} (try a smaller --step)", file=sys.stderr)
    try:
        table = _figures_and_summary(result, files, args.format)
    except OSError as exc:
        files.commit([files.csv.name])
        print(f"wrote {files.csv} {rows}")
        where = files.final(exc.filename) if exc.filename else f"the figures and summary in {files.folder}"
        print(f"error: cannot write {where}: {exc.strerror or exc} "
              f"(the CSV is in place, without figures and summary)", file=sys.stderr)
        return 1
    for path in files.commit():
        print(f"wrote {path}" + (f" {rows}" if path == files.csv else ""))
    print(table)
    return 0


def _default_fmus(models: Path) -> str:
    """"native" when the native twins of all three FMUs are in folder
    `models`, else "python"."""
    native = [models / files["native"] for files in study.FMU_FILES.values()]
    return "native" if all(path.is_file() for path in native) else "python"


def _figures_and_summary(result: study.StudyRun, files: OutputFiles, formats) -> str:
    """Write the figures (in `formats`) and the summary of `result` (a
    finished StudyRun) into the staging folder of `files`; returns the summary table."""
    plots.figures({result.scenario: result.data}, files.staging, result.scenario, formats,
                  title=f"scenario: {result.scenario}")
    values = metrics.summary(result.data, result.wall_time)
    table = metrics.format_summary(values, f"Summary: scenario '{result.scenario}'")
    files.staged(f"{result.scenario}_summary.txt").write_text(table + "\n")
    return table



def register(sub) -> argparse.ArgumentParser:
    """Add the `run` subcommand to subparsers `sub`; returns its parser."""
    r = sub.add_parser("run", help="co-simulate the paper's robot study",
                       description="co-simulate the paper's robot study: CSV, figures and "
                                   "summary into --out")
    r.add_argument("--scenario", choices=sorted(study.SCENARIOS), default="paper",
                   help="parameter set: paper, disturbed (with w(t)), matched or "
                        "matched-disturbed (the true plant as nominal) (default: paper)")
    r.add_argument("--stop-time", type=positive, default=10.0, help="stop time, s (default: 10)")
    r.add_argument("--step", type=positive, default=1e-3,
                   help="communication step, s (default: 1e-3)")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    add_format_option(r)
    r.add_argument("--models", type=Path, default=Path("models"),
                   help="FMU folder, built there if missing (default: models)")
    r.add_argument("--set", type=assignment, action="append", metavar="INSTANCE.VAR=VALUE",
                   help="set a start value, e.g. controller.k1=40 (instances: robot, controller, "
                        "reference); repeatable (default: the scenario's values)")
    r.add_argument("--fmus", choices=study.IMPLEMENTATIONS, default=None,
                   help="implementation of all three FMUs: native (C) or python (pythonfmu) "
                        "(default: native when the three native FMUs are built, else python)")
    r.add_argument("--controller", choices=study.IMPLEMENTATIONS, default=None,
                   help="MGSTA controller FMU: native or python (default: as --fmus)")
    r.add_argument("--plant", choices=study.IMPLEMENTATIONS, default=None,
                   help="robot plant FMU: native or python (default: as --fmus)")
    r.set_defaults(func=cmd_run)

    return r

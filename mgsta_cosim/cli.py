"""Command line: `mgsta-cosim build | run | simulate | design` (see README)."""
from __future__ import annotations

import argparse
import signal
import sys
import threading
import warnings
from pathlib import Path

from . import campaign as campaigns
from . import study
from .argtypes import positive
from .campaign.progress import progress_bar
from .cosim import ALGORITHMS, CoSimulationError, Interrupted, simulate_system
from .cosim.instance import MAX_UNPACKED_SIZE
from .cosim.validate import step_count
from .cosim.values import parse_number
from .design.cli import register as register_design
from .fmus import BuildError
from .outputs import OutputError, OutputFiles
from .study import metrics, plots

__all__ = ["main", "parser"]


def _assignment(text: str) -> tuple[str, int | float]:
    """`instance.variable=value` as (name, value): an int for a whole
    decimal literal (kept exact, so the checks see 4294967297 as it is),
    else a float."""
    name, sep, value = text.partition("=")
    if not sep or "." not in name:
        raise argparse.ArgumentTypeError(f"'{text}' is not instance.variable=value")
    try:
        return name.strip(), parse_number(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': value '{value}' is not a number") from None


def _byte_count(text: str) -> int:
    """A positive whole number of bytes."""
    try:
        count = parse_number(text)
    except ValueError:
        count = None
    if not isinstance(count, int) or count <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive whole number of bytes")
    return count


def _progress_bar(total: int):
    """A tqdm bar on a terminal, nothing in logs/CI."""
    from tqdm import tqdm

    bar = tqdm(total=total, unit="step", disable=not sys.stderr.isatty(), leave=False)

    def update(k: int):
        bar.update(k - bar.n)
        if k >= total:
            bar.close()
    return update


def cmd_build(args) -> int:
    study.build_models(args.models, force=True)
    return 0


def cmd_run(args) -> int:
    out = Path(args.out)
    files = OutputFiles(out / f"{args.scenario}.csv",
                        [*plots.figure_names(args.scenario), f"{args.scenario}_summary.txt"])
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
                       controller=chosen["controller"], progress=_progress_bar(n_steps),
                       output_file=files.staged_csv, plant=chosen["robot"], fmus=fmus)
    if result.error and len(result.data) == 0:
        raise CoSimulationError(result.error)
    rows = f"({len(result.data)} rows)"
    if result.error:
        files.commit([files.csv.name])
        print(f"wrote {files.csv} {rows}")
        print(f"error: the run stopped early: {files.public(result.error)}", file=sys.stderr)
        return _exit_code(result.failure)
    diverged = metrics.divergence(result.data)
    if diverged:
        print(f"warning: {diverged} (try a smaller --step)", file=sys.stderr)
    try:
        table = _figures_and_summary(result, files)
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


def _figures_and_summary(result: study.StudyRun, files: OutputFiles) -> str:
    """Write the figures and the summary of `result` (a finished StudyRun)
    into the staging folder of `files`; returns the summary table."""
    plots.figures(result.data, files.staging, result.scenario)
    values = metrics.summary(result.data, result.wall_time)
    table = metrics.format_summary(values, f"Summary: scenario '{result.scenario}'")
    files.staged(f"{result.scenario}_summary.txt").write_text(table + "\n")
    return table


def cmd_simulate(args) -> int:
    out = Path(args.out) if args.out else Path(Path(args.system).stem + ".csv")
    with OutputFiles(out) as files:  # checked and locked before any FMU is loaded
        return _simulate_into(args, files)


def _simulate_into(args, files: OutputFiles) -> int:
    """`simulate` into `files` (checked and locked): the CSV is written in
    the staging folder and moved into place at the end, also after an early
    stop with rows; a run that stopped before its first row leaves it as it was."""
    try:
        data = simulate_system(args.system, args.stop_time, args.step, algorithm=args.algorithm,
                               parameter_set=args.parameter_set, input=args.input,
                               record=args.record, output_file=files.staged_csv,
                               max_unpacked_size=args.max_unpacked_size)
    except CoSimulationError as exc:
        if exc.result is None:
            raise
        if len(exc.result) == 0:
            print(f"left {files.csv} as it was (the run stopped before its first step)")
        else:
            files.commit()
            print(f"wrote {files.csv} ({len(exc.result)} rows; the run stopped early)")
        print(f"error: {files.public(str(exc))}", file=sys.stderr)
        return _exit_code(exc)
    files.commit()
    print(f"wrote {files.csv} ({len(data)} rows)")
    return 0


def cmd_campaign(args) -> int:
    """`campaign SPEC.toml`: the runs into --out (default: the spec's name),
    rows kept as they finish; prints the summary."""
    spec = campaigns.load_spec(args.spec)
    out = Path(args.out) if args.out else Path(Path(args.spec).stem)
    update, close = progress_bar(args.runs or spec.runs)
    try:
        rows = campaigns.campaign(spec, args.runs, args.workers, args.scheduler, out,
                                  args.resume, update, args.models)
    finally:
        close()
    passed = sum(row["pass"] for row in rows)
    failed = sum(row["status"] != "ok" for row in rows)
    print(f"wrote {out / 'runs.csv'} ({len(rows)} runs, {passed} passed, "
          f"{failed} failed or diverged), summary.txt, figures and {campaigns.WORST}/")
    print((out / "summary.txt").read_text(), end="")
    return 0


def _scheduler(text: str) -> str:
    """`local-dask` or a Dask scheduler address (tcp://host:port, tls://...)."""
    if text == "local-dask" or ("://" in text and text.rpartition(":")[2].isdigit()):
        return text
    raise argparse.ArgumentTypeError(f"'{text}' is neither local-dask nor an address such as "
                                     f"tcp://host:8786")


def _whole(text: str) -> int:
    """A positive whole number."""
    try:
        count = parse_number(text)
    except ValueError:
        count = None
    if not isinstance(count, int) or count <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive whole number")
    return count


def _exit_code(failure: CoSimulationError) -> int:
    """Exit code of a run stopped part-way by `failure`: 128 + the signal
    (130 Ctrl-C, 143 SIGTERM) if it was interrupted, else 1."""
    return 128 + failure.signum if isinstance(failure, Interrupted) else 1


class _Terminated(KeyboardInterrupt):
    """SIGTERM outside a run's steps (inside them the master handles it)."""

    signum = signal.SIGTERM


def _on_sigterm(signum, frame):
    """SIGTERM handler while a command runs: stop it like Ctrl-C."""
    raise _Terminated


def parser() -> argparse.ArgumentParser:
    """The `mgsta-cosim` argument parser with every subcommand."""
    p = argparse.ArgumentParser(prog="mgsta-cosim", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("build", help="build every FMU into the models folder")
    b.add_argument("--models", type=Path, default=Path("models"), help="output folder (default: models)")
    b.set_defaults(func=cmd_build)

    r = sub.add_parser("run", help="co-simulate the paper's robot study")
    r.add_argument("--scenario", choices=sorted(study.SCENARIOS), default="paper")
    r.add_argument("--stop-time", type=positive, default=10.0, help="s (default 10)")
    r.add_argument("--step", type=positive, default=1e-3, help="communication step, s (default 1e-3)")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    r.add_argument("--models", type=Path, default=Path("models"),
                   help="FMU folder, built there if missing (default: models)")
    r.add_argument("--set", type=_assignment, action="append", metavar="INSTANCE.VAR=VALUE",
                   help="set a start value, e.g. controller.k1=40 (instances: robot, controller, reference)")
    r.add_argument("--fmus", choices=study.IMPLEMENTATIONS, default=None,
                   help="implementation of all three FMUs: native (C) or python (pythonfmu); "
                        "default: native when built")
    r.add_argument("--controller", choices=study.IMPLEMENTATIONS, default=None,
                   help="MGSTA controller FMU: native or python (default: as --fmus)")
    r.add_argument("--plant", choices=study.IMPLEMENTATIONS, default=None,
                   help="robot plant FMU: native or python (default: as --fmus)")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("simulate", help="co-simulate an SSP system of FMI 2.0 co-simulation FMUs")
    s.add_argument("system", help="SSP file (e.g. models/ClosedLoop.ssp)")
    s.add_argument("--stop-time", type=positive, default=None,
                   help="s (default: the system's DefaultExperiment)")
    s.add_argument("--step", type=positive, default=1e-3, help="communication step, s (default 1e-3)")
    s.add_argument("--algorithm", choices=list(ALGORITHMS), default="gauss-seidel")
    s.add_argument("--parameter-set", default=None, help="named parameter set (default: the first)")
    s.add_argument("--input", default=None, metavar="CSV",
                   help="table driving unconnected inputs: time,instance.variable,...")
    s.add_argument("--out", default=None, metavar="CSV", help="result file (default: SYSTEM.csv)")
    s.add_argument("--record", nargs="+", metavar="INSTANCE.VAR",
                   help="variables to record (default: every input and output)")
    s.add_argument("--max-unpacked-size", type=_byte_count, default=MAX_UNPACKED_SIZE,
                   metavar="BYTES", help="refuse an SSP archive whose files would unpack to more "
                                         f"(default: {MAX_UNPACKED_SIZE}, 2 GiB)")
    s.set_defaults(func=cmd_simulate)

    c = sub.add_parser("campaign", help="robustness campaign: the closed loop over sampled plants")
    c.add_argument("spec", help="campaign spec (TOML), e.g. campaigns/robustness.toml")
    c.add_argument("--runs", type=_whole, default=None, help="number of runs (default: the spec's)")
    c.add_argument("--workers", type=_whole, default=None, help="parallel runs (default: the cores)")
    c.add_argument("--scheduler", type=_scheduler, default=None, metavar="ADDRESS|local-dask",
                   help="run on Dask: a scheduler address (tcp://host:port) or local-dask "
                        "(a LocalCluster started here); default: local processes")
    c.add_argument("--out", default=None, help="results folder (default: the spec's name)")
    c.add_argument("--resume", action="store_true", help="skip the runs already in DIR/runs.csv")
    c.add_argument("--models", type=Path, default=Path("models"),
                   help="FMU folder, built there if missing (default: models)")
    c.set_defaults(func=cmd_campaign)

    register_design(sub)
    return p


def main(argv=None) -> int:
    """Run the command line `argv` (default: sys.argv[1:]); returns the exit
    code: 0 done, 1 a run failed part-way, 2 a bad option or file, 130
    Ctrl-C, 143 SIGTERM."""
    args = parser().parse_args(argv)
    previous, warnings.showwarning = warnings.showwarning, _warning_line
    in_main = threading.current_thread() is threading.main_thread()
    previous_term = signal.signal(signal.SIGTERM, _on_sigterm) if in_main else None
    try:
        return args.func(args)
    except (CoSimulationError, BuildError, OutputError) as exc:
        for line in str(exc).splitlines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"error: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
        return 128 + signum
    finally:
        warnings.showwarning = previous
        if in_main:
            signal.signal(signal.SIGTERM, previous_term or signal.SIG_DFL)


def _warning_line(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())

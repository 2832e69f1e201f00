"""Command line: `mgsta-cosim build | run | simulate | design` (see README)."""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from . import study
from .argtypes import positive
from .cosim import ALGORITHMS, CoSimulationError, Interrupted, simulate_system
from .cosim.instance import MAX_UNPACKED_SIZE
from .cosim.values import parse_number
from .design.cli import register as register_design
from .fmus import BuildError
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
    study.build_models(args.models, force=False)
    start_values = dict(args.set or [])
    n_steps = max(1, int(args.stop_time / args.step + 1e-9))
    out = Path(args.out)
    csv = out / f"{args.scenario}.csv"
    controller = args.controller or (
        "native" if (args.models / study.CONTROLLER_FMUS["native"]).is_file() else "python")
    print(f"controller: {controller} ({study.CONTROLLER_FMUS[controller]})")
    result = study.run(args.models, args.scenario, args.stop_time, args.step, start_values,
                       controller=controller, progress=_progress_bar(n_steps), output_file=csv)
    if result.error and len(result.data) == 0:
        raise CoSimulationError(result.error)
    print(f"wrote {csv} ({len(result.data)} rows)")
    if result.error:
        print(f"error: the run stopped early: {result.error}", file=sys.stderr)
        return 1
    for png in plots.figures(result.data, out, args.scenario):
        print(f"wrote {png}")
    values = metrics.summary(result.data, result.wall_time)
    table = metrics.format_summary(values, f"Summary: scenario '{args.scenario}'")
    summary = out / f"{args.scenario}_summary.txt"
    summary.write_text(table + "\n")
    print(f"wrote {summary}")
    print(table)
    return 0


def cmd_simulate(args) -> int:
    out = Path(args.out) if args.out else Path(Path(args.system).stem + ".csv")
    try:
        data = simulate_system(args.system, args.stop_time, args.step, algorithm=args.algorithm,
                               parameter_set=args.parameter_set, input=args.input,
                               record=args.record, output_file=out,
                               max_unpacked_size=args.max_unpacked_size)
    except CoSimulationError as exc:
        if exc.result is None:
            raise
        print(f"wrote {out} ({len(exc.result)} rows; the run stopped early)")
        print(f"error: {exc}", file=sys.stderr)
        return 130 if isinstance(exc, Interrupted) else 1
    print(f"wrote {out} ({len(data)} rows)")
    return 0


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
    r.add_argument("--controller", choices=sorted(study.CONTROLLER_FMUS), default=None,
                   help="MGSTA controller FMU: native (C) or python (pythonfmu); "
                        "default: native when built")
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

    register_design(sub)
    return p


def main(argv=None) -> int:
    """Run the command line `argv` (default: sys.argv[1:]); returns the exit
    code: 0 done, 1 a run failed part-way, 2 a bad option or file, 130 Ctrl-C."""
    args = parser().parse_args(argv)
    previous, warnings.showwarning = warnings.showwarning, _warning_line
    try:
        return args.func(args)
    except (CoSimulationError, BuildError) as exc:
        for line in str(exc).splitlines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    finally:
        warnings.showwarning = previous


def _warning_line(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())

"""`mgsta-cosim simulate`: any SSP system of FMI 2.0 co-simulation FMUs."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..argtypes import positive
from ..cosim import ALGORITHMS, CoSimulationError, simulate_system
from ..cosim.instance import MAX_UNPACKED_SIZE
from ..outputs import OutputFiles
from .common import byte_count, exit_code

__all__ = ["cmd_simulate", "register"]


def cmd_simulate(args) -> int:
    """`simulate` with parsed `args`: the SSP system's CSV; the exit code."""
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
        return exit_code(exc)
    files.commit()
    print(f"wrote {files.csv} ({len(data)} rows)")
    return 0



def register(sub) -> argparse.ArgumentParser:
    """Add the `simulate` subcommand to subparsers `sub`; returns its parser."""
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
    s.add_argument("--max-unpacked-size", type=byte_count, default=MAX_UNPACKED_SIZE,
                   metavar="BYTES", help="refuse an SSP archive whose files would unpack to more "
                                         f"(default: {MAX_UNPACKED_SIZE}, 2 GiB)")
    s.set_defaults(func=cmd_simulate)

    return s

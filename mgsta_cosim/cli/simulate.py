"""`mgsta-cosim simulate`: any SSP system of FMI 2.0 co-simulation FMUs."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import cosim
from ..cosim import CoSimulationError
from ..cosim.options import ALGORITHM_NAMES
from ..study.outputs import OutputFiles
from .argtypes import setting_type
from .common import add_unpacked_size_option, exit_code, stopped_after_run
from .progress import step_progress

__all__ = ["cmd_simulate", "default_csv", "register"]


def cmd_simulate(args) -> int:
    """`simulate` with parsed `args`: the SSP system's CSV (default:
    out/<SSP name>.csv); the exit code."""
    out = Path(args.out) if args.out else default_csv(args.system)
    with OutputFiles(out) as files:  # checked and locked before any FMU is loaded
        return _simulate_into(args, files)


def _simulate_into(args, files: OutputFiles) -> int:
    """`simulate` into `files`.

    The CSV is written in the staging folder and moved into place as soon as
    its last row is (before it is read back: an interruption or MemoryError
    then keeps it, exit 130/143 or 1), also after an early stop with rows; a
    run that stopped before its first row leaves it as it was.

    Parameters
    ----------
    args : the parsed args
    files : the OutputFiles, checked and locked
    """
    rows = []  # the rows of the complete CSV, once in place

    def keep(count: int) -> Path:
        files.commit()
        rows.append(count)
        print(f"wrote {files.csv} ({count} rows)")
        return files.csv

    try:
        with cosim.open_ssp(args.system, args.max_unpacked_size) as system:
            data = cosim.simulate_system(system, args.stop_time, args.step,
                                         algorithm=args.algorithm,
                                         parameter_set=args.parameter_set, inputs=args.input,
                                         record=args.record, output_file=files.staged_csv,
                                         progress=step_progress(),
                                         on_complete=keep)
            if not rows:  # an FMU ended the run before the stop time
                keep(len(data))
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
    except (KeyboardInterrupt, MemoryError) as exc:
        if not rows:
            raise
        why, code = stopped_after_run(exc)
        print(f"error: {why} after the run, reading back {files.csv}, which is complete",
              file=sys.stderr)
        return code
    return 0


def default_csv(system: Path | str) -> Path:
    """The result file of `simulate` without --out: out/<stem>.csv for the
    SSP file or folder `system` (a path), relative to the current folder."""
    return Path("out") / f"{Path(system).stem}.csv"


def register(sub) -> argparse.ArgumentParser:
    """Add the `simulate` subcommand to subparsers `sub`; returns its parser."""
    about = "co-simulate an SSP system of FMI 2.0 co-simulation FMUs"
    s = sub.add_parser("simulate", help=about, description=about)
    s.add_argument("system", metavar="SYSTEM",
                   help="SSP file or folder (e.g. models/ClosedLoop.ssp)")
    s.add_argument("--stop-time", type=setting_type("stop_time"), default=None,
                   help="stop time, s (default: the system's DefaultExperiment)")
    s.add_argument("--step", type=setting_type("step"), default=1e-3,
                   help="communication step, s (default: 1e-3)")
    s.add_argument("--algorithm", choices=ALGORITHM_NAMES, default="gauss-seidel",
                   help="master algorithm: gauss-seidel (direct feedthrough in dependency order) "
                        "or jacobi (ecos's fixed-step algorithm) (default: gauss-seidel)")
    s.add_argument("--variant", "--parameter-set", dest="parameter_set", default=None,
                   metavar="NAME",
                   help="the SSP variant (its NAME.ssd; --parameter-set is the same option), "
                        "or a named parameter set of an older archive (default: "
                        "SystemStructure.ssd)")
    s.add_argument("--input", default=None, metavar="CSV",
                   help="table driving unconnected inputs: time,instance.variable,... "
                        "(default: none)")
    s.add_argument("--out", default=None, metavar="CSV",
                   help="result file (default: out/SYSTEM.csv, SYSTEM the SSP's name without .ssp)")
    s.add_argument("--record", nargs="+", metavar="INSTANCE.VAR",
                   help="variables to record (default: every input and output)")
    add_unpacked_size_option(s)
    s.set_defaults(func=cmd_simulate)
    return s

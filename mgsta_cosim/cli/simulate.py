"""`mgsta-cosim simulate`: any SSP system of FMI 2.0 and 3.0 co-simulation FMUs."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import cosim
from ..cosim import CoSimulationError
from ..cosim.options import ALGORITHM_NAMES
from ..study.outputs import OutputFiles
from .argtypes import setting_type, system_assignment
from .common import (add_engine_options, add_results_option, add_unpacked_size_option,
                     engine_settings, exit_code, pacing_text, result_names, stage_results,
                     stopped_after_run)
from .progress import step_progress

__all__ = ["cmd_simulate", "default_csv", "register"]


def cmd_simulate(args) -> int:
    """`simulate` with parsed `args`: the SSP system's results (default:
    out/<SSP name>.csv, and .mat or .parquet beside it with --results); the
    exit code."""
    out = Path(args.out) if args.out else default_csv(args.system)
    if out.suffix.lower() in (".mat", ".parquet"):
        out = out.with_suffix(".csv")   # the CSV stream beside the file named
    names = result_names(out, args.results)
    other = [name for fmt, name in names.items() if fmt != "csv"]
    pacing: list[dict] = []
    engine = engine_settings(args, pacing.append)   # a bad events file: one line, nothing written
    with OutputFiles(out, other, csv_kept="csv" in names) as files:
        code = _simulate_into(args, files, names, engine)   # checked, locked before loading
    for report in pacing:
        print(pacing_text(report))
    return code


def _simulate_into(args, files: OutputFiles, names: dict[str, str], engine: dict) -> int:
    """`simulate` into `files`.

    The CSV is written in the staging folder and moved into place as soon as
    its last row is (before it is read back: an interruption or MemoryError
    then keeps it, exit 130/143 or 1), also after an early stop with rows; a
    run that stopped before its first row leaves it as it was. The MAT and
    Parquet files are written from the table read back (of an early stop
    too) and moved in then; without csv among the formats, nothing is moved
    in before.

    Parameters
    ----------
    args : the parsed args
    files : the OutputFiles, checked and locked
    names : format -> file name of the chosen result formats
    engine : the RunOptions fields of the engine's options (engine_settings')
    """
    rows = []  # the rows of the complete CSV, once in place
    csv_kept = "csv" in names

    def keep(count: int) -> Path | None:
        if not csv_kept:
            return None   # the stream stays staged: the other formats are made from it
        files.commit([files.csv.name])
        rows.append(count)
        print(f"wrote {files.csv} ({count} rows)")
        return files.csv

    try:
        with cosim.open_ssp(args.system, args.max_unpacked_size) as system:
            data = cosim.simulate_system(system, args.stop_time, args.step,
                                         algorithm=args.algorithm,
                                         parameter_set=args.parameter_set, inputs=args.input,
                                         start_values=dict(args.set or []),
                                         record=args.record, output_file=files.staged_csv,
                                         progress=step_progress(),
                                         on_complete=keep, **engine)
            if not rows and csv_kept:  # an FMU ended the run before the stop time
                keep(len(data))
    except CoSimulationError as exc:
        if exc.result is None:
            raise
        if len(exc.result) == 0:
            shown = ", ".join(str(files.folder / name) for name in names.values())
            print(f"left {shown} as it was (the run stopped before its first step)")
        else:
            _write_others(files, names, exc.result, [files.csv.name],
                          f"({len(exc.result)} rows; the run stopped early)")
        print(f"error: {files.public(str(exc))}", file=sys.stderr)
        return exit_code(exc)
    except (KeyboardInterrupt, MemoryError) as exc:
        if not rows:
            raise
        why, code = stopped_after_run(exc)
        print(f"error: {why} after the run, reading back {files.csv}, which is complete",
              file=sys.stderr)
        return code
    return _write_others(files, names, data, [], f"({len(data)} rows)")


def _write_others(files: OutputFiles, names: dict[str, str], data, also: list[str],
                  rows: str) -> int:
    """Write the MAT and Parquet files of `names` from the table `data` and
    move them in, with the files `also` (the CSV of a run that stopped early).

    Parameters
    ----------
    files : the OutputFiles
    names : format -> file name of the chosen result formats
    data : the run's table
    also : other staged names to move in with them
    rows : "(N rows ...)", said after each file

    Returns
    -------
    the exit code: 0, or 1 if a file could not be written (the CSV is in
    place all the same)
    """
    try:
        written = stage_results(data, files, names)
    except OSError as exc:
        moved = files.commit(also)
        for path in moved:
            print(f"wrote {path} {rows}")
        print(f"error: cannot write {files.final(exc.filename or files.folder)}: "
              f"{exc.strerror or exc}", file=sys.stderr)
        return 1
    for path in files.commit([*also, *written]):
        print(f"wrote {path} {rows}")
    return 0


def default_csv(system: Path | str) -> Path:
    """The result file of `simulate` without --out: out/<stem>.csv for the
    SSP file or folder `system` (a path), relative to the current folder."""
    return Path("out") / f"{Path(system).stem}.csv"


def register(sub) -> argparse.ArgumentParser:
    """Add the `simulate` subcommand to subparsers `sub`; returns its parser."""
    about = "co-simulate an SSP system of FMI 2.0 and 3.0 co-simulation FMUs"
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
                   help="result file; the MAT and Parquet files of --results are beside it "
                        "with their suffix (default: out/SYSTEM.csv, SYSTEM the SSP's name "
                        "without .ssp)")
    s.add_argument("--record", nargs="+", metavar="INSTANCE.VAR",
                   help="variables to record: any the master can read, inputs, outputs, "
                        "parameters, locals (default: every input and output)")
    s.add_argument("--set", type=system_assignment, action="append", metavar="INSTANCE.VAR=VALUE",
                   help="set a start value (a parameter or an unconnected input), over the "
                        "variant's; repeatable (default: the variant's values)")
    add_results_option(s, what=" (.mat: MAT v5 with a name map, .parquet: needs pyarrow)")
    add_engine_options(s)
    add_unpacked_size_option(s)
    s.set_defaults(func=cmd_simulate)
    return s

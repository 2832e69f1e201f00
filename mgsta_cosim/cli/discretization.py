"""Explicit against implicit discretizations on the robot: the figure and
the two tables of docs/discretization.md (study.discretization).

    python -m mgsta_cosim.cli.discretization [--models DIR] [--out DIR]
"""
from __future__ import annotations

import sys
from pathlib import Path

from .. import study
from ..cosim import CoSimulationError
from ..study import discretization
from .argparser import Parser

__all__ = ["main"]

PROG = "python -m mgsta_cosim.cli.discretization"
"""How the command is run (it is no mgsta-cosim subcommand)."""


def main(argv=None) -> int:
    """The command line `argv` (default sys.argv[1:]): write the comparison
    figure into --out and print the three tables.

    Returns
    -------
    0, or 2 (one line) when the runs cannot be set up
    """
    p = Parser(prog=PROG, description="explicit against implicit discretizations on the robot: "
                                    "the figure into --out, the tables on stdout")
    p.add_argument("--models", type=Path, default=Path("models"), help="FMU folder (default models)")
    p.add_argument("--out", type=Path, default=Path("out"), help="figure folder (default out)")
    args = p.parse_args(argv)
    study.build_models(args.models, force=False, log=lambda *_: None)
    try:
        rows, runs = discretization.comparison(args.models)
    except CoSimulationError as exc:
        print(f"error: {str(exc).splitlines()[0]} (FMUs older than their sources? "
              f"mgsta-cosim build --models {args.models})", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"wrote {discretization.figure(runs, args.out / 'discretization.png')}")
    print(discretization.markdown(rows))
    print()
    print(discretization.markdown(discretization.scaling(args.models), with_step=True))
    print()
    print(discretization.markdown(discretization.conditions(args.models)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

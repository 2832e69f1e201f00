"""`mgsta-cosim build`: every FMU into the models folder."""
from __future__ import annotations

import argparse
from pathlib import Path

from .. import study

__all__ = ["cmd_build", "register"]


def cmd_build(args) -> int:
    """Build every FMU into `args.models`, also when they are there."""
    study.build_models(args.models, force=True)
    return 0


def register(sub) -> argparse.ArgumentParser:
    """Add the `build` subcommand to subparsers `sub`; returns its parser."""
    about = "build every FMU (and the SSP closed loops) into the models folder"
    b = sub.add_parser("build", help=about, description=about)
    b.add_argument("--models", type=Path, default=Path("models"),
                   help="folder the FMUs and SSP files are written into (default: models)")
    b.set_defaults(func=cmd_build)
    return b

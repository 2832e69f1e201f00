"""`mgsta-cosim build`: every FMU into the models folder."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import study
from ..fmus.platforms import RELEASE, host_platform, parse_platforms, zig_command
from ..fmus.toolchain import BuildError

__all__ = ["cmd_build", "register"]


def cmd_build(args) -> int:
    """Build every FMU into `args.models`, also when they are there; exit 2
    for an unknown platform or a missing cross-compiler."""
    try:
        platforms = parse_platforms(args.platforms)
        if any(p != host_platform() for p in platforms):
            zig_command()
    except BuildError as exc:
        print(f"error: --platforms: {exc}", file=sys.stderr)
        return 2
    study.build_models(args.models, force=True, platforms=platforms)
    return 0


def register(sub) -> argparse.ArgumentParser:
    """Add the `build` subcommand to subparsers `sub`; returns its parser."""
    about = "build every FMU (and the SSP closed loops) into the models folder"
    b = sub.add_parser("build", help=about, description=about)
    b.add_argument("--models", type=Path, default=Path("models"),
                   help="folder the FMUs and SSP files are written into (default: models)")
    b.add_argument("--platforms", metavar="LIST", default=None,
                   help="binaries/ folders of the native FMUs, comma-separated: "
                        f"{', '.join(RELEASE)}; all: every one; host: this machine's "
                        "(default); other than this machine's need zig (pip install ziglang)")
    b.set_defaults(func=cmd_build)
    return b

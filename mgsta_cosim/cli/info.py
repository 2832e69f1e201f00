"""`mgsta-cosim info`: what any FMI 2.0 or 3.0 FMU or SSP holds, without running it."""
from __future__ import annotations

import argparse
import json
import sys

from .. import cosim
from ..cosim.errors import shown
from .common import add_unpacked_size_option

__all__ = ["cmd_info", "register"]


def cmd_info(args) -> int:
    """`info` with parsed `args`: the description on stdout; exit 0, or 2
    for an SSP the master would refuse (its problems are listed too)."""
    info = cosim.describe.describe(args.file, args.max_unpacked_size, args.components)
    text = json.dumps(info, indent=2) if args.json else cosim.describe_text.format_description(info)
    print(text, flush=True)
    problems = info.get("problems")
    if problems:
        more = f" (and {len(problems) - 1} more, listed above)" if len(problems) > 1 else ""
        print(f"error: {args.file}: the master cannot run this system: {shown(problems[0])}{more}",
              file=sys.stderr)
        return 2
    return 0


def register(sub) -> argparse.ArgumentParser:
    """Add the `info` subcommand to subparsers `sub`; returns its parser."""
    i = sub.add_parser("info", help="describe an FMI 2.0 or 3.0 FMU or an SSP: variables with causality, "
                                    "type, unit, start; capabilities; parameter sets")
    i.add_argument("file", metavar="FMU|SSP",
                   help="an FMU file, or an SSP (a *.ssp file or an unpacked folder)")
    i.add_argument("--components", action="store_true",
                   help="for an SSP, also describe each component's FMU with its variables "
                        "(default: only the components' names, files and GUIDs)")
    i.add_argument("--json", action="store_true",
                   help="print the description as JSON for other programs (default: text)")
    add_unpacked_size_option(i)
    i.set_defaults(func=cmd_info)
    return i

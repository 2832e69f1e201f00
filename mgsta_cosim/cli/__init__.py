"""Command line: `mgsta-cosim build | run | simulate | campaign | design`
(see README). One module per command, each with `register(subparsers)`."""
from __future__ import annotations

import argparse
import signal
import sys
import threading
import warnings

from ..cosim import CoSimulationError
from ..design import cli as design
from ..fmus import BuildError
from ..outputs import OutputError
from . import build, campaign, run, simulate

__all__ = ["COMMANDS", "main", "parser"]

COMMANDS = (build, run, simulate, campaign, design)
"""The command modules, in the order the help lists them."""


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
    for command in COMMANDS:
        command.register(sub)
    return p


def main(argv=None) -> int:
    """Run the command line `argv` (default: sys.argv[1:]); returns the exit
    code: 0 done, 1 a run failed part-way, 2 a bad option or file, 130
    Ctrl-C, 143 SIGTERM."""
    args = parser().parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else list(argv)  # as typed, for run's record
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


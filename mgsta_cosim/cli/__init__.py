"""Command line: `mgsta-cosim build | run | plot | simulate | campaign | tune | design | info`
(docs/cli.md). One module per command, each with `register(subparsers)`,
which needs only light modules: what a command runs is imported when it
runs (through the lazy packages), so `--version` and `--help` start fast.
Beside them: `argparser` (one-line usage errors), `argtypes` (the option
types), `progress` (the progress displays), `common` (exit codes, shared
options) and `discretization` (`python -m mgsta_cosim.cli.discretization`).
The only package that prints: the rest reports to callbacks."""
from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import warnings

from ..cosim import CoSimulationError
from ..fmus import BuildError
from ..study.outputs import OutputError
from .argparser import Parser
from . import build, campaign, design, info, plot, run, simulate, tune

__all__ = ["COMMANDS", "DESCRIPTION", "EXAMPLES", "main", "parser"]

COMMANDS = (build, run, plot, simulate, campaign, tune, design, info)
"""The command modules, in the order the help lists them."""

DESCRIPTION = """\
The multivariable generalized super-twisting algorithm (MGSTA) and its robot
study as FMI 2.0 co-simulation: build the FMUs, run the paper's study,
simulate any SSP system, run robustness campaigns, design gains.
`mgsta-cosim COMMAND --help` describes a command and its options."""
"""The top-level help's description."""

EXAMPLES = """examples:
  mgsta-cosim run
      the paper scenario: out/paper.csv, three figures and the summary
  mgsta-cosim simulate models/ClosedLoop.ssp --parameter-set disturbed --stop-time 5
      the SSP closed loop with w(t) for 5 s into out/ClosedLoop.csv
  mgsta-cosim campaign campaigns/robustness.toml --runs 20 --out robustness-20
      20 sampled plants: runs.csv, summary.txt and figures in robustness-20/
"""
"""The top-level help's epilog: three example commands, each with what it does."""


class _Terminated(KeyboardInterrupt):
    """SIGTERM outside a run's steps (inside them the master handles it)."""

    signum = signal.SIGTERM


def _on_sigterm(signum, frame):
    """SIGTERM handler while a command runs: stop it like Ctrl-C.

    Parameters
    ----------
    signum, frame : as the signal module passes them (unused)
    """
    raise _Terminated


class _Version(argparse._VersionAction):
    """argparse's --version, the version looked up only when it is asked
    for (importlib.metadata alone costs tens of ms at the start)."""

    def __call__(self, parser, namespace, values, option_string=None):
        from importlib import metadata
        self.version = f"%(prog)s {metadata.version('mgsta-cosim')}"
        super().__call__(parser, namespace, values, option_string)


def parser() -> argparse.ArgumentParser:
    """The `mgsta-cosim` argument parser with every subcommand (a usage
    error is one line plus a hint, see argparser.Parser)."""
    p = Parser(prog="mgsta-cosim", description=DESCRIPTION, epilog=EXAMPLES,
               formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action=_Version, help="print the package version and exit")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND", title="commands",
                           parser_class=Parser)
    for command in COMMANDS:
        command.register(sub)
    return p


def main(argv=None) -> int:
    """Run the command line `argv` (default: sys.argv[1:]); returns the exit
    code: 0 done, 1 a run failed part-way (or ran out of memory once its
    CSV was in place), 2 a bad option or file, 130 Ctrl-C, 143 SIGTERM."""
    args = parser().parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else list(argv)  # as typed, for run's record
    previous, warnings.showwarning = warnings.showwarning, _warning_line
    in_main = threading.current_thread() is threading.main_thread()
    previous_term = signal.signal(signal.SIGTERM, _on_sigterm) if in_main else None
    stdout, sys.stdout = sys.stdout, _ReaderMayLeave(sys.stdout)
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
        sys.stdout = stdout
        warnings.showwarning = previous
        if in_main:
            signal.signal(signal.SIGTERM, previous_term or signal.SIG_DFL)


class _ReaderMayLeave:
    """stdout for a command: once its reader has gone (a closed pipe, e.g.
    `mgsta-cosim run | head -3`), what is printed is dropped, so the
    command still finishes and writes its files, without a traceback."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        """Write `text` if the reader is still there; returns its length."""
        try:
            self._stream.write(text)
        except BrokenPipeError:
            self._gone()
        return len(text)

    def flush(self) -> None:
        """Flush, unless the reader has gone."""
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._gone()

    def _gone(self) -> None:
        """The reader has gone: send the rest, and the interpreter's last
        flush, to /dev/null."""
        devnull = open(os.devnull, "w")
        try:
            os.dup2(devnull.fileno(), self._stream.fileno())
        except (OSError, ValueError, AttributeError):
            pass  # not a file descriptor (a captured stream): drop writes only
        self._stream = devnull

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _warning_line(message, category, filename, lineno, file=None, line=None):
    """warnings.showwarning while a command runs: `warning: message`, one line on stderr.

    Parameters
    ----------
    message : the warning
    category, filename, lineno, file, line : as warnings passes them (unused)
    """
    print(f"warning: {message}", file=sys.stderr)


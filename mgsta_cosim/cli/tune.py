"""`mgsta-cosim tune`: search the controller's design for the best worst
case over a campaign's box, judged on held-out plants."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import tune as tuning
from .argtypes import whole
from .campaign import run_count, add_parallel_options
from .progress import progress_bar

__all__ = ["cmd_tune", "register"]


def cmd_tune(args) -> int:
    """`tune SPEC.toml` with parsed `args`: the search into --out (trials.csv
    as each candidate finishes), then the held-out campaigns and the report;
    prints summary.txt. Ctrl-C keeps trials.csv and says how to continue."""
    spec = tuning.load_tune_spec(args.spec)
    out = Path(args.out)
    update, close = progress_bar(args.trials or spec.trials, unit="candidate")
    try:
        result = tuning.tune(spec, args.trials, args.runs, args.holdout_runs, args.workers,
                             args.scheduler, out, args.resume, update, args.models)
    except KeyboardInterrupt:
        close()
        print(f"tune: interrupted; the finished candidates are in {out / 'trials.csv'}: "
              f"--resume continues the same search", file=sys.stderr)
        raise
    close()
    print(f"wrote {out / 'trials.csv'} ({len(result.trials)} candidates, {result.evaluated} run "
          f"now), {', '.join(tuning.FILES)} and {tuning.HOLDOUT}/")
    print((out / "summary.txt").read_text(), end="")
    return 0


def register(sub) -> argparse.ArgumentParser:
    """Add the `tune` subcommand to subparsers `sub`; returns its parser."""
    about = ("tune: search the controller's design (k1, k2, discretization, ...) for the best "
             "worst case over a campaign, judged on held-out plants")
    t = sub.add_parser("tune", help=about, description=about)
    t.add_argument("spec", metavar="SPEC", help="tuning spec (TOML), e.g. campaigns/tune_robot.toml")
    t.add_argument("--trials", type=whole, default=None,
                   help="the most candidate campaigns (default: the spec's trials)")
    t.add_argument("--runs", type=run_count, default=None,
                   help="runs of each candidate's training campaign (default: the spec's)")
    t.add_argument("--holdout-runs", type=run_count, default=None,
                   help="runs of the held-out campaign (default: the spec's holdout.runs)")
    add_parallel_options(t)
    t.add_argument("--out", default="tune", help="results folder (default: tune)")
    t.add_argument("--resume", action="store_true",
                   help="continue the tune in --out: the same search replayed from its "
                        "trials.csv, only new candidates run")
    t.add_argument("--models", type=Path, default=Path("models"),
                   help="FMU folder, built there if missing or stale (default: models)")
    t.set_defaults(func=cmd_tune)
    return t
